"""The exact path's Eqs. 3-6 with shapely: covered target area per component.

Eq. 3 defines a UAV's coverage disk ``c(A_i)`` (radius ``r`` around ``A_i``),
Eqs. 4-5 the union ``pi`` of the disks of the agents reachable from i, and
Eq. 6 the covered target ``z_i = T & pi``; the reward (Eq. 9) needs ``mu(z_i)``.
Disks are 64-gons (area error 0.16%). Used for evaluation, the GIFs and the
viewer; training uses the raster of :mod:`sandbox.core.raster`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely

from .graph import close_pairs, components

#: quad_segs for shapely circles: a 64-gon, area error 0.16% (< 0.2%).
EXACT_QUAD_SEGS = 16


def circle_area_error(quad_segs: int = EXACT_QUAD_SEGS) -> float:
    """Relative area lost by shapely's polygonal circle with ``quad_segs``."""
    n = 4 * quad_segs
    return 1.0 - n * math.sin(2 * math.pi / n) / (2 * math.pi)


class ExactCoverage:
    """``mu(T & union of disks)`` per component, per agent and in total, with shapely polygons.

    When the target is an axis-aligned rectangle (the paper's experiments),
    ``T & geometry`` is GEOS's rectangle clip (``shapely.clip_by_rect``, several
    times faster than ``intersection``); ``rect_clip=False`` always uses
    ``intersection`` (``tests/core/test_coverage.py`` holds the two to ``allclose``).
    """

    def __init__(
        self, target: shapely.Geometry, radius: float, quad_segs: int = EXACT_QUAD_SEGS, rect_clip: bool = True
    ) -> None:
        self.target = target
        self.radius = float(radius)
        self.area = float(target.area)
        shapely.prepare(self.target)
        box = shapely.box(*target.bounds)
        #: The target's bounds when it is that axis-aligned rectangle (then clipped to, not intersected).
        self.rect = target.bounds if rect_clip and target.geom_type == "Polygon" and target.equals(box) else None
        #: Where a disk's centre must lie for its box to meet the target's (widened by a hair for rounding).
        reach = self.radius * (1.0 + 1e-9)
        bx0, by0, bx1, by1 = target.bounds
        self._reach = (bx0 - reach, by0 - reach, bx1 + reach, by1 + reach)
        #: The vertices shapely.buffer gives a disk at the origin; a disk anywhere is a translated copy.
        self._template = shapely.get_coordinates(
            shapely.buffer(shapely.points([0.0, 0.0]), radius, quad_segs=quad_segs)
        )

    def disks(self, pos: np.ndarray) -> np.ndarray:
        """Eq. 3: the coverage disk of each position, as shapely polygons."""
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        return shapely.polygons(self._template[None, :, :] + pos[:, None, :])

    def areas(self, pos: np.ndarray, labels: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray, float]:
        """(``mu(z)`` per component (count,), ``mu(T & c(A_i))`` per agent (N,), ``mu(T & all disks)``).

        Disks more than ``2 r`` apart cannot overlap, so a union splits into
        clusters of possibly overlapping disks: a one-disk cluster adds that
        disk's own area, and only larger clusters need ``union_all``. A disk
        wholly inside the target is its own intersection with it.
        """
        pos = np.asarray(pos, dtype=float).reshape(-1, 2)
        comp, own = np.zeros(count), np.zeros(len(pos))
        x0, y0, x1, y1 = self._reach
        x, y = pos[:, 0], pos[:, 1]
        near = np.flatnonzero((x >= x0) & (x <= x1) & (y >= y0) & (y <= y1))  # disk's box meets the target's
        disks = self.disks(pos[near])
        hit = shapely.intersects(self.target, disks)
        touching, disks = near[hit], disks[hit]
        if not len(touching):
            return comp, own, 0.0
        inside = shapely.contains_properly(self.target, disks)
        mine = shapely.area(disks)
        mine[~inside] = shapely.area(self.clip(disks[~inside]))
        own[touching] = mine
        lab = labels[touching]
        i, j, _ = close_pairs(pos[touching], 2.0 * self.radius * (1.0 + 1e-9))
        same = lab[i] == lab[j]
        self._add_clusters(comp, lab, np.stack([i[same], j[same]], axis=1), disks, inside, mine)
        if count <= 1 or same.all():  # no disks of two components overlap: the total is the sum
            return comp, own, float(comp.sum())
        total = np.zeros(1)
        self._add_clusters(total, np.zeros(len(lab), dtype=np.int64), np.stack([i, j], axis=1), disks, inside, mine)
        return comp, own, float(total[0])

    def _add_clusters(
        self,
        out: np.ndarray,
        key: np.ndarray,
        edges: np.ndarray,
        disks: np.ndarray,
        inside: np.ndarray,
        mine: np.ndarray,
    ) -> None:
        """Add ``mu(T & union)`` of each overlap cluster (disks joined by ``edges``) to ``out[key]``."""
        if not len(edges):  # no two disks overlap: each is its own cluster
            out += np.bincount(key, weights=mine, minlength=len(out))
            return
        cluster, _ = components(len(disks), edges)
        sizes = np.bincount(cluster)
        single = sizes[cluster] == 1
        np.add.at(out, key[single], mine[single])
        for c in np.flatnonzero(sizes > 1).tolist():
            members = np.flatnonzero(cluster == c)
            union = shapely.union_all(disks[members])
            if not inside[members].all():
                union = self.clip(union)
            out[key[members[0]]] += float(shapely.area(union))

    def clip(self, geoms: Any) -> Any:
        """``T & geoms`` (one geometry or an array of them)."""
        if self.rect is not None:
            return shapely.clip_by_rect(geoms, *self.rect)
        return shapely.intersection(self.target, geoms)
