"""Random scenarios: the half of the training mix that is no shipped scenario.

A random shape of ``agents.shapes`` (a free-form polygon, a corridor, rooms
joined by passages, a frame) scaled to 0.3-1.0 plane units^2 and centred,
so that 4-8 UAVs face both targets they can fill and ones too large to
fill; the wide mixes (:data:`WIDE_MIXES`) also draw the swarm size, the
coverage radius and the comm range, and size each target for its swarm.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sandbox.core.scenario import Scenario

from .shapes import frame_target, random_target, thin_target

#: the disk shares (``N pi r^2 / area``, log-uniform) the ``frames`` draws choose their swarm size for: from
#: a few UAVs strung along a long band to enough to fill it
FRAME_SHARES = (0.04, 1.6)
#: the share of the ``rooms`` and ``sparse`` mixes' random targets that are corridors or rooms joined by passages
THIN_SHARE = 1 / 3
#: the ``sparse`` mix's options, which the mixes named ``sparse+...`` extend
_SPARSE = {"thin": THIN_SHARE, "share_low": 0.15, "log_comm": True}
#: :func:`wide_scenario`'s options for each wide mix; ``sparse`` adds small swarms on large targets
#: (disk share from 15% on a log scale) and short comm ranges (log-uniform in 2r-1.0); ``fragments`` is
#: ``sparse`` with half its targets thin and comm ranges of 2r-6r, where a swarm spawned at random over
#: the world starts in pieces that must find each other before they can cover as one; ``+small``,
#: ``+few``, ``+dense``, ``+close`` and ``+frames`` add the draws of the :func:`wide_scenario` options of those names;
#: ``dense`` is those draws alone (full swarms only: a mix to learn them in, not a generalisation mix)
WIDE_MIXES: dict[str, dict[str, Any]] = {
    "wide": {},
    "rooms": {"thin": THIN_SHARE},
    "sparse": _SPARSE,
    "fragments": {"thin": 0.5, "share_low": 0.15, "log_comm": True, "comm_max_r": 6.0},
    "sparse+small": {**_SPARSE, "small": 0.25},
    "sparse+small-half": {**_SPARSE, "small": 0.5},
    "sparse+small+narrow": {**_SPARSE, "small": 0.25, "thin_ranges": "narrow"},
    "sparse+small+few": {**_SPARSE, "small": 0.25, "few": 0.2},
    "sparse+small+few+dense": {**_SPARSE, "small": 0.25, "few": 0.2, "dense": 0.25},
    "sparse+small+few+dense-half": {**_SPARSE, "small": 0.25, "few": 0.2, "dense": 0.5},
    "sparse+small+few+dense+close": {**_SPARSE, "small": 0.25, "few": 0.2, "dense": 0.25, "close": 0.2},
    "sparse+small+few+dense+frames": {**_SPARSE, "small": 0.25, "few": 0.2, "dense": 0.25, "frames": 0.25},
    "dense": {"dense": 1.0},
}
#: the swarm sizes and disk shares of the ``small`` draws: a few disks that must overlap to fill a free-form
#: target, where how precisely each one is placed decides the coverage
SMALL_COUNTS, SMALL_SHARES = (2, 5), (0.6, 1.2)
#: the disk shares (log-uniform) of the ``few`` draws: as many UAVs as a ``small`` draw on a target far
#: larger than their disks, where huddling at the meeting point covers a fraction of what spreading does
FEW_SHARES = (0.04, 0.6)
#: the swarm sizes (log-uniform) and disk shares (log-uniform) of the ``dense`` draws: many UAVs whose disks
#: could cover the target several times over, where the limit is the whole target and every gap left costs
DENSE_COUNTS, DENSE_SHARES = (8, 32), (1.6, 5.0)
#: the comm ranges (uniform, in coverage radii) of the ``close`` draws: shorter than a disk's diameter, so the
#: disks of any two linked UAVs overlap and a connected swarm covers less than its limit
CLOSE_COMM_R = (1.2, 2.0)


def random_scenario(base: Scenario, rng: np.random.Generator, max_agents: int) -> Scenario:
    """``base`` with a random free-form target, 4..``max_agents`` UAVs, a random comm range, spawn and rotation."""
    ring, holes = random_target(rng)
    return base.with_changes(
        name="random free-form target",
        target=tuple(tuple(p) for p in ring),
        holes=tuple(tuple(tuple(p) for p in h) for h in holes),
        count=int(rng.integers(4, max_agents + 1)),
        comm_range=float(rng.choice([0.35, 0.5, 0.5, 1.0])),
        placement="random",
        rotation="random",
        spawn="random",
        events=(),
        source="<random target>",
    )


def _log_count(rng: np.random.Generator, low: int, high: int, most: int | None = None) -> int:
    """A swarm size log-uniform in ``low``..``high`` (rounded), at most ``most``."""
    top = high if most is None else min(high, most)
    return int(np.clip(round(math.exp(rng.uniform(math.log(low), math.log(high)))), low, top))


def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    """A draw log-uniform in ``low``-``high`` (as many draws in each factor of the range)."""
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def _disk_share(rng: np.random.Generator, low: float) -> float:
    """The share ``N pi r^2 / area`` a wide-mix target is drawn for: uniform in 0.4-1.6, or log-uniform
    in ``low``-1.6 when ``low`` is below 0.4 (sparse swarms on large targets as often as dense ones)."""
    if low >= 0.4:
        return float(rng.uniform(0.4, 1.6))
    return _log_uniform(rng, low, 1.6)


def _count_for(area: float, share: float, radius: float, max_count: int) -> int:
    """The swarm size whose disks of ``radius`` could cover ``share`` of ``area``, within 2..``max_count``."""
    return int(np.clip(round(area * share / (math.pi * radius**2)), 2, max_count))


def _scaled_free_form(
    rng: np.random.Generator,
    count: int,
    radius: float,
    share_low: float = 0.4,
    shares: tuple[float, float] | None = None,
    log_shares: bool = False,
) -> tuple[list[list[float]], list[list[list[float]]]]:
    """A :func:`random_target` scaled so that ``count`` disks of ``radius`` could cover a
    :func:`_disk_share` of it (uniform in ``shares`` when given, log-uniform with ``log_shares``), as far
    as the world allows (a 1 x 0.5 rectangle if 100 draws all fail)."""
    import shapely

    for _ in range(100):
        ring, holes = random_target(rng)
        pts = np.array(ring)
        area = shapely.Polygon(ring, holes).area
        if shares and log_shares:
            share = _log_uniform(rng, *shares)
        elif shares:
            share = float(rng.uniform(*shares))
        else:
            share = _disk_share(rng, share_low)
        want = count * math.pi * radius**2 / share
        scale = math.sqrt(np.clip(want, 0.05, 1.6) / area)
        scale = min(scale, 0.95 / float(np.max(np.hypot(*pts.T))))  # fits the world at any rotation
        ring = (pts * scale).round(4).tolist()
        holes = [(np.array(h) * scale).round(4).tolist() for h in holes]
        if not shapely.Polygon(ring).is_valid:  # rounding the shrunk ring closed a thin part: draw again
            continue
        return ring, holes if shapely.Polygon(ring, holes).is_valid else []
    return [[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]], []


def _frame_draw(
    rng: np.random.Generator, radius: float, max_count: int
) -> tuple[int, list[list[float]], list[list[list[float]]]] | None:
    """:func:`wide_scenario`'s swarm size and target for a ``frames`` draw (None if 100 draws fail)."""
    import shapely

    for _ in range(100):
        drawn = frame_target(rng, radius)
        if drawn is not None:
            share = _log_uniform(rng, *FRAME_SHARES)
            return _count_for(shapely.Polygon(*drawn).area, share, radius, max_count), *drawn
    return None


def _drawn_target(
    rng: np.random.Generator, count: int, radius: float, thin: float, share_low: float, max_count: int, ranges: str
) -> tuple[int, list[list[float]], list[list[list[float]]]]:
    """:func:`wide_scenario`'s swarm size and target: a thin one with probability ``thin`` (the size chosen
    for it; :data:`THIN_RANGES` ``[ranges]``), else a free-form one scaled for ``count`` disks."""
    drawn = None
    if thin and rng.random() < thin:
        for _ in range(100):
            drawn = thin_target(rng, radius, ranges)
            if drawn is not None:
                break
    if drawn is None:
        return count, *_scaled_free_form(rng, count, radius, share_low)
    ring, area = drawn
    return _count_for(area, _disk_share(rng, share_low), radius, max_count), ring, []


def wide_scenario(
    base: Scenario,
    rng: np.random.Generator,
    max_count: int = 32,
    thin: float = 0.0,
    share_low: float = 0.4,
    log_comm: bool = False,
    comm_max_r: float = 0.0,
    small: float = 0.0,
    thin_ranges: str = "standard",
    few: float = 0.0,
    dense: float = 0.0,
    close: float = 0.0,
    frames: float = 0.0,
) -> Scenario:
    """The generalisation mix: 2..``max_count`` UAVs (log-uniform), r in 0.05-0.15, comm range in 2r-1.0
    (uniform, or log-uniform with ``log_comm``, so that short ranges are as common as long ones; with
    ``comm_max_r`` at most that many radii).

    The target is a random free-form shape (:func:`random_target`) rescaled so
    that the swarm's disks could cover 40% to 160% of it (``N pi r^2 / area``;
    from ``share_low`` on a log scale when it is below 0.4, see :func:`_disk_share`),
    as far as the 2 x 2 world allows; rotation, placement and spawn are random.
    With probability ``thin`` it is a corridor or rooms target instead
    (:func:`thin_target`, drawn at the disks' scale), and the swarm size is
    chosen for the same 40-160%. With probability ``small`` the swarm is
    instead 2-5 UAVs on a free-form target they could cover 60-120% of
    (:data:`SMALL_COUNTS`, :data:`SMALL_SHARES`); failing that, with probability
    ``few``, as many UAVs on a free-form target they could cover 4-60% of
    (:data:`FEW_SHARES`, log-uniform); failing both, with probability
    ``dense``, 8-32 UAVs on a free-form target they could cover 1.6-5 times
    over (:data:`DENSE_COUNTS`, :data:`DENSE_SHARES`, both log-uniform, as
    far as the world allows). With probability ``close`` (drawn after the
    comm range) the comm range is instead 1.2r-2r (:data:`CLOSE_COMM_R`,
    uniform), under the issue's 2r, as a scenario with large disks and a
    shipped short range has it. With probability ``frames`` (drawn before
    every other target) the target is instead a frame
    (:func:`frame_target`) and the swarm is sized for a disk share of
    :data:`FRAME_SHARES` (log-uniform). ``thin_ranges`` names the
    thin targets' widths and gaps (:data:`THIN_RANGES`: ``narrow`` lets
    corridors and passages be narrower than a disk and passages longer).
    """

    count = _log_count(rng, 2, max_count)
    radius = float(rng.uniform(0.05, 0.15))
    top = min(1.0, comm_max_r * radius) if comm_max_r else 1.0
    if log_comm:
        comm = float(math.exp(rng.uniform(math.log(2 * radius), math.log(top))))
    else:
        comm = float(rng.uniform(2 * radius, top))
    if close and rng.random() < close:
        comm = float(rng.uniform(CLOSE_COMM_R[0] * radius, CLOSE_COMM_R[1] * radius))
    framed = _frame_draw(rng, radius, max_count) if frames and rng.random() < frames else None
    tight = framed is None and bool(small) and rng.random() < small
    if framed is not None:
        count, ring, holes = framed
    elif tight or (few and rng.random() < few):
        count = int(rng.integers(SMALL_COUNTS[0], SMALL_COUNTS[1] + 1))
        shares = SMALL_SHARES if tight else FEW_SHARES
        ring, holes = _scaled_free_form(rng, count, radius, shares=shares, log_shares=not tight)
    elif dense and rng.random() < dense:
        count = _log_count(rng, *DENSE_COUNTS, most=max_count)
        ring, holes = _scaled_free_form(rng, count, radius, shares=DENSE_SHARES, log_shares=True)
    else:
        count, ring, holes = _drawn_target(rng, count, radius, thin, share_low, max_count, thin_ranges)
    return base.with_changes(
        name="random wide-mix target",
        target=tuple(tuple(p) for p in ring),
        holes=tuple(tuple(tuple(p) for p in h) for h in holes),
        count=count,
        coverage_radius=round(radius, 4),
        comm_range=round(comm, 4),
        placement="random",
        rotation="random",
        spawn="random",
        events=(),
        source="<random wide target>",
    )
