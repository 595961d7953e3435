"""Where an episode puts the target and the UAVs: fixed, given, or drawn from the env's generator."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
import shapely.affinity

from .inputs import check_point
from .scenario import Scenario


def place_target(
    s: Scenario, base: shapely.Geometry, rng: np.random.Generator, options: dict[str, Any]
) -> tuple[float, np.ndarray]:
    """(rotation in degrees, (dx, dy) offset) of this episode's target.

    ``options`` may give ``target_angle`` and ``target_offset``; otherwise the
    scenario's ``rotation``/``placement`` say whether they are drawn. A given
    offset must keep the (rotated) target inside the world bounds.
    """
    angle = options.get("target_angle")
    if angle is not None:
        try:
            angle = float(angle)
        except (TypeError, ValueError):
            raise ValueError(f"options['target_angle'] must be a number of degrees, got {angle!r}") from None
        if not np.isfinite(angle):
            raise ValueError(f"options['target_angle'] must be finite, got {angle!r}")
    elif s.rotation == "random":
        angle = float(rng.uniform(0.0, 360.0))
    angle = angle or 0.0
    bx0, by0, bx1, by1 = rotated(base, angle).bounds
    xmin, ymin, xmax, ymax = s.bounds
    given = options.get("target_offset")
    if given is not None:
        dx, dy = check_point("options['target_offset']", given)
        tol = 1e-9 * max(xmax - xmin, ymax - ymin)
        if bx0 + dx < xmin - tol or by0 + dy < ymin - tol or bx1 + dx > xmax + tol or by1 + dy > ymax + tol:
            raise ValueError(
                f"options['target_offset'] {(dx, dy)} moves the target outside the world bounds {s.bounds}"
            )
        return angle, np.array([dx, dy])
    if s.placement == "random":
        return angle, np.array(
            [rng.uniform(xmin - bx0, max(xmax - bx1, xmin - bx0)), rng.uniform(ymin - by0, max(ymax - by1, ymin - by0))]
        )
    return angle, np.zeros(2)


def rotated(poly: shapely.Geometry, angle: float) -> shapely.Geometry:
    """``poly`` turned by ``angle`` degrees about its centroid."""
    return shapely.affinity.rotate(poly, angle, origin="centroid") if angle else poly


def random_spawn(s: Scenario, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` positions inside the walls, drawn until no two bodies overlap (100 tries, then as drawn)."""
    xmin, ymin, xmax, ymax = s.bounds
    r = s.body_radius
    lo, hi = np.array([xmin + r, ymin + r]), np.array([xmax - r, ymax - r])
    pts = np.zeros((0, 2))
    for _ in range(100):  # rejection sampling for non-overlapping bodies
        pts = np.concatenate([pts, rng.uniform(lo, hi, size=(n, 2))])
        kept = np.empty((n, 2))
        keep: list[int] = []
        for i in range(len(pts)):
            m = len(keep)
            if m == 0 or bool(np.all(np.hypot(*(pts[i] - kept[:m]).T) >= 2.2 * r)):
                kept[m] = pts[i]
                keep.append(i)
            if len(keep) == n:
                break
        pts = pts[keep]
        if len(pts) == n:
            break
    if len(pts) < n:  # too crowded to separate: the physics pushes them apart
        pts = np.concatenate([pts, rng.uniform(lo, hi, size=(n - len(pts), 2))])
    return pts
