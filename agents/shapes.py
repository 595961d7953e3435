"""Random target shapes in plane units, the training mix's building blocks (``agents.targets`` sizes them
and draws the swarm that flies them).

Star-shaped polygons and unions of 2-3 rectangles (L, T, U, Z shapes), some
with a hole; thin targets drawn at the swarm's scale, corridors that turn
1-4 times and 2-3 rooms joined by narrow passages, a few disks wide; and
frames, bands a few disks wide around a polygon, closed (a hole in the
middle) or cut open (a C or an arch).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def random_target(rng: np.random.Generator) -> tuple[list[list[float]], list[list[list[float]]]]:
    """A random free-form target: star-shaped or a union of rectangles, sometimes with a hole.

    Area between 0.3 and 1.0 plane units^2, so 4-8 UAVs face both targets
    they can fill and ones too large to fill. Centred on its centroid.
    """
    import shapely

    for _ in range(100):
        ring = _random_blocks(rng) if rng.random() < 0.5 else _random_star(rng)
        if ring is None:
            continue
        poly = shapely.Polygon(ring)
        area = rng.uniform(0.3, 1.0)
        ring = ring * math.sqrt(area / poly.area)
        poly = shapely.Polygon(ring)
        c = np.array(poly.centroid.coords[0])
        ring = ring - c
        poly = shapely.Polygon(ring)
        if 2 * np.max(np.hypot(*ring.T)) > 1.9:  # must fit the 2x2 world at any rotation
            continue
        holes: list[list[list[float]]] = []
        if rng.random() < 0.25:
            hr = rng.uniform(0.08, 0.18)
            hole = hr * np.stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)], axis=1)
            hole = hole + rng.uniform(-0.2, 0.2, size=2)
            if poly.buffer(-0.02).contains(shapely.Polygon(hole)):
                holes = [hole.round(4).tolist()]
        out = ring.round(4).tolist()
        if not shapely.Polygon(out, holes).is_valid:  # rounding can make a thin part self-intersect
            continue
        return out, holes
    return [[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]], []


def _random_blocks(rng: np.random.Generator) -> np.ndarray | None:
    """The union of 2-3 overlapping random rectangles: L, T, U and Z shapes."""
    import shapely

    boxes = []
    x, y = 0.0, 0.0
    for _ in range(int(rng.integers(2, 4))):
        w, h = rng.uniform(0.2, 0.9, size=2)
        boxes.append(shapely.box(x - w / 2, y - h / 2, x + w / 2, y + h / 2))
        x, y = x + rng.uniform(-0.45, 0.45), y + rng.uniform(-0.45, 0.45)
    shape = shapely.union_all(boxes)
    if shape.geom_type != "Polygon" or len(shape.interiors) or shape.area < 1e-3:
        return None
    shape = shapely.simplify(shape, 0.0)
    return np.array(shape.exterior.coords[:-1])


def _random_star(rng: np.random.Generator) -> np.ndarray | None:
    """A random star-shaped (often concave) polygon around the origin."""
    import shapely

    k = int(rng.integers(4, 11))
    ang = np.sort(rng.uniform(0, 2 * np.pi, size=k))
    if np.max(np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))) > 2.2:
        return None
    rad = rng.uniform(0.45, 1.0, size=k)
    ring = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
    poly = shapely.Polygon(ring)
    if not poly.is_valid or poly.area < 1e-3:
        return None
    return ring


#: the widths of thin targets' corridors and passages (in coverage radii) and the gaps between rooms (plane
#: units): ``standard`` for every mix but one; ``narrow`` adds corridors and passages narrower than a disk
#: and longer passages, where a small swarm must string itself out through them
THIN_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "standard": {"corridor": (2.2, 4.0), "passage": (2.2, 3.5), "gap": (0.15, 0.4)},
    "narrow": {"corridor": (1.2, 4.0), "passage": (1.0, 3.5), "gap": (0.15, 0.7)},
}


def _corridor(rng: np.random.Generator, radius: float, ranges: dict[str, tuple[float, float]]) -> Any:
    """A corridor ``ranges["corridor"]`` radii wide (2.2r-4r by default) along a path of 2-5 straight runs,
    each turning 90 degrees from the last."""
    import shapely

    width = rng.uniform(*ranges["corridor"]) * radius
    pts, heading = [np.zeros(2)], rng.uniform(0, 2 * np.pi)
    for _ in range(int(rng.integers(2, 6))):
        step = rng.uniform(0.3, 0.9) * np.array([np.cos(heading), np.sin(heading)])
        pts.append(pts[-1] + step)
        heading += rng.choice([-np.pi / 2, np.pi / 2])
    return shapely.LineString(pts).buffer(width / 2, cap_style="square", join_style="mitre")


def _rooms(rng: np.random.Generator, radius: float, ranges: dict[str, tuple[float, float]]) -> Any:
    """2-3 rectangular rooms in a row (each turning or not), ``ranges["gap"]`` apart (0.15-0.4 by default),
    joined by passages ``ranges["passage"]`` radii wide (2.2r-3.5r by default)."""
    import shapely

    parts, centre, heading = [], np.zeros(2), rng.uniform(0, 2 * np.pi)
    size = rng.uniform(0.25, 0.6, size=2)
    parts.append(shapely.box(*(centre - size / 2), *(centre + size / 2)))
    for _ in range(int(rng.integers(1, 3))):
        nxt = rng.uniform(0.25, 0.6, size=2)
        axis = np.array([np.cos(heading), np.sin(heading)])
        gap = rng.uniform(*ranges["gap"])
        far = centre + axis * (np.max(size) / 2 + gap + np.max(nxt) / 2)
        width = rng.uniform(*ranges["passage"]) * radius
        parts.append(shapely.LineString([centre, far]).buffer(width / 2, cap_style="flat"))
        parts.append(shapely.box(*(far - nxt / 2), *(far + nxt / 2)))
        centre, size = far, nxt
        heading += rng.choice([-np.pi / 2, 0.0, np.pi / 2])
    return shapely.union_all(parts)


def _placed(shape: Any) -> tuple[list[list[float]], list[list[list[float]]]] | None:
    """A drawn ``shape`` as a target: simplified, centred on its centroid and rounded to 4 places, as (ring,
    holes); None unless it is one valid polygon that fits the world at any rotation (0.95 from its centre)."""
    import shapely

    shape = shapely.simplify(shape, 1e-4)
    if shape.geom_type != "Polygon":
        return None
    shift = np.array(shape.centroid.coords[0])
    ring = np.array(shape.exterior.coords[:-1]) - shift
    if np.max(np.hypot(*ring.T)) > 0.95:
        return None
    out = ring.round(4).tolist()
    holes = [(np.array(h.coords[:-1]) - shift).round(4).tolist() for h in shape.interiors]
    return (out, holes) if shapely.Polygon(out, holes).is_valid else None


def thin_target(
    rng: np.random.Generator, radius: float, ranges: str = "standard"
) -> tuple[list[list[float]], float] | None:
    """A corridor or rooms-and-passages target for disks of ``radius`` (centred, rounded, fitting the
    world at any rotation; widths and gaps from :data:`THIN_RANGES` ``[ranges]``) and its area, or None
    when the draw is unusable."""
    import shapely

    sizes = THIN_RANGES[ranges]
    shape = _corridor(rng, radius, sizes) if rng.random() < 0.5 else _rooms(rng, radius, sizes)
    placed = _placed(shape)
    if placed is None or placed[1]:
        return None
    return placed[0], float(shapely.Polygon(placed[0]).area)


#: the band widths (in coverage radii, uniform) of :func:`frame_target`'s frames
FRAME_WIDTHS = (2.2, 5.0)


def frame_target(rng: np.random.Generator, radius: float) -> tuple[list[list[float]], list[list[list[float]]]] | None:
    """A band :data:`FRAME_WIDTHS` radii wide along the inside of a random outline (a regular polygon of 3-8
    sides, stretched, or a :func:`_random_star`) 1.0-1.8 across (at least 11r, and the band at most a fifth
    of it wide): closed, with the rest of the outline as its
    hole, or (half the time) cut open by a box across it, a C or an arch; centred, rounded, fitting the world
    at any rotation. Returns (ring, holes), or None when the draw is unusable."""
    import shapely
    import shapely.affinity

    if rng.random() < 0.5:
        sides = int(rng.integers(3, 9))
        ang = rng.uniform(0, 2 * np.pi) + np.arange(sides) * 2 * np.pi / sides
        outline = shapely.affinity.scale(
            shapely.Polygon(np.stack([np.cos(ang), np.sin(ang)], axis=1)), 1.0, rng.uniform(0.6, 1.0)
        )
    else:
        ring = _random_star(rng)
        if ring is None:
            return None
        outline = shapely.Polygon(ring)
    x0, y0, x1, y1 = outline.bounds
    width = rng.uniform(*FRAME_WIDTHS) * radius
    size = rng.uniform(max(1.0, 11 * radius), 1.8)  # a fifth of it is at least 2.2r
    outline = shapely.affinity.scale(outline, *(2 * [size / max(x1 - x0, y1 - y0)]))
    width = min(width, 0.2 * size)
    inner = outline.buffer(-width, join_style="mitre")
    if inner.geom_type != "Polygon" or inner.area < width * width:
        return None
    band = shapely.difference(outline, inner)
    if rng.random() < 0.5:  # cut open: a box twice the band's width across it, from its centre outward
        c = np.array(inner.centroid.coords[0])
        a = rng.uniform(0, 2 * np.pi)
        cut = shapely.LineString([c, c + 2.0 * np.array([np.cos(a), np.sin(a)])]).buffer(width, cap_style="flat")
        band = shapely.difference(band, cut)
    return _placed(band)
