"""A learned placement finished by gradient ascent on the area the swarm covers (``learned-polish``), and held
at its best where the swarm never comes to rest (``learned-hold``).

The learned actor brings a swarm onto its target and spreads it, but where
it settles is a few points of the limit under the nearest placement that
covers more: 8 UAVs of r 0.12 joined by 4 more at step 75 settle at
87-90% of the limit, and gradient ascent on the covered area from those
very placements reaches 89.7-91.7% (docs/training.md, "Finishing the
placement by gradient ascent"). :class:`PolishedPolicy` flies the inner
policy until the swarm is one component that has come to rest, then
moves every UAV up the gradient of ``A = mu(z)``, the area of Eq. 6's
covered target ``z = T & pi`` with ``pi`` Eq. 5's union of the disks of
the whole swarm (one component, so every UAV's reward of Eq. 9 is ``A``
over ``mu(T)``, times its collision factor):

    dA / dp_i = integral over { s on the circle of D_i : s in T, s in no D_j (j != i) } of n(s) ds

the outward normal summed over the part of UAV i's circle that lies on the
target and under no other disk (:func:`area_gradient`, at :data:`POINTS`
points of the circle). Each UAV aims its rest point, where it would stop
if it stayed from then on, at ``p_i + STEP * dA/dp_i``: the thrust that puts
the rest point there in one step (the linear step model of
:func:`agents.lloyd.step_model`), capped at full thrust, then kept by the
inner policy's link rule (:func:`agents.links.kept_thrust`). A change of
the live swarm (a kill, an addition), a split or a target moved (edited in
the app, or a moving target's step: such a target is never polished) hands
control back to the inner policy until the swarm has settled again.

:class:`HeldPolicy` adds a second way in for a swarm that patrols a band and never comes to rest: once its
best connected coverage has stalled for :data:`STALE` steps, it flies back to where it was then and the
ascent starts from there (docs/training.md, "Holding a patrolling swarm at its best placement").
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from sandbox.core.env import CoverageEnv

from .links import InnerActorView, LinkKeptPolicy, kept_thrust
from .lloyd import step_model

#: points of each disk's circle at which the exposed boundary is counted
POINTS = 64
#: the rest point's offset per unit of dA/dp (length per unit of length): the ascent's step
STEP = 0.3
#: the swarm has settled when the mean speed of its UAVs has stayed under SETTLED (world units a second) ...
SETTLED = 0.1
#: ... for this many steps
WINDOW = 10

#: learned-hold: a patrolling swarm is held once its best connected coverage has not risen by a factor 1 + GAIN ...
GAIN = 1e-3
#: ... for this many steps; it flies back to where it was best until every UAV is within TOL radii of it
STALE = 40
TOL = 0.02
#: learned-fill: a disk whose own share of the target is under this fraction of a disk's area is idle
IDLE = 0.01

_ANGLES = np.linspace(0.0, 2.0 * np.pi, POINTS, endpoint=False)
_NORMALS = np.stack([np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)


def exposed_points(pos: np.ndarray, radius: float, target: shapely.Geometry) -> np.ndarray:
    """(n, POINTS) whether each of the :data:`POINTS` points of each disk's circle lies on ``target`` and under
    no other disk (disks of ``radius`` at ``pos``, (n, 2)): the part of the boundary of their union on the
    target that each disk holds."""
    pos = np.asarray(pos, dtype=float)
    ring = pos[:, None, :] + radius * _NORMALS[None]  # (n, POINTS, 2)
    near = ((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1) < (2.0 * radius) ** 2  # only these disks can overlap
    np.fill_diagonal(near, False)  # a disk does not hide its own circle
    hidden = np.zeros(ring.shape[:2], dtype=bool)
    if (k := int(near.sum(1).max(initial=0))) > 0:  # each disk's overlapping neighbours, padded to the most any has
        nb = np.argsort(~near, axis=1, kind="stable")[:, :k]
        gap2 = ((ring[:, :, None, :] - pos[nb][:, None, :, :]) ** 2).sum(-1)  # (n, POINTS, k)
        hidden = ((gap2 <= radius**2) & np.take_along_axis(near, nb, axis=1)[:, None, :]).any(-1)
    return ~hidden & shapely.contains_xy(target, ring[..., 0], ring[..., 1])


def area_gradient(pos: np.ndarray, radius: float, target: shapely.Geometry) -> np.ndarray:
    """(n, 2) ``dA / dp_i`` for disks of ``radius`` at ``pos`` (n, 2), A the area of their union on ``target``:
    each circle's outward normal summed over its points on the target and under no other disk, times the arc
    each point stands for. Zero for a disk inside the target whose circle no other disk touches."""
    return _gradient(exposed_points(pos, radius, target), radius)


def _gradient(exposed: np.ndarray, radius: float) -> np.ndarray:
    return exposed.astype(float) @ _NORMALS * (2.0 * np.pi * radius / POINTS)


class PolishedPolicy(InnerActorView):
    """``inner`` (a link-keeping learned policy) until the swarm settles, then gradient ascent on its coverage."""

    def __init__(self, inner: LinkKeptPolicy, name: str = "learned-polish") -> None:
        self.inner, self.name = inner, name
        self.reset_state()

    @property
    def label(self) -> str:
        """The HUD's name: says when the swarm is being polished rather than flown by the actor."""
        return f"{self.name} (polishing)" if self.polishing else self.name

    def reset_state(self) -> None:
        """Forget the swarm: the inner policy flies until it settles."""
        self._live, self._watched = None, None
        self._restart()

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        self.inner.reset(env, seed)
        self.reset_state()

    def _watch(self, env: CoverageEnv) -> None:
        """Polish once the swarm is one component whose UAVs have moved at a mean speed under :data:`SETTLED`
        for :data:`WINDOW` steps (the actor's fixed point); a change of the live swarm, a split or a moved
        target starts the count again. A swarm still travelling along a band, or patrolling it, is never
        polished: its coverage is not at a fixed point for the ascent to finish."""
        live, m = tuple(env.live_index.tolist()), env.metrics()
        if live != self._live or not self._one_swarm(env, m) or env.target is not self._watched:
            self._live, self._watched = live, env.target
            self._restart()
            return
        if self.polishing:
            return
        speed = float(np.linalg.norm(env.world.state()[1][env.live_index], axis=1).mean())
        self._since = self._since + 1 if speed < SETTLED else 0
        self.polishing = self._since >= WINDOW or self._stalled(env, m)

    def _one_swarm(self, env: CoverageEnv, metrics: dict[str, float]) -> bool:
        """Whether the live swarm counts as one comm component (``metrics``: the env's, this step)."""
        return metrics.get("components", 2) == 1

    def _restart(self) -> None:
        """A new live swarm, a split or a moved target: the inner policy flies until the swarm settles again."""
        self._since, self.polishing = 0, False

    def _stalled(self, env: CoverageEnv, metrics: dict[str, float]) -> bool:
        """Whether to polish a swarm that has not come to rest (never, here); ``metrics``: the env's, this step."""
        return False

    def _goal(self, env: CoverageEnv, pos: np.ndarray) -> np.ndarray:
        """Where each live UAV's rest point is aimed: the ascent's goal, from the exposed points of the circles."""
        return self._ascent(env, pos, exposed_points(pos, env.scenario.coverage_radius, env.target))

    def _ascent(self, env: CoverageEnv, pos: np.ndarray, exposed: np.ndarray) -> np.ndarray:
        """One step up the gradient of the covered area, from :func:`exposed_points`' ``exposed``."""
        return pos + STEP * _gradient(exposed, env.scenario.coverage_radius)

    def _free(self, env: CoverageEnv) -> np.ndarray:
        """Indices (in ``env.live_index`` order) of the UAVs that fly their own thrust, links not kept: none."""
        return np.zeros(0, dtype=int)

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        self._watch(env)
        if not self.polishing:
            return self.inner.act(env, obs)
        a, b, c, d, coast = model = step_model(env.scenario.dt)  # cached per dt
        live = env.live_index
        positions, velocities = env.world.state()
        pos, vel = positions[live], velocities[live]
        goal = self._goal(env, pos)
        thrust = (goal - pos - (a + coast * c) * vel) / (b + coast * d)  # the rest point lands on the goal
        norm = np.linalg.norm(thrust, axis=1, keepdims=True)
        thrust = np.where(norm > 1.0, thrust / np.maximum(norm, 1e-12), thrust)
        kept = kept_thrust(env, thrust, model, len(live) <= self.inner.upto)
        free = self._free(env)
        kept[free] = thrust[free]
        names = set(obs)
        return {f"uav_{g}": kept[k].astype(np.float32) for k, g in enumerate(live.tolist()) if f"uav_{g}" in names}


class HeldPolicy(PolishedPolicy):
    """``learned-polish`` that also holds a swarm that never comes to rest (``learned-hold``).

    Small swarms patrol a band they cannot settle on: 3 UAVs of r 0.08 on a hollow pentagon or an anchor keep
    moving at mean speeds of 0.2-1.0 to the last step, covering 99.8% of the limit at one moment and 72% at
    another, so :class:`PolishedPolicy`'s rest rule never starts the ascent. Here, once the swarm's best
    connected coverage since it became one live component has not risen by a factor ``1 + GAIN`` for
    :data:`STALE` steps, each UAV aims its rest point at where it was when the swarm was best, and once every
    UAV is within ``TOL * r`` of it, the gradient ascent starts from there. A swarm that comes to rest is
    polished from where it rests, as :class:`PolishedPolicy` does."""

    def __init__(self, inner: LinkKeptPolicy, name: str = "learned-hold") -> None:
        super().__init__(inner, name)

    @property
    def label(self) -> str:
        """The HUD's name: says when the swarm flies back to its best placement, and when it is polished."""
        if self._best_at is not None:  # kept only from the stall until the swarm is back
            return f"{self.name} (back to its best)"
        return super().label

    def _restart(self) -> None:
        super()._restart()
        self._best, self._best_pos, self._best_at, self._stale = -1.0, None, None, 0

    def _stalled(self, env: CoverageEnv, metrics: dict[str, float]) -> bool:
        """Track the best connected coverage and where the swarm was then; stalled after :data:`STALE` steps
        without a rise by the factor ``1 + GAIN``, and the placement to go back to is kept."""
        coverage = float(metrics["connected_coverage"])
        if coverage > self._best:
            self._stale = 0 if coverage > self._best * (1.0 + GAIN) else self._stale + 1
            self._best, self._best_pos = coverage, env.world.positions()[env.live_index].copy()
        else:
            self._stale += 1
        if self._stale < STALE:
            return False
        self._best_at = self._best_pos
        return True

    def _goal(self, env: CoverageEnv, pos: np.ndarray) -> np.ndarray:
        """Where the swarm was best while it flies back there, then the gradient ascent's goal."""
        if self._best_at is None:
            return super()._goal(env, pos)
        goal = self._best_at
        if np.abs(goal - pos).max() < TOL * env.scenario.coverage_radius:
            self._best_at = None  # arrived: the ascent takes over from the next step
        return goal


class FilledPolicy(HeldPolicy):
    """``learned-hold`` whose ascent also moves a disk that covers nothing of its own (``learned-fill``).

    The gradient of a disk whose circle has no exposed point on the target (wholly off it, or wholly under
    other disks) is zero, so the ascent leaves it where it is: 12 UAVs of r 0.08 on a hexagonal frame end
    with one of them over the frame's hole in two of five episodes. Here such a UAV, if the part of the
    target only its disk covers is under :data:`IDLE` of a disk's area, aims its rest point at the nearest
    point of the target that no other disk covers."""

    def __init__(self, inner: LinkKeptPolicy, name: str = "learned-fill") -> None:
        super().__init__(inner, name)

    def _ascent(self, env: CoverageEnv, pos: np.ndarray, exposed: np.ndarray) -> np.ndarray:
        """The gradient's goal, an idle disk's aimed at the nearest gap instead."""
        goal = super()._ascent(env, pos, exposed)
        idle = np.flatnonzero(~exposed.any(1))
        if len(idle) == 0:
            return goal
        r, target = env.scenario.coverage_radius, env.target
        disks = shapely.buffer(shapely.points(pos), r, quad_segs=16)
        dist2 = ((pos[idle][:, None, :] - pos[None, :, :]) ** 2).sum(-1)  # (idle, n)
        dist2[np.arange(len(idle)), idle] = np.inf  # a disk does not cut itself away
        order = np.argsort(dist2, axis=1, kind="stable")  # each idle disk's others, nearest first
        own = shapely.intersection(disks[idle], target)  # the part of the target only the disk covers, cut down
        for k in range(len(pos) - 1):  # by one more disk at a time, for the disks it still has and that overlap it
            cut = ~shapely.is_empty(own) & (np.take_along_axis(dist2, order[:, k : k + 1], 1)[:, 0] < (2.0 * r) ** 2)
            if not cut.any():
                break
            own[cut] = shapely.difference(own[cut], disks[order[cut, k]])
        gap = None  # the target no disk covers, found once a step: an idle disk's gap is it and the disk's own part
        for i, part in zip(idle, own, strict=True):
            if part.area >= IDLE * np.pi * r * r:
                continue  # a disk over a piece of the target smaller than itself: its circle is off the target
            if gap is None:
                gap = shapely.difference(target, shapely.union_all(disks))
            here = shapely.Point(pos[i])
            ends = [shapely.get_coordinates(shapely.shortest_line(g, here))[0] for g in (gap, part) if not g.is_empty]
            if ends:  # the nearest point of the target that no other disk covers
                goal[i] = min(ends, key=lambda q: float(((q - pos[i]) ** 2).sum()))
        return goal
