"""``learned-fill`` that also moves the disk that covers least of its own to the gap where it would cover most
(``learned-relocate``).

Gradient ascent (agents/polish.py) only slides each disk along the boundary it holds, so a swarm that has
piled several disks in one place keeps them there once the ascent has settled: 16 UAVs of r 0.15 on a G end
with three or four disks over the G's bar and the arc between its other disks left uncovered. A swarm at a
local maximum of the covered area ``A`` moves out of it only by a jump. Here, while the swarm is polished,
at every :data:`CHECK`-th step the net gain of moving one disk ``i`` to a point ``c`` is estimated on a grid
of the target:

    gain(i, c) = mu((T \\ U_{j != i} D_j) & D(c)) - mu(own_i),    own_i = (T & D_i) \\ U_{j != i} D_j

the uncovered target (plus ``i``'s own part, which its leaving uncovers) that a disk at ``c`` would cover,
less the part of the target that only ``i`` covers now. ``i`` ranges over the UAVs whose loss leaves the
others one comm component, ``c`` over the uncovered points of the target within :data:`REACH` of the comm
range from one of them. When the best gain is over :data:`MIN_GAIN` of a disk's area, that UAV flies its
rest point to ``c`` on its own thrust (its links not kept: the others stay linked without it) until it is
within :data:`ARRIVED` radii of it or :data:`MOVE_STEPS` have passed; the ascent then goes on from the new
placement and the next jump is looked for :data:`COOL` steps later. A swarm that is not at rest, whose best
coverage has not risen for :data:`PAUSED` steps and that has a jump worth :data:`WORTH` of a disk, is polished
from where it is: the learned actor often never hands over on such bands, its swarm gaining a little now and
then (docs/training.md, "Jumping a disk out of a local maximum").
"""

from __future__ import annotations

import numpy as np
import shapely

from sandbox.core.env import CoverageEnv
from sandbox.core.graph import comm_graph
from sandbox.core.observation import spaced_grid

from .links import LinkKeptPolicy
from .polish import FilledPolicy

#: a jump is made when it gains more than this fraction of a disk's area
MIN_GAIN = 0.05
#: a jump's point lies within this fraction of the comm range from one of the other UAVs
REACH = 0.9
#: the mover has arrived within this many radii of its point ...
ARRIVED = 0.25
#: ... or gives up after this many steps
MOVE_STEPS = 50
#: a jump is looked for at every CHECK-th step of the run
CHECK = 5
#: steps of ascent after a jump before the next is looked for
COOL = 10
#: a swarm whose best coverage has not risen for PAUSED steps, with a jump that gains WORTH of a disk, is
#: polished from where it is
PAUSED = 10
WORTH = 0.25
#: the grid's spacing, in radii, and the most grid points it may have on the target
SPACING = 0.2
MAX_POINTS = 20_000
#: the most uncovered points tried as a jump's destination
MAX_CANDIDATES = 256
#: the UAVs with the least own part of the target tried as movers
MOVERS = 4


def target_grid(target: shapely.Geometry, radius: float) -> tuple[np.ndarray, float]:
    """Points of a square grid on ``target`` (m, 2), spacing ``SPACING * radius`` or wider so that there are
    about :data:`MAX_POINTS` of them at most, and the area each stands for."""
    h = max(SPACING * radius, float(np.sqrt(target.area / MAX_POINTS)))
    return spaced_grid(target, h), h * h


def best_jump(
    pos: np.ndarray, radius: float, comm_range: float, grid: np.ndarray, cell: float
) -> tuple[int, np.ndarray, float] | None:
    """The jump with the largest ``gain(i, c)`` (module docstring) on ``grid`` (points of area ``cell``): the
    mover's index in ``pos``, its destination and the gain as an area; None when no UAV can leave its place
    without splitting the others or no point is uncovered."""
    n = len(pos)
    covers = ((grid[None, :, :] - pos[:, None, :]) ** 2).sum(-1) <= radius * radius  # (n, m)
    count = covers.sum(0)
    free = np.flatnonzero(count == 0)
    if n < 2 or len(free) == 0:
        return None
    own = covers & (count == 1)[None, :]  # (n, m): the points only that disk covers
    candidates = grid[free[:: max(1, -(-len(free) // MAX_CANDIDATES))]]
    gain_free = (((candidates[:, None, :] - grid[None, free, :]) ** 2).sum(-1) <= radius * radius).sum(1)
    in_reach = ((candidates[:, None, :] - pos[None]) ** 2).sum(-1) <= (REACH * comm_range) ** 2  # (c, n)
    best = None
    for i in np.argsort(own.sum(1), kind="stable")[:MOVERS].tolist():
        if comm_graph(np.delete(pos, i, axis=0), comm_range).count != 1:
            continue  # a cut vertex: the others would split without it
        reach = np.delete(in_reach, i, axis=1).any(1)  # within reach of one of the others
        if not reach.any():
            continue
        mine = grid[own[i]]
        back = (((candidates[:, None, :] - mine[None]) ** 2).sum(-1) <= radius * radius).sum(1)
        net = np.where(reach, gain_free + back, -1) - len(mine)
        k = int(np.argmax(net))
        if best is None or net[k] > best[2]:
            best = (i, candidates[k], float(net[k]))
    if best is None:
        return None
    return best[0], best[1], best[2] * cell


class RelocatedPolicy(FilledPolicy):
    """``learned-fill`` whose polish also jumps one disk at a time out of a local maximum (module docstring)."""

    def __init__(self, inner: LinkKeptPolicy, name: str = "learned-relocate") -> None:
        super().__init__(inner, name)

    @property
    def label(self) -> str:
        """The HUD's name: says when a UAV is flying to a gap."""
        return f"{self.name} (moving a UAV)" if self._mover is not None else super().label

    def _restart(self) -> None:
        super()._restart()
        self._mover, self._cool, self._grid, self._asked = None, 0, None, None

    def _one_swarm(self, env: CoverageEnv, metrics: dict[str, float]) -> bool:
        """One component, or two of which one is the mover alone (out of range while it flies)."""
        if super()._one_swarm(env, metrics):
            return True
        if self._mover is None or metrics.get("components") != 2:
            return False
        labels = env.graph.labels
        k = np.flatnonzero(env.live_index == self._mover[0])
        return len(k) == 1 and int((labels == labels[k[0]]).sum()) == 1

    def _stalled(self, env: CoverageEnv, metrics: dict[str, float]) -> bool:
        """The hold's stall, or a swarm whose best coverage has not risen for :data:`PAUSED` steps with a jump
        worth :data:`WORTH` of a disk (looked for every :data:`CHECK`-th step): such a swarm is polished from
        where it is."""
        if super()._stalled(env, metrics):
            return True
        if self._stale < PAUSED or env.t % CHECK:
            return False
        jump = self._jump(env, env.world.positions()[env.live_index])
        return jump is not None and jump[2] > WORTH * np.pi * env.scenario.coverage_radius**2

    def _jump(self, env: CoverageEnv, pos: np.ndarray) -> tuple[int, np.ndarray, float] | None:
        """:func:`best_jump` for the live UAVs at ``pos``, on the target's grid (made again when it moves); once
        for the same positions: the stall test that starts the polish and the polish's first step ask at once."""
        if self._asked is not None and self._asked[0] == env.t and np.array_equal(self._asked[1], pos):
            return self._asked[2]
        s = env.scenario
        if self._grid is None or self._grid[0] is not env.target:
            self._grid = (env.target, *target_grid(env.target, s.coverage_radius))
        jump = best_jump(pos, s.coverage_radius, s.comm_range, self._grid[1], self._grid[2])
        self._asked = (env.t, pos.copy(), jump)
        return jump

    def _ascent(self, env: CoverageEnv, pos: np.ndarray, exposed: np.ndarray) -> np.ndarray:
        """The fill's goal; the mover's is its destination; and every :data:`CHECK`-th step out of a jump's
        :data:`COOL` steps, a jump is looked for."""
        goal = super()._ascent(env, pos, exposed)
        live = env.live_index
        s = env.scenario
        if self._mover is not None:
            g, dest, steps = self._mover
            k = np.flatnonzero(live == g)
            if len(k) and steps < MOVE_STEPS and np.hypot(*(pos[k[0]] - dest)) > ARRIVED * s.coverage_radius:
                goal[k[0]] = dest
                self._mover = (g, dest, steps + 1)
                return goal
            self._mover, self._cool = None, COOL
        if self._cool > 0:
            self._cool -= 1
            return goal
        if env.t % CHECK:
            return goal
        jump = self._jump(env, pos)
        if jump is not None and jump[2] > MIN_GAIN * np.pi * s.coverage_radius**2:
            i, dest, _ = jump
            goal[i] = dest
            self._mover = (int(live[i]), dest, 1)
        return goal

    def _free(self, env: CoverageEnv) -> np.ndarray:
        """The mover flies its own thrust: the others stay one component without it."""
        if self._mover is None:
            return np.zeros(0, dtype=int)
        return np.flatnonzero(env.live_index == self._mover[0])
