"""The shapes drawn for held-out sets 13 to 20 (docs/scripts/sweep.py writes the sets): for each set, its six
shapes as (outer ring, holes, comm range) in the world [-1, 1]^2, none a shipped scenario's target."""

from __future__ import annotations

import math

import shapely
import shapely.affinity


def _ring(ring: shapely.LinearRing) -> list[tuple[float, float]]:
    """The points of ``ring`` rounded to 3 decimals, without the closing repeat."""
    return [(round(x, 3), round(y, 3)) for x, y in ring.coords[:-1]]


def _outline(shape: shapely.Polygon) -> list[tuple[float, float]]:
    """The outer ring of ``shape`` (:func:`_ring`)."""
    return _ring(shape.exterior)


def _crescent() -> list[tuple[float, float]]:
    """A disk of radius 0.75 less one of 0.55 whose centre is 0.3 east: two horns open to the east."""
    return _outline(
        shapely.difference(shapely.Point(0, 0).buffer(0.75, quad_segs=8), shapely.Point(0.3, 0).buffer(0.55))
    )


def _horseshoe() -> list[tuple[float, float]]:
    """The ring between radii 0.45 and 0.8 above y = -0.3: an arch whose two feet point south."""
    disk = shapely.Point(0, 0).buffer
    return _outline(
        shapely.intersection(
            shapely.difference(disk(0.8, quad_segs=8), disk(0.45, quad_segs=8)), shapely.box(-1, -0.3, 1, 1)
        )
    )


def _ellipse() -> list[tuple[float, float]]:
    """An ellipse of semi-axes 0.85 and 0.45, its long axis turned 30 degrees from east: convex and smooth."""
    unit = shapely.Point(0, 0).buffer(1, quad_segs=8)
    return _outline(shapely.affinity.rotate(shapely.affinity.scale(unit, 0.85, 0.45), 30))


def _heart() -> list[tuple[float, float]]:
    """Two lobes of radius 0.38 on a triangle that points south to (0, -0.8): a notch between the lobes."""
    lobes = [shapely.Point(x, 0.3).buffer(0.38, quad_segs=6) for x in (-0.32, 0.32)]
    return _outline(shapely.union_all([*lobes, shapely.Polygon([(-0.66, 0.12), (0.66, 0.12), (0, -0.8)])]))


def _pacman() -> list[tuple[float, float]]:
    """A disk of radius 0.78 less a wedge opening east (a mouth of about 62 degrees), its tip at the centre."""
    wedge = shapely.Polygon([(0, 0), (1, 0.6), (1, -0.6)])
    return _outline(shapely.difference(shapely.Point(0, 0).buffer(0.78, quad_segs=8), wedge))


def _rings(shape: shapely.Polygon) -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """The outer ring and the holes of ``shape`` (:func:`_ring` each)."""
    return _outline(shape), [_ring(hole) for hole in shape.interiors]


def _fish() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """An elliptic body (semi-axes 0.5 and 0.32, centred 0.2 west) and a forked tail to the east."""
    body = shapely.affinity.scale(shapely.Point(0, 0).buffer(1, quad_segs=8), 0.5, 0.32)
    tail = shapely.Polygon([(0.2, 0.0), (0.8, 0.42), (0.62, 0.0), (0.8, -0.42)])
    return _rings(shapely.union(shapely.affinity.translate(body, -0.2, 0), tail))


def _key() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A key: a round bow (radius 0.33) with a hole (0.14) in the west, a shaft 0.16 wide and two teeth."""
    bow = shapely.difference(shapely.Point(-0.5, 0).buffer(0.33, quad_segs=8), shapely.Point(-0.5, 0).buffer(0.14))
    parts = [
        bow,
        shapely.box(-0.2, -0.08, 0.8, 0.08),
        shapely.box(0.45, -0.32, 0.57, 0),
        shapely.box(0.68, -0.32, 0.8, 0),
    ]
    return _rings(shapely.union_all(parts))


def _spiral() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A square spiral corridor 0.2 wide, turning inward twice: long, thin and folded."""
    path = [(-0.75, -0.75), (0.75, -0.75), (0.75, 0.75), (-0.45, 0.75), (-0.45, -0.35), (0.35, -0.35), (0.35, 0.3)]
    return _rings(shapely.LineString(path).buffer(0.1, cap_style="flat", join_style="mitre"))


def _cog() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A cog: a disk of radius 0.5 with eight teeth out to 0.72 and an axle hole of radius 0.18."""
    tooth = shapely.box(0.45, -0.09, 0.72, 0.09)
    teeth = [shapely.affinity.rotate(tooth, 45 * k, origin=(0, 0)) for k in range(8)]
    wheel = shapely.union_all([shapely.Point(0, 0).buffer(0.5, quad_segs=8), *teeth])
    return _rings(shapely.difference(wheel, shapely.Point(0, 0).buffer(0.18, quad_segs=8)))


def _spinner() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """Three rooms (disks of radius 0.28) 0.6 from the centre, joined to it by arms 0.12 wide."""
    rooms, arms = [], []
    for k in range(3):
        rooms.append(shapely.affinity.rotate(shapely.Point(0.6, 0).buffer(0.28, quad_segs=8), 90 + 120 * k, (0, 0)))
        arms.append(shapely.affinity.rotate(shapely.box(0, -0.06, 0.6, 0.06), 90 + 120 * k, origin=(0, 0)))
    return _rings(shapely.union_all([*rooms, *arms]))


def _hash() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A hash sign: two bars across and two down, 0.2 wide, 0.3 either side of the centre; a square hole."""
    bars = [shapely.box(-0.8, c - 0.1, 0.8, c + 0.1) for c in (-0.3, 0.3)]
    bars += [shapely.box(c - 0.1, -0.8, c + 0.1, 0.8) for c in (-0.3, 0.3)]
    return _rings(shapely.union_all(bars))


def _hexagram() -> list[tuple[float, float]]:
    """A six-pointed star: two triangles of circumradius 0.8, one pointing north, one south."""
    up = shapely.Polygon([(0.8 * math.sin(math.radians(a)), 0.8 * math.cos(math.radians(a))) for a in (0, 120, 240)])
    return _outline(shapely.union(up, shapely.affinity.rotate(up, 180, origin=(0, 0))))


def _barbell() -> list[tuple[float, float]]:
    """Two disks (radius 0.3) at opposite corners, joined along the diagonal by a bar 0.14 wide."""
    ends = [shapely.Point(c, c).buffer(0.3, quad_segs=8) for c in (-0.5, 0.5)]
    bar = shapely.LineString([(-0.5, -0.5), (0.5, 0.5)]).buffer(0.07, cap_style="flat")
    return _outline(shapely.union_all([*ends, bar]))


def _teardrop() -> list[tuple[float, float]]:
    """A disk (radius 0.45, centred 0.2 south) drawn up to a point at (0, 0.85)."""
    drop = shapely.convex_hull(shapely.union(shapely.Point(0, -0.2).buffer(0.45, quad_segs=8), shapely.Point(0, 0.85)))
    return _outline(drop)


def _clover() -> list[tuple[float, float]]:
    """Three overlapping disks (radius 0.38) 0.4 from the centre: a trefoil with three notches."""
    leaves = [shapely.Point(0.4 * math.cos(math.radians(a)), 0.4 * math.sin(math.radians(a))).buffer(0.38, quad_segs=8)
              for a in (90, 210, 330)]  # fmt: skip
    return _outline(shapely.union_all(leaves))


def _ladder() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A ladder: two rails 0.16 wide, 0.8 apart, joined by four rungs 0.12 wide (three holes between them)."""
    rails = [shapely.box(x - 0.08, -0.8, x + 0.08, 0.8) for x in (-0.4, 0.4)]
    rungs = [shapely.box(-0.4, y - 0.06, 0.4, y + 0.06) for y in (-0.74, -0.25, 0.25, 0.74)]
    return _rings(shapely.union_all([*rails, *rungs]))


def _pinwheel() -> list[tuple[float, float]]:
    """Four right-triangle blades (legs 0.7) turning about a square hub of side 0.3."""
    blade = shapely.Polygon([(0.0, 0.0), (0.75, 0.0), (0.75, 0.7)])
    hub = shapely.box(-0.15, -0.15, 0.15, 0.15)
    return _outline(
        shapely.union_all([hub, *(shapely.affinity.rotate(blade, 90 * k, origin=(0, 0)) for k in range(4))])
    )


def _mushroom() -> list[tuple[float, float]]:
    """A half-disk cap (radius 0.75) on a stem 0.3 wide and 0.7 long."""
    cap = shapely.intersection(shapely.Point(0, 0.0).buffer(0.75, quad_segs=8), shapely.box(-1, 0.0, 1, 1))
    return _outline(shapely.union(cap, shapely.box(-0.15, -0.75, 0.15, 0.05)))


def _lattice() -> list[tuple[float, float]]:
    """Nine square rooms (side 0.34) on a 3 x 3 grid 0.6 apart, neighbours joined by passages 0.1 wide."""
    rooms = [shapely.box(x - 0.17, y - 0.17, x + 0.17, y + 0.17) for x in (-0.6, 0, 0.6) for y in (-0.6, 0, 0.6)]
    halls = [shapely.box(-0.6, y - 0.05, 0.6, y + 0.05) for y in (-0.6, 0, 0.6)]
    halls += [shapely.box(x - 0.05, -0.6, x + 0.05, 0.6) for x in (-0.6, 0, 0.6)]
    return _outline(shapely.union_all([*rooms, *halls]))


def _trident() -> list[tuple[float, float]]:
    """A handle 0.16 wide, a crossbar, and three prongs 0.14 wide pointing north."""
    parts = [shapely.box(-0.08, -0.85, 0.08, 0.1), shapely.box(-0.6, 0.0, 0.6, 0.18)]
    parts += [shapely.box(x - 0.07, 0.1, x + 0.07, 0.85) for x in (-0.53, 0.0, 0.53)]
    return _outline(shapely.union_all(parts))


def _wave() -> list[tuple[float, float]]:
    """A band 0.24 wide along one and a half periods of a sine of amplitude 0.45."""
    xs = [-0.85 + 1.7 * k / 60 for k in range(61)]
    line = shapely.LineString([(x, 0.45 * math.sin(1.5 * 2 * math.pi * (x + 0.85) / 1.7)) for x in xs])
    return _outline(line.buffer(0.12, cap_style="flat"))


def _cheese() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A regular hexagon (circumradius 0.8) with three round holes (radii 0.12, 0.16, 0.2)."""
    hexagon = shapely.Polygon([(0.8 * math.cos(math.radians(60 * k)), 0.8 * math.sin(math.radians(60 * k)))
                               for k in range(6)])  # fmt: skip
    holes = [shapely.Point(-0.3, 0.25).buffer(0.12, quad_segs=6), shapely.Point(0.3, 0.2).buffer(0.16, quad_segs=6),
             shapely.Point(0.0, -0.35).buffer(0.2, quad_segs=6)]  # fmt: skip
    return _rings(shapely.difference(hexagon, shapely.union_all(holes)))


def _double_ring() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A ring (radii 0.6-0.8) around a ring (0.2-0.38), joined by two bridges 0.12 wide."""
    outer = shapely.difference(shapely.Point(0, 0).buffer(0.8, quad_segs=8), shapely.Point(0, 0).buffer(0.6))
    inner = shapely.difference(shapely.Point(0, 0).buffer(0.38, quad_segs=8), shapely.Point(0, 0).buffer(0.2))
    bridges = [shapely.box(0.3, -0.06, 0.7, 0.06), shapely.box(-0.7, -0.06, -0.3, 0.06)]
    return _rings(shapely.union_all([outer, inner, *bridges]))


def _bone() -> list[tuple[float, float]]:
    """A dog bone: a bar 0.2 wide between two pairs of round knobs (radius 0.2)."""
    knobs = [shapely.Point(x, y).buffer(0.2, quad_segs=8) for x in (-0.65, 0.65) for y in (-0.17, 0.17)]
    return _outline(shapely.union_all([shapely.box(-0.65, -0.1, 0.65, 0.1), *knobs]))


def _seven() -> list[tuple[float, float]]:
    """The digit 7: a bar 0.24 thick across the top and a stroke 0.22 wide down to the south-west."""
    top = shapely.box(-0.6, 0.56, 0.65, 0.8)
    stroke = shapely.LineString([(0.55, 0.6), (-0.25, -0.8)]).buffer(0.11, cap_style="flat")
    return _outline(shapely.union(top, stroke))


def _lens() -> list[tuple[float, float]]:
    """The overlap of two disks of radius 0.8 whose centres are 0.9 apart: a pointed lens."""
    return _outline(shapely.intersection(shapely.Point(-0.45, 0).buffer(0.8, quad_segs=16),
                                         shapely.Point(0.45, 0).buffer(0.8, quad_segs=16)))  # fmt: skip


def _castle() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A keep with four merlons 0.2 wide on top and a gate 0.3 wide cut up from the ground."""
    merlons = [shapely.box(x, 0.4, x + 0.2, 0.7) for x in (-0.7, -0.3, 0.1, 0.5)]
    keep = shapely.difference(shapely.box(-0.7, -0.7, 0.7, 0.4), shapely.box(-0.15, -0.8, 0.15, -0.35))
    return _rings(shapely.union_all([keep, *merlons]))


def _omega() -> list[tuple[float, float]]:
    """The letter omega: a band 0.22 wide round a circle of radius 0.5, open at the bottom, on two feet."""
    band = shapely.difference(shapely.Point(0, 0.1).buffer(0.61, quad_segs=12), shapely.Point(0, 0.1).buffer(0.39))
    band = shapely.difference(band, shapely.Polygon([(0, 0.1), (-0.45, -0.8), (0.45, -0.8)]))
    feet = [shapely.box(-0.75, -0.62, -0.2, -0.4), shapely.box(0.2, -0.62, 0.75, -0.4)]
    return _outline(shapely.union_all([band, *feet]))


def _tree() -> list[tuple[float, float]]:
    """A fir tree: two stacked triangles of canopy over a trunk 0.24 wide."""
    low = shapely.Polygon([(-0.75, -0.35), (0.75, -0.35), (0.0, 0.45)])
    high = shapely.Polygon([(-0.55, 0.15), (0.55, 0.15), (0.0, 0.85)])
    return _outline(shapely.union_all([low, high, shapely.box(-0.12, -0.8, 0.12, -0.3)]))


def _triangle_frame() -> tuple[list[tuple[float, float]], list[list[tuple[float, float]]]]:
    """A triangle with a triangular hole: its own shape scaled by 0.45 about its centroid."""
    outer = shapely.Polygon([(-0.8, -0.7), (0.8, -0.7), (0.0, 0.8)])
    return _rings(shapely.difference(outer, shapely.affinity.scale(outer, 0.45, 0.45, origin="centroid")))


def _hook() -> list[tuple[float, float]]:
    """The letter J: a stem 0.24 wide down to a half ring (radii 0.2-0.44) that curls to the west."""
    stem = shapely.box(0.2, -0.3, 0.44, 0.8)
    ring = shapely.difference(shapely.Point(0, -0.3).buffer(0.44, quad_segs=12), shapely.Point(0, -0.3).buffer(0.2))
    return _outline(shapely.union(stem, shapely.intersection(ring, shapely.box(-0.5, -0.8, 0.5, -0.3))))


def _bean() -> list[tuple[float, float]]:
    """A bean: an ellipse (semi-axes 0.8 and 0.5) with a bite of radius 0.35 taken from its top."""
    ellipse = shapely.affinity.scale(shapely.Point(0, 0).buffer(1.0, quad_segs=16), 0.8, 0.5)
    return _outline(shapely.difference(ellipse, shapely.Point(0, 0.6).buffer(0.35, quad_segs=12)))


#: held-out set 13's six shapes, drawn for it: (outer ring, holes, comm range), world [-1, 1]^2
NEW_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "tee": ([(-0.7, 0.65), (-0.7, 0.3), (-0.15, 0.3), (-0.15, -0.75), (0.15, -0.75), (0.15, 0.3), (0.7, 0.3),
             (0.7, 0.65)], [], 0.4),
    "crescent": (_crescent(), [], 0.35),
    "chevron": ([(-0.7, 0.7), (-0.3, 0.7), (0.5, 0.0), (-0.3, -0.7), (-0.7, -0.7), (0.1, 0.0)], [], 0.5),
    "diamond-frame": ([(0.85, 0.0), (0.0, 0.85), (-0.85, 0.0), (0.0, -0.85)],
                      [[(0.45, 0.0), (0.0, 0.45), (-0.45, 0.0), (0.0, -0.45)]], 0.45),
    "hourglass": ([(-0.7, 0.75), (0.7, 0.75), (0.08, 0.0), (0.7, -0.75), (-0.7, -0.75), (-0.08, 0.0)], [], 0.3),
    "stairs": ([(-0.8, -0.8), (0.8, -0.8), (0.8, -0.4), (0.4, -0.4), (0.4, 0.0), (0.0, 0.0), (0.0, 0.4),
                (-0.4, 0.4), (-0.4, 0.8), (-0.8, 0.8)], [], 0.6),
}  # fmt: skip
#: held-out set 14's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET14_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "arrow": ([(-0.2, -0.8), (0.2, -0.8), (0.2, 0.1), (0.6, 0.1), (0.0, 0.8), (-0.6, 0.1), (-0.2, 0.1)], [], 0.35),
    "horseshoe": (_horseshoe(), [], 0.4),
    "kite": ([(0.0, 0.85), (0.45, 0.2), (0.0, -0.85), (-0.45, 0.2)], [], 0.3),
    "window": ([(-0.7, -0.7), (0.7, -0.7), (0.7, 0.7), (-0.7, 0.7)],
               [[(-0.55, -0.55), (-0.1, -0.55), (-0.1, -0.1), (-0.55, -0.1)],
                [(0.1, -0.55), (0.55, -0.55), (0.55, -0.1), (0.1, -0.1)],
                [(0.1, 0.1), (0.55, 0.1), (0.55, 0.55), (0.1, 0.55)],
                [(-0.55, 0.1), (-0.1, 0.1), (-0.1, 0.55), (-0.55, 0.55)]], 0.5),
    "trapezoid": ([(-0.8, -0.6), (0.8, -0.6), (0.3, 0.6), (-0.3, 0.6)], [], 0.45),
    "zed": ([(-0.8, 0.2), (-0.8, 0.8), (0.2, 0.8), (0.2, -0.2), (0.8, -0.2), (0.8, -0.8), (-0.2, -0.8), (-0.2, 0.2)],
            [], 0.6),
}  # fmt: skip
#: held-out set 15's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET15_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "bolt": ([(-0.3, 0.85), (0.35, 0.85), (0.05, 0.2), (0.45, 0.2), (-0.25, -0.85), (-0.05, -0.1), (-0.45, -0.1)],
             [], 0.35),
    "boomerang": ([(-0.8, 0.6), (-0.5, 0.8), (0.0, 0.15), (0.5, 0.8), (0.8, 0.6), (0.0, -0.6)], [], 0.4),
    "ellipse": (_ellipse(), [], 0.3),
    "heart": (_heart(), [], 0.5),
    "pacman": (_pacman(), [], 0.45),
    "house": ([(-0.7, -0.75), (0.7, -0.75), (0.7, 0.2), (0.0, 0.85), (-0.7, 0.2)],
              [[(-0.45, -0.35), (-0.1, -0.35), (-0.1, 0.0), (-0.45, 0.0)]], 0.6),
}  # fmt: skip
#: held-out set 16's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET16_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "fish": (*_fish(), 0.4),
    "key": (*_key(), 0.35),
    "spiral": (*_spiral(), 0.3),
    "cog": (*_cog(), 0.5),
    "spinner": (*_spinner(), 0.45),
    "hash": (*_hash(), 0.6),
}
#: held-out set 17's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET17_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "hexagram": (_hexagram(), [], 0.4),
    "barbell": (_barbell(), [], 0.35),
    "letter-e": ([(-0.6, -0.8), (0.7, -0.8), (0.7, -0.5), (-0.25, -0.5), (-0.25, -0.15), (0.5, -0.15), (0.5, 0.15),
                  (-0.25, 0.15), (-0.25, 0.5), (0.7, 0.5), (0.7, 0.8), (-0.6, 0.8)], [], 0.5),
    "teardrop": (_teardrop(), [], 0.3),
    "ladder": (*_ladder(), 0.45),
    "clover": (_clover(), [], 0.6),
}  # fmt: skip
#: held-out set 18's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET18_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "pinwheel": (_pinwheel(), [], 0.45),
    "mushroom": (_mushroom(), [], 0.35),
    "lattice": (_lattice(), [], 0.4),
    "trident": (_trident(), [], 0.3),
    "wave": (_wave(), [], 0.5),
    "cheese": (*_cheese(), 0.6),
}
#: held-out set 19's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET19_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "crown": ([(-0.8, -0.6), (0.8, -0.6), (0.8, 0.7), (0.45, 0.1), (0.0, 0.8), (-0.45, 0.1), (-0.8, 0.7)], [], 0.4),
    "double-ring": (*_double_ring(), 0.35),
    "boot": ([(-0.5, 0.85), (0.0, 0.85), (0.0, -0.3), (0.75, -0.3), (0.75, -0.75), (-0.5, -0.75)], [], 0.5),
    "bone": (_bone(), [], 0.3),
    "seven": (_seven(), [], 0.45),
    "lens": (_lens(), [], 0.6),
}
#: held-out set 20's six shapes, drawn for it, as :data:`NEW_SHAPES`
SET20_SHAPES: dict[str, tuple[list[tuple[float, float]], list[list[tuple[float, float]]], float]] = {
    "castle": (*_castle(), 0.4),
    "omega": (_omega(), [], 0.35),
    "tree": (_tree(), [], 0.45),
    "triangle-frame": (*_triangle_frame(), 0.5),
    "hook": (_hook(), [], 0.3),
    "bean": (_bean(), [], 0.6),
}
#: the drawn shapes of each held-out set that has them
DRAWN = {
    13: NEW_SHAPES,
    14: SET14_SHAPES,
    15: SET15_SHAPES,
    16: SET16_SHAPES,
    17: SET17_SHAPES,
    18: SET18_SHAPES,
    19: SET19_SHAPES,
    20: SET20_SHAPES,
}
