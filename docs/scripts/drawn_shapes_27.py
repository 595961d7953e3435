"""The drawn shapes of held-out sets 27 to 30 (those of sets 13-26 are in :mod:`drawn_shapes` and
:mod:`drawn_shapes_21`), and :data:`DRAWN`, every set's: world [-1, 1]^2, each shape (outer ring, holes,
comm range)."""

from __future__ import annotations

import math

import shapely
import shapely.affinity
from drawn_shapes import _outline, _rings
from drawn_shapes_21 import DRAWN as EARLIER


def _track() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A running track turned 25 degrees: a stadium 1.7 long and 0.8 across (a box with round ends) less the
    stadium 0.2 inside it."""
    stadium = shapely.LineString([(-0.45, 0), (0.45, 0)]).buffer(0.4, quad_segs=12)
    band = shapely.difference(stadium, stadium.buffer(-0.2, quad_segs=12))
    return _rings(shapely.affinity.rotate(band, 25, origin=(0, 0)))


def _plus_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A plus sign with arms 0.55 wide reaching 0.8 out, hollowed to leave a band 0.17 wide all round."""
    plus = shapely.union(shapely.box(-0.8, -0.275, 0.8, 0.275), shapely.box(-0.275, -0.8, 0.275, 0.8))
    return _rings(shapely.difference(plus, plus.buffer(-0.17, join_style="mitre")))


def _star_ring() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A six-pointed star (points 0.85 out, notches 0.48 out, a point north) with a round hole of radius 0.2."""
    corners = [
        ((0.85 if k % 2 == 0 else 0.48) * math.cos(a), (0.85 if k % 2 == 0 else 0.48) * math.sin(a))
        for k, a in enumerate(math.pi / 2 + k * math.pi / 6 for k in range(12))
    ]
    return _rings(shapely.difference(shapely.Polygon(corners), shapely.Point(0, 0).buffer(0.2, quad_segs=8)))


def _two_frames() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Two square frames 0.9 on a side with bands 0.18 wide, south-west and north-east, overlapping in a square
    0.1 across at the corner where they meet."""
    frames = []
    for x0, y0 in ((-0.85, -0.85), (-0.05, -0.05)):
        box = shapely.box(x0, y0, x0 + 0.9, y0 + 0.9)
        frames.append(shapely.difference(box, box.buffer(-0.18, join_style="mitre")))
    return _rings(shapely.union_all(frames))


def _tilted_bar() -> list[tuple[float, float]]:
    """A bar 0.32 wide with round ends, from (-0.7, -0.45) to (0.7, 0.45)."""
    return _outline(shapely.LineString([(-0.7, -0.45), (0.7, 0.45)]).buffer(0.16, quad_segs=8))


def _t_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A T (a top bar 1.6 by 0.5, a stem 0.5 wide down to -0.85), hollowed to leave a band 0.16 wide all round."""
    tee = shapely.union(shapely.box(-0.8, 0.35, 0.8, 0.85), shapely.box(-0.25, -0.85, 0.25, 0.35))
    return _rings(shapely.difference(tee, tee.buffer(-0.16, join_style="mitre")))


def _quarter_ring() -> list[tuple[float, float]]:
    """A quarter of a ring (radii 1.25 and 1.55) centred at (-0.8, -0.8), near the south-west corner."""
    ring = shapely.difference(
        shapely.Point(-0.8, -0.8).buffer(1.55, quad_segs=24), shapely.Point(-0.8, -0.8).buffer(1.25)
    )
    return _outline(shapely.intersection(ring, shapely.box(-0.8, -0.8, 0.9, 0.9)))


def _oval_holes() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An ellipse (semi-axes 0.85 and 0.45) with four round holes of radius 0.1 in a row along its long axis."""
    oval = shapely.affinity.scale(shapely.Point(0, 0).buffer(1.0, quad_segs=16), 0.85, 0.45)
    holes = [shapely.Point(x, 0).buffer(0.1, quad_segs=8) for x in (-0.5, -0.17, 0.17, 0.5)]
    return _rings(shapely.difference(oval, shapely.union_all(holes)))


def _crosshair() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A ring (radii 0.55 and 0.75) crossed by a plus of bars 0.16 wide reaching 0.9 out: four holes."""
    ring = shapely.difference(shapely.Point(0, 0).buffer(0.75, quad_segs=16), shapely.Point(0, 0).buffer(0.55))
    bars = shapely.union(shapely.box(-0.9, -0.08, 0.9, 0.08), shapely.box(-0.08, -0.9, 0.08, 0.9))
    return _rings(shapely.union(ring, bars))


def _arrow_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An arrow pointing north-east (a shaft 0.5 wide and a head 1.1 wide), hollowed to a band 0.15 wide."""
    arrow = shapely.Polygon([(-0.25, -0.8), (0.25, -0.8), (0.25, 0.1), (0.55, 0.1), (0.0, 0.8), (-0.55, 0.1),
                             (-0.25, 0.1)])  # fmt: skip
    band = shapely.difference(arrow, arrow.buffer(-0.15, join_style="mitre"))
    return _rings(shapely.affinity.rotate(band, -45, origin=(0, 0)))


def _letter_a() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A capital A 1.5 tall: two legs 0.3 wide meeting at the top, a bar across, the triangle above it a hole."""
    outer = shapely.Polygon([(-0.75, -0.75), (-0.42, -0.75), (-0.3, -0.35), (0.3, -0.35), (0.42, -0.75),
                             (0.75, -0.75), (0.12, 0.75), (-0.12, 0.75)])  # fmt: skip
    hole = shapely.Polygon([(-0.19, -0.05), (0.19, -0.05), (0.0, 0.42)])
    return _rings(shapely.difference(outer, hole))


def _zigzag() -> list[tuple[float, float]]:
    """A band 0.3 wide along a zigzag of four legs from (-0.75, -0.55) to (0.75, -0.55), its corners rounded."""
    line = shapely.LineString([(-0.75, -0.55), (-0.375, 0.55), (0.0, -0.55), (0.375, 0.55), (0.75, -0.55)])
    return _outline(line.buffer(0.15, quad_segs=8, cap_style="flat"))


def _octagon_bar() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A regular octagon 0.85 out, hollowed to a band 0.18 wide, crossed east to west by a bar 0.18 wide."""
    octagon = shapely.Polygon([(0.85 * math.cos(math.pi / 8 + k * math.pi / 4), 0.85 * math.sin(math.pi / 8 + k * math.pi / 4))
                               for k in range(8)])  # fmt: skip
    frame = shapely.difference(octagon, octagon.buffer(-0.18, join_style="mitre"))
    return _rings(shapely.union(frame, shapely.intersection(octagon, shapely.box(-1.0, -0.09, 1.0, 0.09))))


def _ring_in_square() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A square frame (half side 0.8, a band 0.15 wide) with a ring (radii 0.52 and 0.68) inside it, the two
    meeting at the middle of each side: five holes."""
    square = shapely.difference(shapely.box(-0.8, -0.8, 0.8, 0.8), shapely.box(-0.65, -0.65, 0.65, 0.65))
    ring = shapely.difference(shapely.Point(0, 0).buffer(0.68, quad_segs=16), shapely.Point(0, 0).buffer(0.52))
    return _rings(shapely.union(square, ring))


def _parallelogram_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A parallelogram 1.2 wide and 1.2 tall leaning east by 0.5, hollowed to leave a band 0.2 wide."""
    shape = shapely.Polygon([(-0.85, -0.6), (0.35, -0.6), (0.85, 0.6), (-0.35, 0.6)])
    return _rings(shapely.difference(shape, shape.buffer(-0.2, join_style="mitre")))


def _letter_g() -> list[tuple[float, float]]:
    """A G: three quarters and more of a ring (radii 0.5 and 0.75) open to the east, with a bar in from the south
    end of the opening to the centre."""
    ring = shapely.difference(shapely.Point(0, 0).buffer(0.75, quad_segs=24), shapely.Point(0, 0).buffer(0.5))
    opening = shapely.Polygon([(0, 0), (1.0, 0.0), (1.0, 0.75)])
    bar = shapely.box(0.05, -0.12, 0.75, 0.1)
    return _outline(shapely.union(shapely.difference(ring, opening), bar))


def _star_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A five-pointed star (points 0.85 out, notches 0.4 out, a point north), hollowed to a band 0.14 wide."""
    star = shapely.Polygon([((0.85 if k % 2 == 0 else 0.4) * math.sin(k * math.pi / 5),
                             (0.85 if k % 2 == 0 else 0.4) * math.cos(k * math.pi / 5)) for k in range(10)])  # fmt: skip
    return _rings(shapely.difference(star, star.buffer(-0.14, join_style="mitre")))


def _brackets() -> list[tuple[float, float]]:
    """Two square brackets, [ and ], each 1.3 tall with arms 0.2 thick, joined by a bar 0.16 thick across."""
    left = shapely.difference(shapely.box(-0.8, -0.65, -0.2, 0.65), shapely.box(-0.6, -0.45, -0.2, 0.45))
    right = shapely.affinity.scale(left, -1.0, 1.0, origin=(0, 0))
    return _outline(shapely.union_all([left, right, shapely.box(-0.6, -0.08, 0.6, 0.08)]))


def _double_l() -> list[tuple[float, float]]:
    """Two L-shaped bands 0.18 wide, one inside the other 0.12 apart, joined at the corner by a square."""
    outer = shapely.difference(shapely.box(-0.8, -0.8, 0.8, 0.8), shapely.box(-0.62, -0.62, 0.8, 0.8))
    inner = shapely.difference(shapely.box(-0.5, -0.5, 0.8, 0.8), shapely.box(-0.32, -0.32, 0.8, 0.8))
    return _outline(shapely.union_all([outer, inner, shapely.box(-0.8, -0.8, -0.32, -0.32)]))


def _steps_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A staircase of three steps 0.5 wide and 0.5 high, its outline hollowed to a band 0.16 wide."""
    steps = shapely.union_all([shapely.box(-0.75 + 0.5 * k, -0.75, -0.25 + 0.5 * k, -0.25 + 0.5 * k) for k in range(3)])
    return _rings(shapely.difference(steps, steps.buffer(-0.16, join_style="mitre")))


def _trapezoid_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A trapezoid (1.7 across the bottom, 0.9 across the top, 1.2 tall) hollowed to a band 0.17 wide, with a
    bar 0.17 wide down its middle: two holes."""
    shape = shapely.Polygon([(-0.85, -0.6), (0.85, -0.6), (0.45, 0.6), (-0.45, 0.6)])
    frame = shapely.difference(shape, shape.buffer(-0.17, join_style="mitre"))
    return _rings(shapely.union(frame, shapely.intersection(shape, shapely.box(-0.085, -1.0, 0.085, 1.0))))


#: held-out set 27's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET27_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "track": (*_track(), 0.45),
    "letter-m": ([(-0.75, -0.75), (-0.75, 0.75), (-0.5, 0.75), (0.0, 0.15), (0.5, 0.75), (0.75, 0.75),
                  (0.75, -0.75), (0.5, -0.75), (0.5, 0.3), (0.0, -0.3), (-0.5, 0.3), (-0.5, -0.75)], [], 0.4),
    "plus-frame": (*_plus_frame(), 0.45),
    "star-ring": (*_star_ring(), 0.5),
    "two-frames": (*_two_frames(), 0.4),
    "tilted-bar": (_tilted_bar(), [], 0.35),
}  # fmt: skip
#: held-out set 28's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET28_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "letter-w": ([(-0.85, 0.7), (-0.6, 0.7), (-0.38, -0.25), (-0.12, 0.45), (0.12, 0.45), (0.38, -0.25), (0.6, 0.7),
                  (0.85, 0.7), (0.5, -0.75), (0.26, -0.75), (0.0, 0.0), (-0.26, -0.75), (-0.5, -0.75)], [], 0.4),
    "t-frame": (*_t_frame(), 0.45),
    "quarter-ring": (_quarter_ring(), [], 0.4),
    "oval-holes": (*_oval_holes(), 0.5),
    "crosshair": (*_crosshair(), 0.45),
    "arrow-frame": (*_arrow_frame(), 0.4),
}  # fmt: skip
#: held-out set 29's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET29_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "letter-a": (*_letter_a(), 0.4),
    "zigzag": (_zigzag(), [], 0.45),
    "octagon-bar": (*_octagon_bar(), 0.45),
    "ring-in-square": (*_ring_in_square(), 0.45),
    "parallelogram-frame": (*_parallelogram_frame(), 0.45),
    "letter-g": (_letter_g(), [], 0.4),
}
#: held-out set 30's six shapes, drawn for it, as :data:`drawn_shapes.NEW_SHAPES`
SET30_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "star-frame": (*_star_frame(), 0.4),
    "brackets": (_brackets(), [], 0.45),
    "double-l": (_double_l(), [], 0.4),
    "steps-frame": (*_steps_frame(), 0.45),
    "trapezoid-frame": (*_trapezoid_frame(), 0.45),
    "letter-n": ([(-0.7, -0.75), (-0.7, 0.75), (-0.45, 0.75), (0.45, -0.3), (0.45, 0.75), (0.7, 0.75), (0.7, -0.75),
                  (0.45, -0.75), (-0.45, 0.3), (-0.45, -0.75)], [], 0.4),
}  # fmt: skip
#: the drawn shapes of each held-out set that has them
DRAWN = {**EARLIER, 27: SET27_SHAPES, 28: SET28_SHAPES, 29: SET29_SHAPES, 30: SET30_SHAPES}
