"""The drawn shapes of held-out sets 21 to 26 (those of sets 13-20 are in :mod:`drawn_shapes`), and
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


def _ring_gap() -> list[tuple[float, float]]:
    """The ring between radii 0.5 and 0.8 less a 60-degree gap facing east: a C."""
    ring = shapely.difference(shapely.Point(0, 0).buffer(0.8, quad_segs=12), shapely.Point(0, 0).buffer(0.5))
    gap = shapely.Polygon([(0, 0), (1, math.tan(math.pi / 6)), (1, -math.tan(math.pi / 6))])
    return _outline(shapely.difference(ring, gap))


def _theta() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An elliptic band (semi-axes 0.85 and 0.6 outside, 0.22 wide) with a bar 0.2 wide across its middle."""
    disk = shapely.Point(0, 0).buffer(1.0, quad_segs=16)
    band = shapely.difference(shapely.affinity.scale(disk, 0.85, 0.6), shapely.affinity.scale(disk, 0.63, 0.38))
    return _rings(shapely.union(band, shapely.box(-0.7, -0.1, 0.7, 0.1)))


def _letter_s() -> list[tuple[float, float]]:
    """An S drawn with a pen 0.24 wide: two arcs of 252 degrees and radius 0.33 (to the pen's middle), one
    above the other, the upper turning counterclockwise and the lower clockwise."""
    top = [(0.33 * math.cos(a), 0.33 + 0.33 * math.sin(a)) for a in [math.pi * (0.1 + 1.4 * k / 20) for k in range(21)]]
    low = [
        (0.33 * math.cos(a), -0.33 + 0.33 * math.sin(a)) for a in [math.pi * (0.5 - 1.4 * k / 20) for k in range(21)]
    ]
    pen = shapely.LineString(top + low[1:]).buffer(0.12, quad_segs=6)
    return _outline(shapely.simplify(pen, 0.002))


def _star5() -> list[tuple[float, float]]:
    """A five-pointed star: points 0.85 out, the notches between them 0.35 out, one point north."""
    pts = [((0.85, 0.35)[k % 2], math.pi / 2 + k * math.pi / 5) for k in range(10)]
    return [(round(r * math.cos(a), 3), round(r * math.sin(a), 3)) for r, a in pts]


def _l_hole() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An L with arms 0.55 wide and 1.6 long and a square hole 0.25 wide where its arms meet."""
    ell = shapely.union(shapely.box(-0.8, -0.8, -0.25, 0.8), shapely.box(-0.8, -0.8, 0.8, -0.25))
    return _rings(shapely.difference(ell, shapely.box(-0.65, -0.65, -0.4, -0.4)))


def _bowtie() -> list[tuple[float, float]]:
    """Two triangles 0.8 tall pointing at each other, joined by a waist 0.12 wide."""
    return [(-0.85, -0.4), (-0.06, -0.06), (0.06, -0.06), (0.85, -0.4), (0.85, 0.4), (0.06, 0.06), (-0.06, 0.06),
            (-0.85, 0.4)]  # fmt: skip


def _pentagon_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A regular pentagon 0.85 out with a pentagonal hole 0.45 out turned 36 degrees: a frame whose band
    narrows to 0.24 at the hole's corners and widens to about 0.49 toward the outline's."""

    def pentagon(r: float, turn: float) -> shapely.Polygon:
        return shapely.Polygon(
            [(r * math.cos(a), r * math.sin(a)) for a in [turn + k * 2 * math.pi / 5 for k in range(5)]]
        )

    return _rings(shapely.difference(pentagon(0.85, math.pi / 2), pentagon(0.45, math.pi / 2 + math.pi / 5)))


def _letter_h() -> list[tuple[float, float]]:
    """An H 1.5 tall and 1.3 wide, its strokes 0.3 wide."""
    return _outline(
        shapely.union_all(
            [
                shapely.box(-0.65, -0.75, -0.35, 0.75),
                shapely.box(0.35, -0.75, 0.65, 0.75),
                shapely.box(-0.35, -0.15, 0.35, 0.15),
            ]
        )
    )


def _x_cross() -> list[tuple[float, float]]:
    """Two bars 0.3 wide and 1.9 long crossing at right angles, turned 45 degrees: an X."""
    bar = shapely.box(-0.95, -0.15, 0.95, 0.15)
    return _outline(shapely.union(shapely.affinity.rotate(bar, 45), shapely.affinity.rotate(bar, -45)))


def _keyhole() -> list[tuple[float, float]]:
    """A disk of radius 0.45 centred 0.3 north on a trapezoid 0.3 wide at its top and 0.8 at its foot, -0.85."""
    foot = shapely.Polygon([(-0.15, 0.3), (0.15, 0.3), (0.4, -0.85), (-0.4, -0.85)])
    return _outline(shapely.union(shapely.Point(0, 0.3).buffer(0.45, quad_segs=12), foot))


def _snake() -> list[tuple[float, float]]:
    """A band 0.26 wide along y = 0.45 sin(2.2 x) from x = -0.8 to 0.8."""
    xs = [-0.8 + 1.6 * k / 40 for k in range(41)]
    pen = shapely.LineString([(x, 0.45 * math.sin(2.2 * x)) for x in xs]).buffer(0.13, quad_segs=6)
    return _outline(shapely.simplify(pen, 0.002))


def _offset_ring() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A disk of radius 0.85 with a round hole of radius 0.4 centred at (0.25, 0.1): a ring 0.2-0.7 wide."""
    return _rings(
        shapely.difference(shapely.Point(0, 0).buffer(0.85, quad_segs=16), shapely.Point(0.25, 0.1).buffer(0.4))
    )


def _islands() -> list[tuple[float, float]]:
    """Two disks of radius 0.36 centred at (-0.48, -0.1) and (0.48, 0.15), joined by a bridge 0.1 wide."""
    bridge = shapely.LineString([(-0.48, -0.1), (0.48, 0.15)]).buffer(0.05, cap_style="flat")
    disks = [
        shapely.Point(-0.48, -0.1).buffer(0.36, quad_segs=12),
        shapely.Point(0.48, 0.15).buffer(0.36, quad_segs=12),
    ]
    return _outline(shapely.union_all([*disks, bridge]))


def _wheel() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A ring 0.85 out and 0.6 in with two spokes 0.16 wide across it, so four holes between them."""
    ring = shapely.difference(shapely.Point(0, 0).buffer(0.85, quad_segs=16), shapely.Point(0, 0).buffer(0.6))
    spokes = [shapely.box(-0.7, -0.08, 0.7, 0.08), shapely.box(-0.08, -0.7, 0.08, 0.7)]
    return _rings(shapely.union_all([ring, *spokes]))


def _letter_y() -> list[tuple[float, float]]:
    """A Y 1.55 tall: two arms 0.26 wide from (-0.6, 0.75) and (0.6, 0.75) meet at (0, 0.05) over a stem to -0.8."""
    pen = shapely.MultiLineString([[(-0.6, 0.75), (0.0, 0.05)], [(0.6, 0.75), (0.0, 0.05)], [(0.0, 0.05), (0.0, -0.8)]])
    return _outline(shapely.simplify(pen.buffer(0.13, quad_segs=4, cap_style="flat", join_style="mitre"), 0.002))


def _square_spiral() -> list[tuple[float, float]]:
    """A band 0.24 wide along a square spiral from (0, 0) out to (0.75, -0.75), its turns 0.45 apart."""
    path = [(0.0, 0.0), (0.3, 0.0), (0.3, 0.3), (-0.3, 0.3), (-0.3, -0.3), (0.75, -0.3), (0.75, 0.75), (-0.75, 0.75),
            (-0.75, -0.75), (0.75, -0.75)]  # fmt: skip
    band = shapely.LineString(path).buffer(0.12, quad_segs=2, cap_style="flat", join_style="mitre")
    return _outline(shapely.simplify(band, 0.002))


def _chain() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Three rings 0.34 out and 0.2 in, centred 0.55 apart on a slant: links of a chain, three holes."""
    centres = [(-0.55, -0.2), (0.0, 0.0), (0.55, 0.2)]
    rings = [
        shapely.difference(shapely.Point(c).buffer(0.34, quad_segs=12), shapely.Point(c).buffer(0.2)) for c in centres
    ]
    return _rings(shapely.union_all(rings))


def _swiss() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A square 1.5 across with five round holes of radius 0.17: one in the middle, four 0.4 out on its diagonals."""
    holes = [
        shapely.Point(x, y).buffer(0.17, quad_segs=8)
        for x, y in [(0, 0), (0.4, 0.4), (-0.4, 0.4), (-0.4, -0.4), (0.4, -0.4)]
    ]
    return _rings(shapely.difference(shapely.box(-0.75, -0.75, 0.75, 0.75), shapely.union_all(holes)))


def _figure_eight() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Two rings 0.4 out and 0.22 in, centred 0.38 north and south of the origin, overlapping: two holes."""
    rings = [
        shapely.difference(shapely.Point(0, y).buffer(0.4, quad_segs=12), shapely.Point(0, y).buffer(0.22))
        for y in (-0.38, 0.38)
    ]
    return _rings(shapely.union_all(rings))


def _letter_k() -> list[tuple[float, float]]:
    """A K: a bar 0.22 wide from -0.8 to 0.8 on the west, two arms 0.2 wide from its middle to the north-east
    and south-east corners."""
    bar = shapely.box(-0.6, -0.8, -0.38, 0.8)
    arms = [shapely.LineString([(-0.45, 0.0), (0.55, y)]).buffer(0.1, cap_style="flat") for y in (0.8, -0.8)]
    return _outline(shapely.union_all([bar, *arms]))


def _tri_holes() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A triangle (corners 0.85 from its centre, one north) with a round hole of radius 0.13 0.4 toward each corner."""
    corners = [(0.85 * math.cos(a), 0.85 * math.sin(a)) for a in (math.pi / 2 + k * 2 * math.pi / 3 for k in range(3))]
    holes = [shapely.Point(0.47 * x, 0.47 * y).buffer(0.13, quad_segs=8) for x, y in corners]
    return _rings(shapely.difference(shapely.Polygon(corners), shapely.union_all(holes)))


def _anchor() -> list[tuple[float, float]]:
    """A shank 0.14 wide from -0.55 to 0.7, a stock 0.8 by 0.14 across its top, and a lower half ring 0.6 out
    and 0.44 in centred 0.05 south of its top."""
    shank, stock = shapely.box(-0.07, -0.55, 0.07, 0.7), shapely.box(-0.4, 0.5, 0.4, 0.64)
    ring = shapely.difference(shapely.Point(0, 0.05).buffer(0.6, quad_segs=16), shapely.Point(0, 0.05).buffer(0.44))
    arc = shapely.intersection(ring, shapely.box(-1, -1, 1, 0.05))
    return _outline(shapely.union_all([shank, stock, arc]))


def _l_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An L (1.5 tall, 1.4 wide, arms 0.7 thick) with an L-shaped hole that leaves a band 0.18 wide all round."""
    outer = shapely.union(shapely.box(-0.75, -0.75, -0.05, 0.75), shapely.box(-0.75, -0.75, 0.65, -0.05))
    return _rings(shapely.difference(outer, outer.buffer(-0.18, join_style="mitre")))


def _pin() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A map pin: a disk of radius 0.45 centred 0.3 north with a hole of radius 0.18, on a point 0.85 south."""
    head = shapely.union(
        shapely.Point(0, 0.3).buffer(0.45, quad_segs=12), shapely.Polygon([(-0.36, 0.03), (0.36, 0.03), (0, -0.85)])
    )
    return _rings(shapely.difference(head, shapely.Point(0, 0.3).buffer(0.18, quad_segs=8)))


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
#: held-out set 23's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET23_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "ring-gap": (_ring_gap(), [], 0.4),
    "theta": (*_theta(), 0.45),
    "letter-s": (_letter_s(), [], 0.35),
    "star5": (_star5(), [], 0.5),
    "l-hole": (*_l_hole(), 0.4),
    "bowtie": (_bowtie(), [], 0.35),
}
#: held-out set 24's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET24_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "pentagon-frame": (*_pentagon_frame(), 0.45),
    "letter-h": (_letter_h(), [], 0.4),
    "x-cross": (_x_cross(), [], 0.4),
    "keyhole": (_keyhole(), [], 0.5),
    "snake": (_snake(), [], 0.35),
    "offset-ring": (*_offset_ring(), 0.5),
}
#: held-out set 25's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET25_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "islands": (_islands(), [], 0.45),
    "wheel": (*_wheel(), 0.5),
    "letter-y": (_letter_y(), [], 0.4),
    "square-spiral": (_square_spiral(), [], 0.35),
    "chain": (*_chain(), 0.4),
    "swiss": (*_swiss(), 0.5),
}
#: held-out set 26's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET26_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "figure-eight": (*_figure_eight(), 0.4),
    "letter-k": (_letter_k(), [], 0.4),
    "tri-holes": (*_tri_holes(), 0.5),
    "anchor": (_anchor(), [], 0.35),
    "l-frame": (*_l_frame(), 0.45),
    "pin": (*_pin(), 0.45),
}
#: the drawn shapes of each held-out set that has them
DRAWN = {
    **EARLIER, 21: SET21_SHAPES, 22: SET22_SHAPES, 23: SET23_SHAPES, 24: SET24_SHAPES, 25: SET25_SHAPES,
    26: SET26_SHAPES,
}  # fmt: skip
