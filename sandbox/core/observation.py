"""What a UAV observes: one fixed-length vector per live agent.

Only what the paper lets a UAV know: its own state, where the target is
(Assumption 1: the target's position is known), what its own coverage disk sees
of the target, and the states of the agents it can reach through the comm
graph (Section 2.4; Algorithm 1's ``G_i^C``), nearest first, and the gap
view: where the target lies that no other UAV of its group covers
(:func:`gap_view`; the group's disks are what Eq. 6's ``mu(z_i)`` already
tells it), and its group's share of the live fleet (``fleet_share``: the one
number from outside its comm graph, the count of live UAVs a ground station
broadcasts; without it a UAV cannot tell a whole swarm of 3 from 3 of 32 that
have not met yet), and the meeting point: the target's point nearest its
centroid (:func:`meeting_point`; the centroid itself where it lies on the
target), a place every UAV can compute from Assumption 1 alone and which,
unlike the centroid of a ring or a frame, lies on the target, and the open
view: the target within 2r that no UAV of its group covers, itself included
(:func:`open_view`; the gap view counts what only it covers as a gap too, so
a tip left bare beside a UAV that covers ground of its own is lost in it),
and the cover ratio: how many times over the live swarm's disks could
cover the target, ``a = n pi r^2 / mu(T)`` stated as ``a / (1 + a)`` (0.5:
just once), from the same broadcast count as the fleet share (without it a
UAV cannot tell 32 disks that could cover the target three times over,
whose edge disks should reach past its edges to its corners, from a few
that could not cover it, whose disks should lie wholly on it),
and the cell view: the part of the target nearer to it than to any other
member of its group, its Voronoi cell on the target (:func:`cell_view`;
the cell whose centroid Lloyd's method steps a UAV to, from the positions
Algorithm 1's ``G_i^C`` already gives it; without it a UAV of a full swarm
reads where its cell lies only from its 8 nearest neighbours).
The layout is :data:`OBS_LAYOUT`; :data:`OBS_LAYOUT_ID` names it in saved
actors. Each layout appends to the one before (v3 adds the gap view to v2,
v4 the fleet share to v3, v5 the meeting point to v4, v6 the open view to
v5, v7 the cover ratio to v6, v8 the cell view to v7), so an actor saved
for an earlier one reads the first values of today's observation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import shapely
import shapely.ops

#: Neighbour slots in an observation (nearest reachable agents first).
NEIGHBOURS = 8
#: Target sensor: the UAV's centre plus 8 directions at r/2, r and 2r.
SENSOR_DIRS = 8
SENSOR_RINGS = (0.5, 1.0, 2.0)
#: Gap view: 8 sectors (from east, counter-clockwise) times distance bands with these outer edges, in radii.
GAP_SECTORS = 8
GAP_BANDS = (2.0, 4.0, 8.0, math.inf)
#: points of the grid inside the target on which the gap view counts area
GAP_POINTS = 600
#: most (UAV, point) pairs a gap view examines: larger swarms count on every k-th point (each worth k)
GAP_PAIRS = 200_000
#: the open view counts area in these fractions of a disk area, so that a bare tip of a few points shows
OPEN_UNIT = 0.1
#: the cell view states its centroid's offset in radii, shortened to at most this many
CELL_REACH = 4.0
BASE_LAYOUT: tuple[tuple[str, int], ...] = (
    ("self_pos", 2),  # position, world centre = 0, half-extent = 1
    ("self_vel", 2),  # velocity / top speed
    ("target_centroid", 2),  # centroid of the target minus own position
    ("target_box", 4),  # target's bounding box (xmin, ymin, xmax, ymax) minus own position
    ("target_sensor", 1 + len(SENSOR_RINGS) * SENSOR_DIRS),  # 1 where a sample point around the UAV lies in the target
    ("own_coverage", 1),  # mu(T & own disk) / disk area
    ("group_coverage", 1),  # mu(z_i) / mu(T): the coverage of the reachable set
    ("group_size", 1),  # (reachable agents - 1) / NEIGHBOURS
    ("ranges", 2),  # coverage radius, comm range
    ("neighbours", 5 * NEIGHBOURS),  # dx, dy, dvx / top speed, dvy / top speed, present; nearest first
)
OBS_LAYOUT = BASE_LAYOUT + (
    ("gaps", GAP_SECTORS * len(GAP_BANDS)),  # a / (1 + a): a the gap area in disk areas
    ("fleet_share", 1),  # reachable agents / live agents
    ("meeting_point", 2),  # the target's point nearest its centroid minus own position
    ("open_near", GAP_SECTORS),  # a / (1 + a): a the target within 2r no group member covers, in OPEN_UNITs
    ("cover_ratio", 1),  # a / (1 + a): a = live agents x disk area / mu(T), the times over they could cover it
    ("cell_centroid", 2),  # centroid of its Voronoi cell on the target minus own position, in radii (<= CELL_REACH)
    ("cell_area", 1),  # a / (1 + a): a the cell's area in disk areas
)
#: the values of layout v2 (:func:`build_observations`); the gap view, the fleet share, the meeting point, the
#: open view, the cover ratio and the cell view follow
BASE_OBS_SIZE = sum(n for _, n in BASE_LAYOUT)
OBS_SIZE = sum(n for _, n in OBS_LAYOUT)
OBS_LAYOUT_ID = "ddmdac-obs-v8:" + ",".join(f"{k}={n}" for k, n in OBS_LAYOUT)
#: Column slice of each OBS_LAYOUT entry.
OBS_SLICES: dict[str, slice] = {
    key: slice(start, start + width)
    for (key, width), start in zip(OBS_LAYOUT, np.cumsum([0] + [w for _, w in OBS_LAYOUT]).tolist())
}


class Frame(NamedTuple):
    """The per-episode constants of the observation."""

    shift: np.ndarray  # (4,): world centre x, y, then 0, 0 (subtracted from x, y, vx, vy)
    scale: np.ndarray  # (4,): world half-extent x, y, then top speed twice
    target: np.ndarray  # (6,): target centroid x, y, then its bounding box xmin, ymin, xmax, ymax
    meet: np.ndarray  # (2,): the meeting point (:func:`meeting_point`)
    radius: float  # coverage radius
    comm_range: float
    vmax: float  # top speed
    flat: np.ndarray  # (14,): shift, scale and target in one array (the C kernel's ``head``)


def make_frame(
    target: shapely.Geometry,
    world_center: np.ndarray,
    world_half: np.ndarray,
    vmax: float,
    radius: float,
    comm_range: float,
    meet: np.ndarray | None = None,
) -> Frame:
    """The :class:`Frame` of an episode whose target (in world coordinates) is ``target``; ``meet`` is its
    :func:`meeting_point` when the caller has it (a moved target's point, translated), else computed."""
    shift = np.array([world_center[0], world_center[1], 0.0, 0.0])
    scale = np.array([world_half[0], world_half[1], vmax, vmax])
    place = np.concatenate([np.array(target.centroid.coords[0]), np.array(target.bounds)])
    flat = np.concatenate([shift, scale, place])
    meet = meeting_point(target) if meet is None else np.asarray(meet, dtype=float)
    return Frame(shift, scale, place, meet, float(radius), float(comm_range), float(vmax), flat)


def meeting_point(target: shapely.Geometry) -> np.ndarray:
    """(2,) the point of ``target`` nearest its centroid: the centroid where it lies in the target (a
    convex target, an L's corner), else a point of the boundary around the hole or mouth that holds it
    (a ring, a frame, a C). Shapely's nearest-point search fixes one of several equally near points, the
    same one every time, so every UAV computes the same place."""
    centre = target.centroid
    if target.covers(centre):
        return np.array(centre.coords[0])
    return np.array(shapely.ops.nearest_points(target, centre)[0].coords[0])


def meeting_offsets(pv: np.ndarray, frame: Frame) -> np.ndarray:
    """(n, 2) float32 ``meeting_point`` values of agents ``pv`` ((n, >= 2) rows of x, y, ...)."""
    return (frame.meet - pv[:, 0:2]).astype(np.float32)


def cover_ratio(n: int, disk_area: float, target_area: float) -> float:
    """The ``cover_ratio`` value of each of ``n`` live agents (the same for all): ``a / (1 + a)`` with
    ``a = n * disk_area / target_area``, the times over their disks could cover the target."""
    a = n * disk_area / target_area if target_area > 0 else 0.0
    return a / (1.0 + a)


def cell_view(pos: np.ndarray, labels: np.ndarray, points: np.ndarray, radius: float, point_area: float) -> np.ndarray:
    """(n, 3) float32 the cell view: for each UAV i, its Voronoi cell on the target among i's component.

    ``points`` (P, 2) and their areas are :func:`gap_view`'s (every k-th past
    :data:`GAP_PAIRS`); i's cell is the points no other member of i's
    component (Eq. 2's comm graph) lies nearer to. Columns: the cell's
    centroid minus i's position, in radii, shortened to :data:`CELL_REACH`
    (:func:`shortened`; 0, 0 for an empty cell), then the cell's area ``a``
    in disk areas as ``a / (1 + a)``. Lloyd's method steps each UAV to the
    first; the second says how much of the target it answers for.
    Positions, labels and points share one frame; distances are the gap
    view's (float32 offsets, :func:`_dist2`), so that the C kernel, which
    computes the same view in its loop, draws the same cells.
    """
    n = len(pos)
    out = np.zeros((n, 3), dtype=np.float32)
    if n == 0 or len(points) == 0:
        return out
    points, point_area = gap_sample(n, points, point_area)
    pts = points.astype(np.float32)
    dist2 = _dist2(pos, pts)
    if labels.min() == labels.max():  # one group: the nearest of all
        mine = dist2 <= dist2.min(axis=0)
    else:
        order = np.argsort(labels, kind="stable")
        ranked = labels[order]
        starts = np.concatenate([[0], np.flatnonzero(np.diff(ranked)) + 1])
        nearest = np.minimum.reduceat(dist2[order], starts, axis=0)  # (groups, P): the nearest member's distance
        mine = dist2 <= nearest[np.searchsorted(ranked[starts], labels)]
    count = np.count_nonzero(mine, axis=1)
    centroid = mine @ pts.astype(np.float64) / np.maximum(count, 1)[:, None]
    out[:, 0:2] = shortened((centroid - pos) / radius, CELL_REACH)
    out[count == 0, 0:2] = 0.0
    area = count * (point_area / (math.pi * radius**2))
    out[:, 2] = area / (1.0 + area)
    return out


def shortened(v: np.ndarray, reach: float) -> np.ndarray:
    """Rows of ``v`` ((..., 2) vectors) scaled down to length ``reach`` where they are longer."""
    norm = np.sqrt(v[..., 0:1] ** 2 + v[..., 1:2] ** 2)
    return v * np.minimum(1.0, reach / np.maximum(norm, 1e-12))


def sensor_offsets(radius: float) -> np.ndarray:
    """(1 + 8 * 3, 2) offsets of the target sensor's sample points around a UAV."""
    ang = np.arange(SENSOR_DIRS) * 2 * math.pi / SENSOR_DIRS
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return np.concatenate([np.zeros((1, 2))] + [k * radius * ring for k in SENSOR_RINGS])


def target_sensor(target: shapely.Geometry, pos: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(n, points) bools: which sample points ``pos[i] + offsets`` lie inside ``target``."""
    return shapely.contains_xy(target, pos[:, 0:1] + offsets[:, 0], pos[:, 1:2] + offsets[:, 1])


def build_observations(
    pv: np.ndarray,
    near: np.ndarray,
    sensor: np.ndarray,
    own_cov: np.ndarray,
    group_cov: np.ndarray,
    group_size: np.ndarray,
    frame: Frame,
) -> np.ndarray:
    """(n, BASE_OBS_SIZE) float32 observations of the live agents, without the gap view.

    ``pv``: (n, 4) rows of x, y, vx, vy; ``near``: the neighbour table
    (:func:`sandbox.core.graph.neighbour_table`, -1 pads); ``sensor``: (n, 25)
    target-sensor bools; ``own_cov``, ``group_cov``, ``group_size``: the
    values of those OBS_LAYOUT entries (see its comments).
    """
    n = len(pv)
    out = np.empty((n, BASE_OBS_SIZE))
    s = OBS_SLICES
    out[:, s["self_pos"].start : s["self_vel"].stop] = (pv - frame.shift) / frame.scale
    out[:, s["target_centroid"].start : s["target_box"].stop] = frame.target - pv[:, [0, 1, 0, 1, 0, 1]]
    out[:, s["target_sensor"]] = sensor
    out[:, s["own_coverage"].start] = own_cov
    out[:, s["group_coverage"].start] = group_cov
    out[:, s["group_size"].start] = group_size
    out[:, s["ranges"]] = (frame.radius, frame.comm_range)
    present = near >= 0
    rel = pv[np.where(present, near, 0)] - pv[:, None, :]  # (n, k, 4): dx, dy, dvx, dvy
    rel[:, :, 2:4] /= frame.vmax
    rel[~present] = 0.0
    out[:, s["neighbours"]] = np.concatenate([rel, present[:, :, None]], axis=2).reshape(n, 5 * near.shape[1])
    return out.astype(np.float32)


def grid_points(target: shapely.Geometry, count: int) -> np.ndarray:
    """(P, 2) points of a regular grid inside ``target``, about ``count`` of them (each stands for area / P)."""
    return spaced_grid(target, math.sqrt(target.area / count))


def spaced_grid(target: shapely.Geometry, step: float) -> np.ndarray:
    """(P, 2) points of a square grid of spacing ``step`` inside ``target``, row by row from its south-west
    corner (each stands for ``step ** 2``)."""
    xmin, ymin, xmax, ymax = target.bounds
    xs, ys = np.meshgrid(np.arange(xmin + step / 2, xmax, step), np.arange(ymin + step / 2, ymax, step))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    return pts[shapely.contains_xy(target, pts[:, 0], pts[:, 1])]


def gap_sample(n: int, points: np.ndarray, point_area: float) -> tuple[np.ndarray, float]:
    """The points (and the area each stands for) a gap view of ``n`` UAVs counts on: all of them, or every
    k-th, worth k, past :data:`GAP_PAIRS` (UAV, point) pairs."""
    stride = -(-n * len(points) // GAP_PAIRS)
    return (points[::stride], point_area * stride) if stride > 1 else (points, point_area)


def gap_view(pos: np.ndarray, labels: np.ndarray, points: np.ndarray, radius: float, point_area: float) -> np.ndarray:
    """(n, 32) the gap view: for each UAV i, the target that no other UAV of i's component covers.

    ``points`` (P, 2) sample the target, each standing for ``point_area``; a
    point is a gap for i when it lies in no other member's coverage disk
    (Eq. 3's disks, members by Eq. 2's comm graph: the set whose coverage is
    Eq. 6's ``z_i``). Gap points are counted per sector around i (8, from
    east, counter-clockwise) and distance band (:data:`GAP_BANDS` radii);
    each count becomes an area ``a`` in disk areas, reported as
    ``a / (1 + a)``. Column ``sector * 4 + band``. Positions, labels and
    points share one frame. Past :data:`GAP_PAIRS` (UAV, point) pairs (more
    than 333 UAVs on 600 points) every k-th point is counted, worth k, so
    that the cost stays linear in the swarm.
    """
    return coverage_views(pos, labels, points, radius, point_area)[0]


def open_view(pos: np.ndarray, labels: np.ndarray, points: np.ndarray, radius: float, point_area: float) -> np.ndarray:
    """(n, 8) the open view: for each UAV i, the target within 2r of i that no UAV of i's component covers.

    The points and their areas are :func:`gap_view`'s (the same every-k-th
    points past :data:`GAP_PAIRS`). A point is open for i when it lies in
    no coverage disk of i's component, i's own included (Eq. 6's ``z_i``
    misses it: covering it raises ``mu(z_i)``), and within the gap view's
    first band, 2r, of i. Open points are counted per sector around i (8,
    from east, counter-clockwise); each count becomes an area ``a`` in
    :data:`OPEN_UNIT` disk areas, reported as ``a / (1 + a)``. Beyond 2r
    the open ground is the gap view's: no point there lies in i's disk.
    """
    return coverage_views(pos, labels, points, radius, point_area)[1]


def coverage_views(
    pos: np.ndarray, labels: np.ndarray, points: np.ndarray, radius: float, point_area: float
) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`gap_view`, :func:`open_view`) of the same UAVs, from one pass over the (UAV, point) pairs and
    one count of coverers per (component, point): what the backends write into every observation."""
    n, width = len(pos), GAP_SECTORS * len(GAP_BANDS)
    if n == 0 or len(points) == 0:
        return np.zeros((n, width), dtype=np.float32), np.zeros((n, GAP_SECTORS), dtype=np.float32)
    points, point_area = gap_sample(n, points, point_area)
    dist2, local = _polar(pos, points)
    cover = dist2 < radius * radius
    n_pts = len(points)
    who, where = np.nonzero(cover)  # a point lies in few disks: count coverers per (component, point)
    per_comp = np.bincount(labels[who] * n_pts + where, minlength=(int(labels.max()) + 1) * n_pts)
    mine = np.minimum(per_comp, 2).astype(np.uint8).reshape(-1, n_pts)[labels]  # (n, P): i's group's, capped
    sector = local // np.uint8(len(GAP_BANDS))  # the open view's column; GAP_SECTORS where not open
    sector[~((mine == 0) & (dist2 < (GAP_BANDS[0] * radius) ** 2))] = GAP_SECTORS  # no member covers it, in 2r
    for edge in GAP_BANDS[:-1]:  # local: sector * bands + band, one byte per (UAV, point); width where no gap
        local += (dist2 >= (edge * radius) ** 2).view(np.uint8)
    local[mine != cover] = width  # a gap: no other member covers the point (all coverers are i, or none)
    gap = _squashed(local, width, point_area / (math.pi * radius**2))
    return gap, _squashed(sector, GAP_SECTORS, point_area / (OPEN_UNIT * math.pi * radius**2))


def _polar(pos: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where each point lies from each UAV, (n, P) both: the squared distance in float32 (offsets taken in
    float32) and the first gap-view column of its sector (sector * bands, one byte)."""
    dx, dy = _offsets(pos, points.astype(np.float32))
    key = (dy < 0).view(np.uint8) * np.uint8(4) + (dx < 0).view(np.uint8) * np.uint8(2)
    key += (np.abs(dy) > np.abs(dx)).view(np.uint8)
    return dx * dx + dy * dy, _OCTANT[key]


def _offsets(pos: np.ndarray, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, P) float32 x and y offsets of float32 points ``pts`` from each UAV (its position cast to float32)."""
    p32 = pos.astype(np.float32)
    return pts[None, :, 0] - p32[:, 0:1], pts[None, :, 1] - p32[:, 1:2]


def _dist2(pos: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """(n, P) float32 squared distances of float32 points ``pts`` from each UAV, as :func:`_polar` has them."""
    dx, dy = _offsets(pos, pts)
    return dx * dx + dy * dy


def _squashed(cells: np.ndarray, width: int, unit: float) -> np.ndarray:
    """(n, width) float32 ``a / (1 + a)``, ``a`` the count of each row's ``cells`` (column indices, ``width``
    where a point is not counted) times ``unit``."""
    n = len(cells)
    flat = cells + (np.arange(n, dtype=np.int32) * (width + 1))[:, None]
    counts = np.bincount(flat.ravel(), minlength=n * (width + 1)).reshape(n, width + 1)[:, :width]
    area = counts * unit
    return (area / (1.0 + area)).astype(np.float32)


#: the first column (sector * bands) of a direction's sector (45 degrees each, from east,
#: counter-clockwise), indexed by 4 * (dy < 0) + 2 * (dx < 0) + (|dy| > |dx|)
_OCTANT = np.array([0, 1, 3, 2, 7, 6, 4, 5], dtype=np.uint8) * np.uint8(len(GAP_BANDS))
