"""The drawn shapes of held-out sets 31 and 32 (those of sets 13-30 are in :mod:`drawn_shapes`, :mod:`drawn_shapes_21` and
:mod:`drawn_shapes_27`), and :data:`DRAWN`, every set's: world [-1, 1]^2, each shape (outer ring, holes,
comm range)."""

from __future__ import annotations

import shapely
import shapely.affinity
from drawn_shapes import _outline, _rings
from drawn_shapes_27 import DRAWN as EARLIER


def _letter_p() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A P: a stem 0.22 wide and 1.5 tall, and a bowl 0.7 tall on its upper half, its bars 0.2 thick: one hole."""
    stem = shapely.box(-0.6, -0.75, -0.38, 0.75)
    bowl = shapely.difference(shapely.box(-0.6, 0.05, 0.55, 0.75), shapely.box(-0.38, 0.25, 0.35, 0.55))
    return _rings(shapely.union(stem, bowl))


def _comb() -> list[tuple[float, float]]:
    """A comb: a back 0.2 thick along the top and five teeth 0.12 wide and 1.1 long hanging from it."""
    teeth = [shapely.box(-0.8 + 0.37 * k, -0.65, -0.68 + 0.37 * k, 0.5) for k in range(5)]
    return _outline(shapely.union_all([shapely.box(-0.8, 0.5, 0.8, 0.7), *teeth]))


def _d_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A half disk of radius 0.8 (its flat side to the west), hollowed to a band 0.16 wide."""
    half = shapely.intersection(shapely.Point(-0.4, 0.0).buffer(0.8, quad_segs=12), shapely.box(-0.4, -1.0, 1.0, 1.0))
    return _rings(shapely.difference(half, half.buffer(-0.16, join_style="mitre")))


def _heart_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A heart (two disks of radius 0.4 and the square they stand on, turned 45 degrees), hollowed to a band
    0.15 wide."""
    lobes = [shapely.Point(x, y).buffer(0.4, quad_segs=12) for x, y in ((-0.4, 0.0), (0.0, 0.4))]
    heart = shapely.union_all([shapely.box(-0.4, -0.4, 0.4, 0.4), *lobes])
    heart = shapely.affinity.rotate(heart, -45.0, origin=(0.0, 0.0))
    heart = shapely.affinity.translate(heart, 0.0, 0.2 - heart.centroid.y)
    return _rings(shapely.difference(heart, heart.buffer(-0.15)))


def _sail() -> list[tuple[float, float]]:
    """A boat's sail: a mast 0.1 wide from the hull to the top, a triangle east of it, and a hull 0.2 thick."""
    mast = shapely.box(-0.35, -0.45, -0.25, 0.8)
    sail = shapely.Polygon([(-0.25, 0.75), (-0.25, -0.3), (0.55, -0.3)])
    hull = shapely.Polygon([(-0.85, -0.45), (0.85, -0.45), (0.6, -0.7), (-0.6, -0.7)])
    return _outline(shapely.union_all([mast, sail, hull]))


def _dumbbell_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Two hollow squares 0.7 across (bands 0.15 wide), one north-west of the other, joined at their facing
    corners by a bar 0.12 thick and 0.32 long: two holes."""
    square = shapely.difference(shapely.box(-0.35, -0.35, 0.35, 0.35), shapely.box(-0.2, -0.2, 0.2, 0.2))
    ends = [shapely.affinity.translate(square, dx, dy) for dx, dy in ((-0.5, 0.35), (0.5, -0.35))]
    return _rings(shapely.union_all([*ends, shapely.box(-0.16, -0.06, 0.16, 0.06)]))


def _x_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An X of two bars 0.42 wide and 2.0 long crossing at right angles, hollowed to a band 0.14 wide."""
    bar = shapely.box(-0.85, -0.21, 0.85, 0.21)
    x = shapely.union_all([shapely.affinity.rotate(bar, a, origin=(0, 0)) for a in (45.0, -45.0)])
    return _rings(shapely.difference(x, x.buffer(-0.14, join_style="mitre")))


def _house_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A house: a square 1.2 across and a roof 0.55 high, hollowed to a band 0.16 wide, a wall 0.16 thick
    between the rooms under the roof and the two below it: two holes."""
    house = shapely.Polygon([(-0.6, -0.75), (0.6, -0.75), (0.6, 0.3), (0.0, 0.85), (-0.6, 0.3)])
    frame = shapely.difference(house, house.buffer(-0.16, join_style="mitre"))
    return _rings(shapely.union(frame, shapely.box(-0.6, 0.22, 0.6, 0.38)))


def _kite_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A kite (0.9 up, 0.85 down, 0.6 to either side) hollowed to a band 0.15 wide, with its two spars."""
    kite = shapely.Polygon([(0.0, 0.9), (0.6, 0.35), (0.0, -0.85), (-0.6, 0.35)])
    frame = shapely.difference(kite, kite.buffer(-0.15, join_style="mitre"))
    spars = shapely.union(shapely.box(-0.06, -0.85, 0.06, 0.9), shapely.box(-0.6, 0.29, 0.6, 0.41))
    return _rings(shapely.union(frame, shapely.intersection(kite, spars)))


def _maze() -> list[tuple[float, float]]:
    """A corridor 0.2 wide winding through a square: east along the bottom, north, west, north, east, north
    and west along the top."""
    path = shapely.LineString([(-0.8, -0.75), (0.75, -0.75), (0.75, -0.25), (-0.45, -0.25), (-0.45, 0.25),
                               (0.75, 0.25), (0.75, 0.75), (-0.8, 0.75)])  # fmt: skip
    return _outline(path.buffer(0.1, cap_style="flat", join_style="mitre"))


def _crescent_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A crescent (a disk of radius 0.85 less one of 0.7 whose centre is 0.35 east), hollowed to a band 0.13
    wide."""
    moon = shapely.difference(shapely.Point(0, 0).buffer(0.85, quad_segs=16), shapely.Point(0.35, 0).buffer(0.7))
    return _rings(shapely.difference(moon, moon.buffer(-0.13)))


def _twin_diamonds() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Two diamonds 0.85 across and 1.3 tall, side by side, hollowed to bands 0.15 wide and joined where their
    corners meet by a square 0.16 across: two holes."""
    diamond = shapely.Polygon([(0.0, 0.65), (0.425, 0.0), (0.0, -0.65), (-0.425, 0.0)])
    frame = shapely.difference(diamond, diamond.buffer(-0.15, join_style="mitre"))
    pair = [shapely.affinity.translate(frame, dx, 0.0) for dx in (-0.425, 0.425)]
    return _rings(shapely.union_all([*pair, shapely.box(-0.08, -0.08, 0.08, 0.08)]))


#: held-out set 31's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET31_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "letter-p": (*_letter_p(), 0.45),
    "comb": (_comb(), [], 0.45),
    "d-frame": (*_d_frame(), 0.4),
    "heart-frame": (*_heart_frame(), 0.45),
    "sail": (_sail(), [], 0.4),
    "dumbbell-frame": (*_dumbbell_frame(), 0.45),
}
#: held-out set 32's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET32_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "x-frame": (*_x_frame(), 0.45),
    "house-frame": (*_house_frame(), 0.45),
    "kite-frame": (*_kite_frame(), 0.45),
    "maze": (_maze(), [], 0.4),
    "crescent-frame": (*_crescent_frame(), 0.45),
    "twin-diamonds": (*_twin_diamonds(), 0.45),
}
#: the drawn shapes of each held-out set that has them
DRAWN = {**EARLIER, 31: SET31_SHAPES, 32: SET32_SHAPES}
