"""Connectivity, coverage and reward as pure functions of arrays.

Nothing here knows about pymunk or pygame: every function takes positions
(an ``(N, 2)`` float array) and scalars and returns arrays, so the reward can
be unit-tested against hand-computed cases and reused by the renderer, the
baselines and the evaluation code.

Paper references are to DDMDAC (``shared/paper/ddmdac.md``).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import shapely

from . import kernel

#: Below this many agents the O(N^2) distance matrix is cheaper than a tree.
DENSE_LIMIT = 128

#: Up to this many agents :func:`components` runs plain Python union-find.
SMALL_GRAPH = 64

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
    if n <= SMALL_GRAPH:
        return _components_small(n, edges)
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


def _components_small(n: int, edges: np.ndarray) -> tuple[np.ndarray, int]:
    """:func:`components` for a few agents: plain union-find, same labels."""
    labels, count = components_list(n, edges.tolist())
    return np.array(labels, dtype=np.int64), count


def components_list(n: int, edges: list) -> tuple[list[int], int]:
    """:func:`components` on plain Python lists: edges as (i, j) pairs, labels as a list."""
    parent = list(range(n))
    for a, b in edges:
        while parent[a] != a:
            a = parent[a]
        while parent[b] != b:
            b = parent[b]
        if a != b:
            if a < b:
                parent[b] = a
            else:
                parent[a] = b
    labels = [0] * n
    count = 0
    for i in range(n):  # a root is its component's lowest index, so roots come in label order
        r = i
        while parent[r] != r:
            r = parent[r]
        if r == i:
            labels[i] = count
            count += 1
        else:
            labels[i] = labels[r]
    return labels, count


def comm_graph(pos: np.ndarray, comm_range: float) -> Graph:
    """Eq. 2 links plus the reachable sets (Algorithm 1) as labels."""
    edges = comm_edges(pos, comm_range)
    labels, count = components(len(pos), edges)
    return Graph(edges, labels, count)


def dense_sq_distances(pos: np.ndarray) -> np.ndarray:
    """(N, N) squared distances, computed as the dense paths here compute them."""
    diff = pos[:, None, :] - pos[None, :, :]
    return np.einsum("ijk,ijk->ij", diff, diff)


def dense_pairs(d2: np.ndarray, within: float) -> np.ndarray:
    """Pairs (i, j), i < j, with ``d2[i, j] <= within ** 2`` (the dense :func:`comm_edges`)."""
    i, j = np.nonzero(np.triu(d2 <= within * within, 1))
    return np.stack([i, j], axis=1).astype(np.int64)


def dense_collision_pairs(pos: np.ndarray, d2: np.ndarray, body_radius: float) -> np.ndarray:
    """:func:`collision_pairs` for one shared radius, from precomputed ``d2`` (N <= DENSE_LIMIT)."""
    r = float(body_radius)
    cand = dense_pairs(d2, 2 * r)
    if not len(cand):
        return cand
    d = np.linalg.norm(pos[cand[:, 0]] - pos[cand[:, 1]], axis=1)
    return cand[r + r > d]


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

    def areas(
        self, pos: np.ndarray, labels: np.ndarray, count: int, total: bool = True, *, separated: bool = False
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """Component areas, own areas and (if ``total``) the total covered area in one pass.

        (``separated`` is accepted for :class:`RasterCoverage`'s signature; the
        overlap clusters below find the same thing by themselves.)

        The values of :meth:`component_areas`, :meth:`own_areas` and
        :meth:`total_area` (within about 1e-15 relative: only the order of
        some sums changes), with far fewer shapely calls:

        * the disks are one translated template polygon (the vertices
          ``shapely.buffer`` gives);
        * a disk wholly inside the target is its own intersection with it;
        * disks more than 2r apart cannot overlap, so a union splits into
          clusters of possibly overlapping disks: a one-disk cluster is that
          disk's own area, and only larger clusters need ``union_all`` (and an
          intersection with the target only when one of their disks crosses
          the target's boundary).
        """
        pos = np.asarray(pos, dtype=float)
        comp = np.zeros(count)
        own = np.zeros(len(pos))
        if not len(pos):
            return comp, own, 0.0
        disks = self._template_disks(pos)
        ti = np.flatnonzero(shapely.intersects(self.target, disks))
        if not len(ti):
            return comp, own, 0.0
        td = disks[ti]
        inside = shapely.contains_properly(self.target, td)
        mine = shapely.area(td)
        if not inside.all():
            cross = np.flatnonzero(~inside)
            mine[cross] = shapely.area(shapely.intersection(self.target, td[cross]))
        own[ti] = mine
        m = len(ti)
        lab = labels[ti].tolist()
        mine_l = mine.tolist()
        inside_l = inside.tolist()
        near = comm_edges(pos[ti], 2.0 * self.radius * (1.0 + 1e-9)).tolist() if m > 1 else []
        same = [(i, j) for i, j in near if lab[i] == lab[j]]

        def cluster_sums(edges: list, key: list[int], slots: int) -> list[float]:
            """Sum over the overlap clusters (connected by ``edges``) of mu(T & union), per ``key``."""
            cl, ncl = components_list(m, edges)
            members: list[list[int]] = [[] for _ in range(ncl)]
            for i, c in enumerate(cl):
                members[c].append(i)
            out = [0.0] * slots
            for mem in members:
                if len(mem) == 1:
                    value = mine_l[mem[0]]
                else:
                    union = shapely.union_all(td[mem])
                    if not all(inside_l[i] for i in mem):
                        union = shapely.intersection(self.target, union)
                    value = float(shapely.area(union))
                out[key[mem[0]]] += value
            return out

        for k, v in enumerate(cluster_sums(same, lab, count)):
            if v:
                comp[k] = v
        tot = 0.0
        if total:
            if len(same) == len(near):  # no overlap across components: the same clusters
                tot = float(sum(comp[sorted(set(lab))].tolist()))
            else:
                tot = cluster_sums(near, [0] * m, 1)[0]
        return comp, own, tot

    def _template_disks(self, pos: np.ndarray) -> np.ndarray:
        """:meth:`disks` as translated copies of one buffered disk (the same vertices)."""
        template = getattr(self, "_template", None)
        if template is None:
            template = shapely.get_coordinates(self.disks(np.zeros((1, 2))))
            self._template = template
        return shapely.polygons(template[None, :, :] + pos[:, None, :])


#: Raster cells per coverage radius of the fast path (cell side r / 24).
CELLS_PER_RADIUS = 24


def raster_shape(
    bounds: tuple[float, float, float, float], radius: float, cells_per_radius: int = CELLS_PER_RADIUS
) -> tuple[int, int]:
    """(rows, columns) of :class:`RasterCoverage`'s grid over a target with these bounds."""
    minx, miny, maxx, maxy = bounds
    h = float(radius) / cells_per_radius
    return max(1, int(math.ceil((maxy - miny) / h))), max(1, int(math.ceil((maxx - minx) / h)))


class RasterCoverage:
    """Fast Eqs. 3-6: the target as a raster of weighted sample cells.

    Each cell of side ``h`` carries the part of its area inside the target
    (2x2 supersampled, rescaled so the weights sum to ``mu(T)`` exactly); a
    disk covers the cells whose centres lie within ``radius``. With the
    default resolution (``h = radius / 24``) it agrees with
    :class:`ExactCoverage` within a few hundredths of a percentage point on
    the shipped scenarios (see ``tests/test_geometry.py``).
    """

    def __init__(self, target: shapely.Geometry, radius: float, cells_per_radius: int = CELLS_PER_RADIUS) -> None:
        self.target = target
        self.radius = float(radius)
        self.area = float(target.area)
        h = self.radius / cells_per_radius
        minx, miny, maxx, maxy = target.bounds
        ny, nx = raster_shape(target.bounds, radius, cells_per_radius)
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
        # Padded copies for the vectorized windows of areas(): every window of
        # a disk that touches the raster lies inside them.
        pad = 2 * self._r_cells
        self._pad = pad
        self._w_pad = np.pad(weights, pad)
        self._xs_pad = minx + (np.arange(-pad, nx + pad) + 0.5) * h
        self._ys_pad = miny + (np.arange(-pad, ny + pad) + 0.5) * h
        self._scratch_pad = np.zeros(self._w_pad.shape, dtype=bool)
        self._span = np.arange(2 * self._r_cells + 1)
        # Row prefix sums of the padded raster for the run path of areas(): _prefix[y * stride + x]
        # is the weight of padded cells 0..x-1 of padded row y, so a run [a, b) of row y weighs
        # _prefix[y*stride+b] - _prefix[y*stride+a]; the zero padding makes runs off the raster weigh 0.
        py_, px_ = self._w_pad.shape
        prefix = np.zeros((py_, px_ + 1))
        np.cumsum(self._w_pad, axis=1, out=prefix[:, 1:])
        self._prefix = prefix.ravel()
        self._row_stride = px_ + 1
        self._u0 = pad - 0.5 - minx / h  # padded column of x is about x / h + _u0 (cell centres at integers)
        self._span_rows = self._span + (pad - 2 * self._r_cells)
        self._c_stop = np.array([nx + 2 * self._r_cells, ny + 2 * self._r_cells], dtype=np.uint64)
        self._kernel: Any = None  # kernel.raster_struct(self), made on first use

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

    #: Up to this many disks areas() sums row intervals of the prefix table; above it, masks (bit-for-bit
    #: the cells and order of component_areas). Both agree within about 1e-14 relative.
    INTERVAL_LIMIT = 128
    #: Widening (in cells) of the estimated chord of :meth:`_runs`: far above sqrt's error
    #: there (below 1e-6 cells even where the chord is shortest), far below one cell.
    _SLACK = 1e-3

    def areas(
        self, pos: np.ndarray, labels: np.ndarray, count: int, total: bool = True, *, separated: bool = False
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """Component areas, own areas and (if ``total``) the total covered area in one pass.

        ``separated=True`` promises that disks of different components are
        more than ``2 * radius`` apart (as when the comm range exceeds the
        coverage diameter): then no cell is covered by two components and the
        total is the sum of the component areas.

        The same covered cells as :meth:`component_areas`, :meth:`own_areas`
        and :meth:`total_area`. Up to :attr:`INTERVAL_LIMIT` disks the cells
        are summed as row intervals from prefix sums (a disk covers one
        contiguous run of cells per row; a union is the union of the runs),
        which changes only the summation order: the sums agree with those
        methods within about 1e-14 relative. Above it the windows are built
        once, vectorized, on a zero-padded raster and summed in the same
        order as those methods (bit-for-bit).
        """
        pos = np.asarray(pos, dtype=float)
        if len(pos) <= self.INTERVAL_LIMIT:
            if kernel.lib is not None:  # the same runs and unions in C
                if self._kernel is None:
                    self._kernel = kernel.raster_struct(self)
                return kernel.raster_areas(self._kernel, pos, labels, count, total, separated)
            return self._areas_intervals(pos, labels, count, total, separated)
        return self._areas_masks(pos, labels, count, total)

    def _runs(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Row runs of the cells each disk covers: (disks that touch the raster, start, end).

        The first item is None when every disk touches the raster (all of ``pos`` in order).

        ``start``/``end`` are (m, S) flat indices into :attr:`_prefix`, one run per row of the
        disk's window (empty runs have start == end). Exactly the cells of the masks of
        :meth:`_areas_masks`: the run ends are estimated from the circle (the estimate is off by
        far less than a cell) and then settled with the same test, ``dy*dy + dx*dx <= r*r``, on
        the same cell-centre coordinates. Window rows and columns off the raster lie in its
        zero padding.
        """
        h, rc = self.h, self._r_cells
        ny, nx = self.weights.shape
        c = np.floor((pos - self.origin) / h).astype(np.int64) + rc
        # 0 <= c < (nx + 2 rc, ny + 2 rc) as one unsigned comparison (negative c wraps to huge)
        inb = c.view(np.uint64) < self._c_stop
        if inb.all():
            idx = None
        else:
            ok = inb[:, 0] & inb[:, 1]
            idx = np.flatnonzero(ok)
            if not len(idx):
                return None
            pos, c = pos[idx], c[idx]
        px, py = pos[:, 0:1], pos[:, 1:2]
        gy = c[:, 1:2] + self._span_rows  # window rows, padded: c + (pad - 2 rc) + span
        dy = self._ys_pad[gy] - py
        dy2 = dy * dy
        rr = self.radius * self.radius
        half = np.sqrt(np.maximum(rr - dy2, 0.0)) / h
        u = px / h + self._u0
        # The chord's ends from sqrt are off by far less than _SLACK cells, so with the
        # estimate widened by _SLACK the first covered column is lo or lo + 1 and the last
        # hi or hi - 1: one exact test at each end settles them.
        ends = np.empty((2,) + half.shape)
        np.subtract(half, u, out=ends[0])
        np.add(u, half, out=ends[1])
        ends += self._SLACK
        ends = np.floor(ends, out=ends).astype(np.int64)
        ends[0] *= -1  # lo = ceil(u - half - slack) = -floor(half + slack - u); hi = floor(u + half + slack)
        d = self._xs_pad[ends] - px
        outside = dy2 + d * d > rr
        lo = ends[0] + outside[0]
        hi = ends[1] + 1 - outside[1]  # one past the last covered column
        base = gy * self._row_stride
        start = base + lo
        return idx, start, np.maximum(base + hi, start)

    def _areas_intervals(
        self, pos: np.ndarray, labels: np.ndarray, count: int, total: bool, separated: bool = False
    ) -> tuple[np.ndarray, np.ndarray, float]:
        n = len(pos)
        comp = np.zeros(count)
        own = np.zeros(n)
        if not n:
            return comp, own, 0.0
        runs = self._runs(pos)
        if runs is None:
            return comp, own, 0.0
        idx, a, b = runs
        q = self._prefix
        mine = (q[b] - q[a]).sum(axis=1)
        if idx is None:  # every disk touches the raster
            own = mine
            lab = labels
        else:
            own[idx] = mine
            lab = labels[idx]
        m = len(mine)
        comp[lab] = mine  # one-member components: their member's own area
        if m == 1:
            return comp, own, float(mine[0]) if total else 0.0
        # unions: every run tagged with its group (component, or `count` for the total), so runs of
        # different groups and rows never overlap; sorted by start, a run adds what lies past the
        # furthest end before it
        stride = len(q)
        shift = (lab * stride)[:, None]
        multi = np.bincount(lab, minlength=count) > 1
        if separated:  # the total is the sum of the components: only the multi-disk ones need unions
            if not multi.any():
                return comp, own, float(comp.sum()) if total else 0.0
            keep = multi[lab]
            if not keep.all():
                a, b, shift = a[keep], b[keep], shift[keep]
            total_only, total = total, False
        else:
            total_only = False
        if total:
            gs = np.concatenate([(a + shift).ravel(), (a + count * stride).ravel()])
            ge = np.concatenate([(b + shift).ravel(), (b + count * stride).ravel()])
        else:
            gs, ge = (a + shift).ravel(), (b + shift).ravel()
        order = np.argsort(gs)
        gs, ge = gs[order], ge[order]
        reach = np.maximum.accumulate(ge)
        s0 = gs.copy()
        np.maximum(gs[1:], reach[:-1], out=s0[1:])
        e0 = np.maximum(ge, s0)
        group = gs // stride
        off = group * stride
        sums = np.bincount(group, weights=q[e0 - off] - q[s0 - off], minlength=count + 1)
        comp[multi] = sums[:count][multi]
        if total_only:  # separated components: no cell counted twice
            return comp, own, float(comp.sum())
        return comp, own, float(sums[count]) if total else 0.0

    def _areas_masks(
        self, pos: np.ndarray, labels: np.ndarray, count: int, total: bool = True
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """:meth:`areas` by masks: bit-for-bit :meth:`component_areas`, :meth:`own_areas`, :meth:`total_area`."""
        n = len(pos)
        comp = np.zeros(count)
        own = np.zeros(n)
        if not n:
            return comp, own, 0.0
        h, rc, pad = self.h, self._r_cells, self._pad
        ny, nx = self.weights.shape
        cx = np.floor((pos[:, 0] - self.origin[0]) / h).astype(np.int64)
        cy = np.floor((pos[:, 1] - self.origin[1]) / h).astype(np.int64)
        ok = (cx - rc < nx) & (cx + rc + 1 > 0) & (cy - rc < ny) & (cy + rc + 1 > 0)
        idx = np.flatnonzero(ok)
        if not len(idx):
            return comp, own, 0.0
        sx = cx[idx] - rc + pad  # window start in padded coordinates
        sy = cy[idx] - rc + pad
        gx = sx[:, None] + self._span
        gy = sy[:, None] + self._span
        dx = self._xs_pad[gx] - pos[idx, 0:1]
        dy = self._ys_pad[gy] - pos[idx, 1:2]
        r = self.radius
        mask = (dy * dy)[:, :, None] + (dx * dx)[:, None, :] <= r * r
        mask &= ((gy >= pad) & (gy < pad + ny))[:, :, None]
        mask &= ((gx >= pad) & (gx < pad + nx))[:, None, :]
        win = np.lib.stride_tricks.sliding_window_view(self._w_pad, (len(self._span), len(self._span)))
        vals = win[sy, sx][mask]  # per agent, its covered cells in row-major order
        ends = np.cumsum(mask.sum(axis=(1, 2))).tolist()
        start = 0
        for k, end in zip(idx.tolist(), ends):
            own[k] = vals[start:end].sum()
            start = end
        lab = labels[idx]
        sizes = np.bincount(lab, minlength=count)
        comp[lab] = own[idx]  # one-member components: their member's own area
        for k in np.flatnonzero(sizes > 1).tolist():
            comp[k] = self._union(np.flatnonzero(lab == k), sx, sy, mask)
        tot = 0.0
        if total:
            tot = float(own[idx[0]]) if len(idx) == 1 else self._union(np.arange(len(idx)), sx, sy, mask)
        return comp, own, tot

    def _union(self, members: np.ndarray, sx: np.ndarray, sy: np.ndarray, mask: np.ndarray) -> float:
        """Weight of the union of some windows of :meth:`areas` (same cells, same order as component_areas)."""
        pad = self._pad
        ny, nx = self.weights.shape
        s = len(self._span)
        scratch = self._scratch_pad
        for m in members.tolist():
            y, x = int(sy[m]), int(sx[m])
            scratch[y : y + s, x : x + s] |= mask[m]
        msx, msy = sx[members], sy[members]
        x0, x1 = max(int(msx.min()), pad), min(int(msx.max()) + s, pad + nx)
        y0, y1 = max(int(msy.min()), pad), min(int(msy.max()) + s, pad + ny)
        region = scratch[y0:y1, x0:x1]
        value = float(self._w_pad[y0:y1, x0:x1][region].sum())
        for m in members.tolist():
            y, x = int(sy[m]), int(sx[m])
            scratch[y : y + s, x : x + s] = False
        return value


def _component_key(labels: np.ndarray, count: int, areas: np.ndarray | None) -> np.ndarray:
    """Agents per component, plus under 0.5 for covered area (so area only breaks ties of size)."""
    key = np.bincount(labels, minlength=count).astype(float)
    if areas is not None:
        key = key + np.asarray(areas, dtype=float) / (np.max(areas) + 1.0) * 0.5
    return key


def largest_component(labels: np.ndarray, count: int, areas: np.ndarray | None = None) -> int:
    """The component with most agents (ties: more covered area, then lower id)."""
    if count == 0:
        return -1
    return int(np.argmax(_component_key(labels, count, areas)))


def component_rank(labels: np.ndarray, count: int, areas: np.ndarray | None = None) -> np.ndarray:
    """Each component's place in :func:`largest_component`'s order (0: the largest)."""
    order = np.lexsort((np.arange(count), -_component_key(labels, count, areas)))
    rank = np.empty(count, dtype=np.int64)
    rank[order] = np.arange(count)
    return rank
