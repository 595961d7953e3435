"""Connectivity, coverage and reward as pure functions of arrays.

Nothing here knows about pymunk or pygame: every function takes positions
(an ``(N, 2)`` float array) and scalars and returns arrays, so the reward can
be unit-tested against hand-computed cases and reused by the renderer, the
baselines and the evaluation code.

Paper references are to DDMDAC (``shared/paper/ddmdac.md``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import shapely

#: Below this many agents the O(N^2) distance matrix is cheaper than a tree.
DENSE_LIMIT = 128

#: quad_segs for shapely circles: a 64-gon, area error 0.16% (< 0.2%).
EXACT_QUAD_SEGS = 16


class Graph(NamedTuple):
    """The communication graph of Eq. 2 and its connected components."""

    edges: np.ndarray  # (E, 2) int, i < j, d_ij <= comm_range
    labels: np.ndarray  # (N,) component id per agent, 0..K-1 in order of first agent
    count: int  # K, the number of components


def comm_edges(pos: np.ndarray, comm_range: float) -> np.ndarray:
    """Eq. 2: the pairs (i, j), i < j, with ``|A_i A_j| <= comm_range``.

    Small swarms use a dense distance matrix; larger ones a shapely STRtree,
    so the cost grows with the number of links, not with N^2.
    """
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    if n <= DENSE_LIMIT:
        diff = pos[:, None, :] - pos[None, :, :]
        d2 = np.einsum("ijk,ijk->ij", diff, diff)
        i, j = np.nonzero(np.triu(d2 <= comm_range * comm_range, 1))
        return np.stack([i, j], axis=1).astype(np.int64)
    pts = shapely.points(pos)
    tree = shapely.STRtree(pts)
    i, j = tree.query(pts, predicate="dwithin", distance=comm_range)
    keep = i < j
    return np.stack([i[keep], j[keep]], axis=1).astype(np.int64)


def components(n: int, edges: np.ndarray) -> tuple[np.ndarray, int]:
    """Algorithm 1's result for every agent at once: component labels.

    Two agents share a label exactly when one is reachable from the other
    through the comm graph. Vectorized union-find (hooking roots onto the
    smaller root, then pointer jumping) instead of one DFS per agent.
    Labels are renumbered 0..K-1 in order of each component's lowest index.
    """
    parent = np.arange(n)
    if len(edges):
        a, b = edges[:, 0], edges[:, 1]
        while True:
            ra, rb = parent[a], parent[b]
            differ = ra != rb
            if not differ.any():
                break
            lo = np.minimum(ra[differ], rb[differ])
            hi = np.maximum(ra[differ], rb[differ])
            np.minimum.at(parent, hi, lo)
            while True:  # pointer jumping until every node points at a root
                grand = parent[parent]
                if np.array_equal(grand, parent):
                    break
                parent = grand
    _, labels = np.unique(parent, return_inverse=True)
    return labels.astype(np.int64), int(labels.max()) + 1 if n else 0


def comm_graph(pos: np.ndarray, comm_range: float) -> Graph:
    """Eq. 2 links plus the reachable sets (Algorithm 1) as labels."""
    edges = comm_edges(pos, comm_range)
    labels, count = components(len(pos), edges)
    return Graph(edges, labels, count)


def collision_pairs(pos: np.ndarray, body_radius: float | np.ndarray) -> np.ndarray:
    """Eq. 8's test: pairs (i, j), i < j, with ``f_i + f_j > d_ij``."""
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    radii = np.broadcast_to(np.asarray(body_radius, dtype=float), (n,))
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    reach = 2 * float(radii.max())
    cand = comm_edges(pos, reach)
    if not len(cand):
        return cand
    d = np.linalg.norm(pos[cand[:, 0]] - pos[cand[:, 1]], axis=1)
    hit = radii[cand[:, 0]] + radii[cand[:, 1]] > d
    return cand[hit]


def collision_penalty(n: int, pairs: np.ndarray, labels: np.ndarray, discount: float) -> np.ndarray:
    """Eqs. 7-8: ``p_i = prod_j w(ij)`` over the agents j reachable from i.

    ``w(ij)`` is ``discount`` (gamma_r) for each colliding pair and 1
    otherwise, so every collision of agent i with a reachable agent costs a
    factor gamma_r (1% for the paper's 0.99). Pairs in different components
    are ignored, as Eq. 7 ranges over ``G_i^C`` only.
    """
    hits = np.zeros(n, dtype=np.int64)
    if len(pairs):
        same = labels[pairs[:, 0]] == labels[pairs[:, 1]]
        p = pairs[same]
        np.add.at(hits, p[:, 0], 1)
        np.add.at(hits, p[:, 1], 1)
    return np.power(float(discount), hits)


def coverage_reward(penalty: np.ndarray, covered_area: np.ndarray, target_area: float) -> np.ndarray:
    """Eq. 9: ``r_i = 100 * p_i * mu(z_i) / mu(T)``."""
    return 100.0 * np.asarray(penalty) * np.asarray(covered_area) / float(target_area)


def circle_area_error(quad_segs: int = EXACT_QUAD_SEGS) -> float:
    """Relative area lost by shapely's polygonal circle with ``quad_segs``."""
    n = 4 * quad_segs
    return 1.0 - n * math.sin(2 * math.pi / n) / (2 * math.pi)


class ExactCoverage:
    """Eqs. 3-6 with shapely: ``mu(T & union of disks)`` per component.

    Disks are 64-gons (area error 0.16%). Used for evaluation, the GIFs and
    the viewer's shading; training uses :class:`RasterCoverage`.
    """

    def __init__(self, target: shapely.Geometry, radius: float, quad_segs: int = EXACT_QUAD_SEGS) -> None:
        self.target = target
        self.radius = float(radius)
        self.quad_segs = quad_segs
        self.area = float(target.area)
        shapely.prepare(self.target)

    def disks(self, pos: np.ndarray) -> np.ndarray:
        return shapely.buffer(shapely.points(np.asarray(pos, dtype=float)), self.radius, quad_segs=self.quad_segs)

    def covered(self, pos: np.ndarray) -> shapely.Geometry:
        """Eq. 6, ``z = T & pi``, for the disks at ``pos`` (any subset)."""
        if len(pos) == 0:
            return shapely.Polygon()
        disks = self.disks(pos)
        disks = disks[shapely.intersects(self.target, disks)]
        if len(disks) == 0:
            return shapely.Polygon()
        return shapely.intersection(self.target, shapely.union_all(disks))

    def component_areas(self, pos: np.ndarray, labels: np.ndarray, count: int) -> np.ndarray:
        """``mu(z)`` of each component's union (Eqs. 3-6), shape ``(count,)``."""
        pos = np.asarray(pos, dtype=float)
        out = np.zeros(count)
        if not len(pos):
            return out
        disks = self.disks(pos)
        touching = shapely.intersects(self.target, disks)
        for k in np.unique(labels[touching]):
            members = disks[touching & (labels == k)]
            out[k] = shapely.intersection(self.target, shapely.union_all(members)).area
        return out

    def own_areas(self, pos: np.ndarray) -> np.ndarray:
        """Each agent's own ``mu(T & c(A_i))``."""
        if len(pos) == 0:
            return np.zeros(0)
        return shapely.area(shapely.intersection(self.target, self.disks(pos)))

    def total_area(self, pos: np.ndarray) -> float:
        return float(self.covered(pos).area)


class RasterCoverage:
    """Fast Eqs. 3-6: the target as a raster of weighted sample cells.

    Each cell of side ``h`` carries the part of its area inside the target
    (2x2 supersampled, rescaled so the weights sum to ``mu(T)`` exactly); a
    disk covers the cells whose centres lie within ``radius``. With the
    default resolution (``h = radius / 24``) it agrees with
    :class:`ExactCoverage` within a few hundredths of a percentage point on
    the shipped scenarios (see ``tests/test_geometry.py``).
    """

    def __init__(self, target: shapely.Geometry, radius: float, cells_per_radius: int = 24) -> None:
        self.target = target
        self.radius = float(radius)
        self.area = float(target.area)
        h = self.radius / cells_per_radius
        minx, miny, maxx, maxy = target.bounds
        nx = max(1, int(math.ceil((maxx - minx) / h)))
        ny = max(1, int(math.ceil((maxy - miny) / h)))
        self.h = h
        self.origin = np.array([minx, miny])
        self.xs = minx + (np.arange(nx) + 0.5) * h
        self.ys = miny + (np.arange(ny) + 0.5) * h
        sub = (np.array([0.25, 0.75]) - 0.5) * h
        gx, gy = np.meshgrid(self.xs, self.ys)
        inside = np.zeros(gx.shape)
        for ox in sub:
            for oy in sub:
                inside += shapely.contains_xy(target, gx + ox, gy + oy)
        weights = inside / 4.0
        total = weights.sum()
        if total > 0:
            weights *= self.area / total
        self.weights = weights  # (ny, nx)
        self._scratch = np.zeros(weights.shape, dtype=bool)
        self._r_cells = int(math.ceil(self.radius / h)) + 1

    def _window(self, p: np.ndarray) -> tuple[slice, slice, np.ndarray] | None:
        """Cells of the raster touched by the disk at ``p`` and its mask."""
        h, r = self.h, self.radius
        cx = int(math.floor((p[0] - self.origin[0]) / h))
        cy = int(math.floor((p[1] - self.origin[1]) / h))
        ny, nx = self.weights.shape
        x0, x1 = max(cx - self._r_cells, 0), min(cx + self._r_cells + 1, nx)
        y0, y1 = max(cy - self._r_cells, 0), min(cy + self._r_cells + 1, ny)
        if x0 >= x1 or y0 >= y1:
            return None
        dx = self.xs[x0:x1] - p[0]
        dy = self.ys[y0:y1] - p[1]
        mask = (dy * dy)[:, None] + (dx * dx)[None, :] <= r * r
        return slice(y0, y1), slice(x0, x1), mask

    def own_areas(self, pos: np.ndarray) -> np.ndarray:
        out = np.zeros(len(pos))
        for i, p in enumerate(np.asarray(pos, dtype=float)):
            win = self._window(p)
            if win is not None:
                ys, xs, mask = win
                out[i] = self.weights[ys, xs][mask].sum()
        return out

    def component_areas(self, pos: np.ndarray, labels: np.ndarray, count: int) -> np.ndarray:
        pos = np.asarray(pos, dtype=float)
        out = np.zeros(count)
        windows: dict[int, list[tuple[slice, slice, np.ndarray]]] = {}
        for i, p in enumerate(pos):
            win = self._window(p)
            if win is not None:
                windows.setdefault(int(labels[i]), []).append(win)
        scratch = self._scratch
        for k, wins in windows.items():
            if len(wins) == 1:
                ys, xs, mask = wins[0]
                out[k] = self.weights[ys, xs][mask].sum()
                continue
            y0 = min(w[0].start for w in wins)
            y1 = max(w[0].stop for w in wins)
            x0 = min(w[1].start for w in wins)
            x1 = max(w[1].stop for w in wins)
            scratch[y0:y1, x0:x1] = False
            for ys, xs, mask in wins:
                scratch[ys, xs] |= mask
            out[k] = self.weights[y0:y1, x0:x1][scratch[y0:y1, x0:x1]].sum()
        return out

    def total_area(self, pos: np.ndarray) -> float:
        pos = np.asarray(pos, dtype=float)
        return float(self.component_areas(pos, np.zeros(len(pos), dtype=np.int64), 1)[0]) if len(pos) else 0.0


def largest_component(labels: np.ndarray, count: int, areas: np.ndarray | None = None) -> int:
    """The component with most agents (ties: more covered area, then lower id)."""
    if count == 0:
        return -1
    sizes = np.bincount(labels, minlength=count)
    key = sizes.astype(float)
    if areas is not None:
        key = key + np.asarray(areas) / (np.max(areas) + 1.0) * 0.5
    return int(np.argmax(key))
