"""Reward options of training; the paper's Eq. 9 (the env's reward) is the default.

``difference``: each UAV's marginal contribution to the swarm's objective,
``D_i = G(all) - G(all but i)`` (Wolpert and Tumer's difference reward),
where ``G`` is the best-covered connected component's coverage of the
target. A UAV outside that component adds nothing (``D_i = 0``); inside it,
``D_i`` is the area only it covers, plus everything that falls off when it
is a bridge whose removal splits the component. It keeps Eq. 9's scale
(100 x a fraction of the target area) and its collision penalty factor.
Coverage is counted on a fixed set of points sampled inside the target, so
it is an approximation of the exact areas; evaluation always reports the
env's exact Eq. 9 figures.

``rendezvous``: the difference reward plus a potential-based pull
(Ng, Harada and Russell's shaping, ``F_i = gamma Phi(o_i') - Phi(o_i)``)
toward the target's centroid, the one place every UAV knows, weighted by the
share of the live fleet that the UAV's group lacks
(:func:`rendezvous_potential`). Groups that have not met are paid for
closing on the place where they would meet; a whole swarm feels no pull.

``meet``: ``rendezvous`` with the pull toward the meeting point instead (the
target's point nearest its centroid, observation layout v5), which lies on
the target where the centroid of a ring, a frame or a C does not.

``meet-share``: ``meet`` with the difference reward divided by the live
swarm's limit ``min(1, n pi r^2 / mu(T))`` (:func:`limit_share`), so that
a UAV is paid in shares of what the swarm could cover: 3 disks on a target
they could cover 5% of earn what 3 disks on one they could fill earn,
where Eq. 9's scale pays them a twentieth. Within an episode of fixed
swarm size this is a constant factor; the pull is not scaled.

``meet-gap``: ``meet`` plus, in a swarm whose disks could cover the whole
target (limit 1), a second potential-based pull (:func:`gap_potential`) on
each UAV that covers no point of the target alone, toward the nearest point
of the target that no UAV covers. In such a swarm a redundant UAV earns no
difference reward wherever it hovers near covered ground, so nothing tells
it where the holes are (the tips of a star, the corners of a triangle).

``meet-cell``: ``meet-gap`` plus, in the same swarms, a pull on every other
UAV toward the nearest uncovered point of its own Voronoi cell (the points
nearer to it than to any other UAV), 0 where its cell has none: each hole
pulls the UAV whose cell it lies in, the part of Lloyd's centroid step that
fills holes. Where the star's tips stay uncovered, the UAVs next to them
cover ground of their own, so ``meet-gap`` leaves them unpulled, and the
difference reward pays the few points they would gain too little to learn.

``meet-fill``: ``meet-cell`` with the difference reward counted on disks
shrunk, in a swarm whose disks could cover the target more than once, to
the radius at which they could just cover it once (:func:`fill_radius`,
``sqrt(mu(T) / (n pi))``). Where the disks overlap two or three times
over, the union of the true disks is nearly the whole target wherever
the swarm hovers, so a clump and an even spread are paid almost alike;
the union of the shrunk disks is not (32 UAVs of r 0.15 on held-out set
14's arrow: 62% for the bundled actor's clump, 77% for ``lloyd``, 89% for
``lloyd-fine``, against 98.1, 99.7 and 100% with the true disks).
Swarms that cannot cover the target more than once are paid as under
``meet-cell``. Measured, it did not lift the full swarms (docs/training.md,
run ZU).

``meet-centroid``: ``meet-cell`` plus, in the same swarms (limit 1), a
third potential-based pull on every UAV toward the centroid of its own
Voronoi cell of the target (:func:`centroid_potential`): the fixed point
of coverage control's locational cost (Cortes, Martinez, Karatas and
Bullo, 2004), which Lloyd's iteration reaches. Where the disks could
cover the target two or three times over, the difference reward is flat
wherever a redundant UAV hovers on covered ground, and the hole pulls act
only where a hole is; a UAV in a crowd has a cell smaller than its
neighbours' far from the crowd, and its centroid lies away from the
crowd, so the crowd spreads before holes open. No teacher is queried and
nothing is imitated: the pull is a potential of the UAV's position and
its neighbours', like the others. Measured, it did not lift the full
swarms either (docs/training.md, runs ZZ and ZEZ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_SLICES, grid_points


@dataclass(frozen=True)
class RewardOption:
    """What a reward option pays in place of Eq. 9, part by part (the module docstring says why)."""

    difference: bool = True  #: the difference reward ``D_i`` in place of Eq. 9's ``r_i``
    pull_to: str | None = None  #: :data:`OBS_SLICES` name of the place :func:`rendezvous_potential` pulls toward
    share: bool = False  #: ``D_i`` divided by the live swarm's limit (:func:`limit_share`)
    gap: bool = False  #: :func:`gap_potential`'s second pull, in swarms whose limit is 1
    cells: bool = False  #: that pull's own-cell part for the UAVs that cover ground alone
    fill: bool = False  #: ``D_i`` counted on disks of :func:`fill_radius`
    centroid: bool = False  #: :func:`centroid_potential`'s pull, in swarms whose limit is 1


#: every ``train --reward`` option
OPTIONS: dict[str, RewardOption] = {
    "eq9": RewardOption(difference=False),
    "difference": RewardOption(),
    "rendezvous": RewardOption(pull_to="target_centroid"),
    "meet": RewardOption(pull_to="meeting_point"),
    "meet-share": RewardOption(pull_to="meeting_point", share=True),
    "meet-gap": RewardOption(pull_to="meeting_point", gap=True),
    "meet-cell": RewardOption(pull_to="meeting_point", gap=True, cells=True),
    "meet-fill": RewardOption(pull_to="meeting_point", gap=True, cells=True, fill=True),
    "meet-centroid": RewardOption(pull_to="meeting_point", gap=True, cells=True, centroid=True),
}
REWARDS = tuple(OPTIONS)
#: ``rendezvous``'s pull: reward per unit of distance to the target's centroid, for a UAV with no group
PULL = 10.0
#: sample points inside the target on which the difference reward counts coverage
POINTS = 1000


def target_points(env: CoverageEnv, count: int = POINTS) -> np.ndarray:
    """(P, 2) points of a regular grid inside the env's (placed) target, about ``count`` of them."""
    return grid_points(env.target, count)


def limit_share(env: CoverageEnv) -> float:
    """``meet-share``'s divisor: the live swarm's limit ``min(1, n pi r^2 / mu(T))`` (at least 1e-6)."""
    from sandbox.core.recovery import coverage_limit

    return max(coverage_limit(len(env.live_index), env.scenario.coverage_radius, env.target_area), 1e-6)


def fill_radius(env: CoverageEnv) -> float:
    """``meet-fill``'s disk radius: ``min(r, sqrt(mu(T) / (n pi)))`` for the ``n`` live UAVs, the radius at
    which their disks could just cover the target once (``r`` itself where they could not cover it more)."""
    n, r = len(env.live_index), env.scenario.coverage_radius
    return min(r, float(np.sqrt(env.target_area / (n * np.pi)))) if n else r


def _components(adj: np.ndarray) -> np.ndarray:
    """Connected-component labels of a batch of graphs: ``adj`` (B, N, N) bool -> (B, N), each node labelled
    with the lowest index in its component (label propagation; N rounds at most)."""
    b, n, _ = adj.shape
    labels = np.broadcast_to(np.arange(n), (b, n)).copy()
    big = np.iinfo(labels.dtype).max
    while True:
        new = np.where(adj, labels[:, None, :], big).min(-1)
        if np.array_equal(new, labels):
            return labels
        labels = new


def difference_rewards(
    env: CoverageEnv, points: np.ndarray, penalty: np.ndarray, radius: float | None = None
) -> np.ndarray:
    """``100 * p_i * D_i / P`` for the live UAVs in ``env.live_index`` order; ``penalty`` is Eq. 7's ``p_i``.
    Coverage is counted on disks of ``radius`` (the scenario's coverage radius unless given).

    All N graphs "the swarm without UAV i" and the full swarm are labelled in
    one batch; each graph's best component is the one covering most points.
    """
    s = env.state_arrays()
    pos = s["positions"][s["live_index"]]
    n = len(pos)
    if n == 0 or not len(points):
        return np.zeros(n)
    d = pos[:, None, :] - pos[None, :, :]
    adj = (d**2).sum(-1) <= s["comm_range"] ** 2  # (N, N), self-loops included
    px, py = points[:, 0].astype(np.float32), points[:, 1].astype(np.float32)
    p32 = pos.astype(np.float32)
    dx, dy = px[None, :] - p32[:, 0:1], py[None, :] - p32[:, 1:2]
    r = s["coverage_radius"] if radius is None else radius
    cover = (dx * dx + dy * dy <= np.float32(r**2)).astype(np.float32)  # (N, P)
    keep = ~np.eye(n + 1, n, k=-1, dtype=bool)  # row 0: everyone; row i + 1: all but UAV i
    graphs = adj[None] & keep[:, :, None] & keep[:, None, :]
    labels = _components(graphs)  # (N + 1, N)
    member = ((labels[:, None, :] == np.arange(n)[None, :, None]) & keep[:, None, :]).astype(np.float32)
    best = ((member @ cover) > 0).sum(-1).max(-1)  # (N + 1,): points covered by each graph's best component
    return 100.0 * penalty * (best[0] - best[1:]) / len(points)


def rendezvous_potential(
    obs: np.ndarray, pull: float = PULL, toward: slice = OBS_SLICES["target_centroid"]
) -> np.ndarray:
    """``Phi(o) = -pull (1 - fleet share) |place - own position|`` for observation rows ``obs`` (n, OBS_SIZE):
    0 for a UAV whose group is the whole live swarm, lower the farther a UAV of a small group is from the
    place whose offset the columns ``toward`` hold (the target's centroid; :attr:`RewardOption.pull_to`)."""
    dist = np.linalg.norm(obs[:, toward], axis=1)
    return -pull * (1.0 - obs[:, OBS_SLICES["fleet_share"].start]) * dist


def square_distances(pos: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(n, P) squared distances from each UAV at ``pos`` (n, 2) to each of ``points`` (P, 2): what the pulls of
    full swarms measure, computed once per step for all of them."""
    return ((points[None, :, :] - pos[:, None, :]) ** 2).sum(-1)


def gap_potential(
    pos: np.ndarray,
    points: np.ndarray,
    radius: float,
    pull: float = PULL,
    cells: bool = False,
    d2: np.ndarray | None = None,
) -> np.ndarray:
    """``meet-gap``'s second potential for UAVs at ``pos`` (n, 2):
    ``Phi_i = -pull * |p_i - nearest uncovered point|`` for each UAV that covers no point of ``points``
    alone, 0 for the others and for every UAV when no point is uncovered. With ``cells`` (``meet-cell``)
    each other UAV gets ``-pull * |p_i - nearest uncovered point of its Voronoi cell|`` (the points nearer
    to it than to any other UAV; ties to the lower index), 0 where its cell has none. The caller applies it
    only to swarms whose limit is 1; ``d2``: :func:`square_distances` of ``pos`` and ``points``, when it has them."""
    n = len(pos)
    if n == 0 or not len(points):
        return np.zeros(n)
    d2 = square_distances(pos, points) if d2 is None else d2
    cover = d2 <= radius**2
    count = cover.sum(0)
    holes = count == 0
    if not holes.any():
        return np.zeros(n)
    alone = (cover & (count == 1)[None, :]).any(1)
    to_holes = d2[:, holes]
    nearest = np.sqrt(to_holes.min(1))
    own = np.zeros(n)
    if cells:  # each hole's owner is the UAV whose Voronoi cell it lies in; each UAV its nearest owned hole
        owner = to_holes.argmin(0)
        best = np.full(n, np.inf)
        np.minimum.at(best, owner, to_holes[owner, np.arange(len(owner))])
        own = np.where(np.isfinite(best), -pull * np.sqrt(best), 0.0)
    return np.where(alone, own, -pull * nearest)


def centroid_potential(
    pos: np.ndarray, points: np.ndarray, pull: float = PULL, d2: np.ndarray | None = None
) -> np.ndarray:
    """``meet-centroid``'s third potential for UAVs at ``pos`` (n, 2): ``Phi_i = -pull * |p_i - c_i|``, with
    ``c_i`` the centroid of the points of ``points`` (the target) nearer to UAV i than to any other (its
    Voronoi cell of the target; ties to the lower index), 0 for a UAV whose cell holds no point. The caller
    applies it only to swarms whose limit is 1; ``d2`` as :func:`gap_potential` takes it."""
    n = len(pos)
    if n == 0 or not len(points):
        return np.zeros(n)
    owner = (square_distances(pos, points) if d2 is None else d2).argmin(0)  # (P,)
    count = np.bincount(owner, minlength=n)
    sums = np.stack([np.bincount(owner, points[:, k], minlength=n) for k in range(2)], 1)
    centroid = sums / np.maximum(count, 1)[:, None]
    return np.where(count > 0, -pull * np.linalg.norm(pos - centroid, axis=1), 0.0)
