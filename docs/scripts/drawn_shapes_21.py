"""The drawn shapes of held-out sets 21 and later (those of sets 13-20 are in :mod:`drawn_shapes`), and
:data:`DRAWN`, every set's: world [-1, 1]^2, each shape (outer ring, holes, comm range)."""

from __future__ import annotations

import math

import shapely
import shapely.affinity
from drawn_shapes import DRAWN as EARLIER
from drawn_shapes import _outline, _rings


def _peanut() -> list[tuple[float, float]]:
    """Two disks of radius 0.45 whose centres are 0.8 apart, east and west: a waist 0.42 wide."""
    return _outline(
        shapely.union(shapely.Point(-0.4, 0).buffer(0.45, quad_segs=12), shapely.Point(0.4, 0).buffer(0.45))
    )


def _flag() -> list[tuple[float, float]]:
    """A pole 0.15 wide and a flag 1.25 by 0.6 at its top, a notch 0.3 deep cut into its free end."""
    cloth = shapely.difference(shapely.box(-0.55, 0.2, 0.7, 0.8), shapely.Polygon([(0.7, 0.8), (0.4, 0.5), (0.7, 0.2)]))
    return _outline(shapely.union(shapely.box(-0.7, -0.85, -0.55, 0.8), cloth))


def _cross_hole() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A plus sign with arms 0.5 wide reaching 0.8 out and a round hole of radius 0.15 at its centre."""
    plus = shapely.union(shapely.box(-0.8, -0.25, 0.8, 0.25), shapely.box(-0.25, -0.8, 0.25, 0.8))
    return _rings(shapely.difference(plus, shapely.Point(0, 0).buffer(0.15, quad_segs=8)))


def _spoon() -> list[tuple[float, float]]:
    """A bowl of radius 0.38 centred 0.4 north on a handle 0.16 wide down to -0.85."""
    return _outline(
        shapely.union(shapely.Point(0, 0.4).buffer(0.38, quad_segs=12), shapely.box(-0.08, -0.85, 0.08, 0.1))
    )


def _mask() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An ellipse (semi-axes 0.8 and 0.55) with two eye holes of radius 0.15, 0.3 each side of its centre."""
    face = shapely.affinity.scale(shapely.Point(0, 0).buffer(1.0, quad_segs=16), 0.8, 0.55)
    eyes = [shapely.Point(x, 0.1).buffer(0.15, quad_segs=8) for x in (-0.3, 0.3)]
    return _rings(shapely.difference(face, shapely.union_all(eyes)))


def _arch() -> list[tuple[float, float]]:
    """An arch: the upper half of a ring (radii 0.45-0.75, centred 0.1 south) on two legs down to -0.8."""
    ring = shapely.difference(shapely.Point(0, -0.1).buffer(0.75, quad_segs=12), shapely.Point(0, -0.1).buffer(0.45))
    top = shapely.intersection(ring, shapely.box(-0.8, -0.1, 0.8, 0.8))
    return _outline(
        shapely.union_all([top, shapely.box(-0.75, -0.8, -0.45, -0.1), shapely.box(0.45, -0.8, 0.75, -0.1)])
    )


def _three_rooms() -> list[tuple[float, float]]:
    """Three rooms 0.6 wide in an L, joined by corridors 0.14 wide and 0.2 long."""
    rooms = [shapely.box(-0.8, 0.2, -0.2, 0.8), shapely.box(-0.8, -0.8, -0.2, -0.2), shapely.box(0.2, -0.8, 0.8, -0.2)]
    halls = [shapely.box(-0.57, -0.2, -0.43, 0.2), shapely.box(-0.2, -0.57, 0.2, -0.43)]
    return _outline(shapely.union_all(rooms + halls))


def _hex_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A regular hexagon of radius 0.85 with a hexagonal hole of radius 0.45, turned 30 degrees."""
    ang = [k * math.pi / 3 for k in range(6)]
    outer = shapely.Polygon([(0.85 * math.cos(a), 0.85 * math.sin(a)) for a in ang])
    hole = shapely.Polygon([(0.45 * math.cos(a + math.pi / 6), 0.45 * math.sin(a + math.pi / 6)) for a in ang])
    return _rings(shapely.difference(outer, hole))


def _cactus() -> list[tuple[float, float]]:
    """A trunk 0.3 wide and two arms 0.2 wide that bend up, one each side at different heights."""
    parts = [
        shapely.box(-0.15, -0.85, 0.15, 0.8),
        shapely.box(-0.6, -0.2, -0.15, 0.0),
        shapely.box(-0.6, 0.0, -0.4, 0.5),
        shapely.box(0.15, 0.1, 0.6, 0.3),
        shapely.box(0.4, 0.3, 0.6, 0.7),
    ]
    return _outline(shapely.union_all(parts))


def _sun() -> list[tuple[float, float]]:
    """A disk of radius 0.4 with eight triangular rays reaching 0.85 from its centre."""
    rays = []
    for k in range(8):
        a = k * math.pi / 4
        tip = (0.85 * math.cos(a), 0.85 * math.sin(a))
        rays.append(shapely.Polygon([tip] + [(0.35 * math.cos(a + d), 0.35 * math.sin(a + d)) for d in (-0.3, 0.3)]))
    return _outline(shapely.union_all([shapely.Point(0, 0).buffer(0.4, quad_segs=12), *rays]))


#: held-out set 21's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET21_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "peanut": (_peanut(), [], 0.35),
    "flag": (_flag(), [], 0.3),
    "cross-hole": (*_cross_hole(), 0.6),
    "spoon": (_spoon(), [], 0.45),
    "mask": (*_mask(), 0.5),
    "letter-pi": ([(-0.75, 0.45), (-0.75, 0.7), (0.75, 0.7), (0.75, 0.45), (0.47, 0.45), (0.47, -0.8), (0.25, -0.8),
                   (0.25, 0.45), (-0.28, 0.45), (-0.28, -0.8), (-0.5, -0.8), (-0.5, 0.45)], [], 0.4),
}  # fmt: skip
#: held-out set 22's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET22_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "arch": (_arch(), [], 0.4),
    "three-rooms": (_three_rooms(), [], 0.35),
    "hex-frame": (*_hex_frame(), 0.5),
    "cactus": (_cactus(), [], 0.3),
    "wedge": ([(-0.85, -0.65), (0.85, -0.25), (-0.85, 0.35)], [], 0.45),
    "sun": (_sun(), [], 0.6),
}
#: the drawn shapes of each held-out set that has them
DRAWN = {**EARLIER, 21: SET21_SHAPES, 22: SET22_SHAPES}
