"""The fast path's Eqs. 3-6: covered target area on a raster of weighted cells.

Eq. 3-5 define a UAV's coverage disk ``c(A_i)`` and the union ``pi`` of the
disks of its reachable set; Eq. 6 the covered target ``z_i = T & pi``. Here
``mu(z)`` is a sum of cell weights: each cell of side ``h`` carries the part
of its area inside the target, and a disk covers the cells whose centres lie
within the coverage radius. A disk covers one contiguous run of cells per
row, so a union of disks is a union of row runs, summed from row prefix sums.
With ``h = radius / 24`` it agrees with :class:`sandbox.core.coverage.ExactCoverage`
within a few hundredths of a percentage point (``tests/core/test_coverage.py``).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

#: Raster cells per coverage radius (cell side r / 24).
CELLS_PER_RADIUS = 24


def raster_shape(
    bounds: tuple[float, float, float, float], radius: float, cells_per_radius: int = CELLS_PER_RADIUS
) -> tuple[int, int]:
    """(rows, columns) of :class:`RasterCoverage`'s grid over a target with these bounds."""
    minx, miny, maxx, maxy = bounds
    h = float(radius) / cells_per_radius
    return max(1, int(math.ceil((maxy - miny) / h))), max(1, int(math.ceil((maxx - minx) / h)))


class RasterCoverage:
    """``mu(T & union of disks)`` per component, per agent and in total, on a raster.

    Cell weights are 2x2 supersampled and rescaled so they sum to ``mu(T)``.
    The raster is zero-padded by two disk widths on every side so a disk's
    window never needs clipping: runs off the target weigh nothing.
    """

    #: Widening (in cells) of a chord's ends estimated with sqrt: far above sqrt's
    #: rounding there (below 1e-6 cells even where the chord is shortest), far below one cell.
    SLACK = 1e-3

    def __init__(self, target: shapely.Geometry, radius: float, cells_per_radius: int = CELLS_PER_RADIUS) -> None:
        self.target = target
        self.radius = float(radius)
        self.area = float(target.area)
        self.h = h = self.radius / cells_per_radius
        minx, miny, _, _ = target.bounds
        ny, nx = raster_shape(target.bounds, radius, cells_per_radius)
        self.origin = np.array([minx, miny])
        xs = minx + (np.arange(nx) + 0.5) * h
        ys = miny + (np.arange(ny) + 0.5) * h
        gx, gy = np.meshgrid(xs, ys)
        inside = np.zeros(gx.shape)
        for ox in (-0.25 * h, 0.25 * h):
            for oy in (-0.25 * h, 0.25 * h):
                inside += shapely.contains_xy(target, gx + ox, gy + oy)
        weights = inside / 4.0
        if weights.sum() > 0:
            weights *= self.area / weights.sum()
        self.weights = weights  # (ny, nx)
        #: Cells from a disk's centre cell to the edge of its window.
        self.r_cells = rc = int(math.ceil(self.radius / h)) + 1
        pad = 2 * rc
        w_pad = np.pad(weights, pad)
        #: Cell-centre coordinates of the padded raster's columns and rows.
        self.xs_pad = minx + (np.arange(-pad, nx + pad) + 0.5) * h
        self.ys_pad = miny + (np.arange(-pad, ny + pad) + 0.5) * h
        #: prefix[y * row_stride + x]: weight of padded cells 0..x-1 of padded row y, so a
        #: run [a, b) of row y weighs prefix[y * row_stride + b] - prefix[y * row_stride + a].
        rows, cols = w_pad.shape
        table = np.zeros((rows, cols + 1))
        np.cumsum(w_pad, axis=1, out=table[:, 1:])
        self.prefix = table.ravel()
        self.row_stride = cols + 1
        #: Padded column of x is x / h + u0 (cell centres at integers).
        self.u0 = pad - 0.5 - minx / h
        #: A disk's window: rows cy + span_rows0 + (0 .. 2 rc) for its centre cell cy (padded).
        self.span_rows0 = pad - 2 * rc
        self.window = 2 * rc + 1
        #: Centre cells (shifted by rc) below these touch the raster: (columns, rows).
        self.stop = np.array([nx + 2 * rc, ny + 2 * rc])

    def runs(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The row runs of the cells each disk covers: (indices of the disks that touch the
        raster, run starts, run ends), starts and ends as (m, window) flat indices into
        :attr:`prefix`; an empty run has start == end.

        A run's ends are first estimated from the circle's chord, then settled
        with the cell test itself, ``dy*dy + dx*dx <= r*r`` at the cell centres.
        """
        h, rc = self.h, self.r_cells
        with np.errstate(invalid="ignore"):
            c = np.floor((pos - self.origin) / h) + rc
            ok = np.all((c >= 0) & (c < self.stop), axis=1)  # False for NaN too
        idx = np.flatnonzero(ok)
        pos, c = pos[idx], c[idx].astype(np.int64)
        px, py = pos[:, 0:1], pos[:, 1:2]
        gy = c[:, 1:2] + self.span_rows0 + np.arange(self.window)  # window rows, padded
        dy2 = (self.ys_pad[gy] - py) ** 2
        rr = self.radius * self.radius
        half = np.sqrt(np.maximum(rr - dy2, 0.0)) / h
        u = px / h + self.u0
        # widened by SLACK, the first covered column is lo or lo + 1 and the last hi or hi - 1
        lo = np.ceil(u - half - self.SLACK).astype(np.int64)
        hi = np.floor(u + half + self.SLACK).astype(np.int64)
        lo += dy2 + (self.xs_pad[lo] - px) ** 2 > rr
        hi += 1 - (dy2 + (self.xs_pad[hi] - px) ** 2 > rr)  # one past the last covered column
        base = gy * self.row_stride
        start = base + lo
        return idx, start, np.maximum(base + hi, start)

    def areas(self, pos: np.ndarray, labels: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray, float]:
        """(``mu(z)`` per component (count,), ``mu(T & c(A_i))`` per agent (N,), ``mu(T & all disks)``).

        ``labels`` are the agents' components (:func:`sandbox.core.graph.components`).
        A union of runs is computed by tagging every run with its group (its
        component, or ``count`` for the total) so runs of different groups or rows
        never overlap, sorting by start, and letting each run add only what lies
        past the furthest end before it.
        """
        pos = np.asarray(pos, dtype=float)
        comp, own = np.zeros(count), np.zeros(len(pos))
        idx, a, b = self.runs(pos)
        if not len(idx):
            return comp, own, 0.0
        q = self.prefix
        own[idx] = (q[b] - q[a]).sum(axis=1)
        lab = labels[idx]
        stride = len(q)
        groups = [lab * stride]
        if count > 1:  # with one component the total is that component's area
            groups.append(np.full(len(idx), count * stride))
        shift = np.concatenate(groups)[:, None]
        starts = (np.tile(a, (len(groups), 1)) + shift).ravel()
        ends = (np.tile(b, (len(groups), 1)) + shift).ravel()
        order = np.argsort(starts, kind="stable")
        starts, ends = starts[order], ends[order]
        s0 = starts.copy()
        np.maximum(starts[1:], np.maximum.accumulate(ends)[:-1], out=s0[1:])
        e0 = np.maximum(ends, s0)
        group = starts // stride
        off = group * stride
        sums = np.bincount(group, weights=q[e0 - off] - q[s0 - off], minlength=count + 1)
        comp[:] = sums[:count]
        return comp, own, float(sums[count]) if count > 1 else float(comp.sum())
