"""What the field shows beyond the swarm: fault zones, failed links, Voronoi cells, and the layer switches.

:func:`studio_state` adds to ``env.state_arrays()`` what the env knows of its
faults (the links that failed this step, the zones of jam and wind faults,
one line per active fault) and :class:`Layers` says which of the field's
layers the :class:`~sandbox.viewer.render.Renderer` paints. The drawing
functions take screen points, so they serve any renderer size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pygame
import shapely

from .theme import FAILED_LINK, JAM, JAM_EDGE, VORONOI, WIND, WIND_EDGE, Color


@dataclass
class Layers:
    """Which layers of the field are drawn (the app's number keys toggle them)."""

    rings: bool = True  #: coverage circles
    comm: bool = False  #: comm range circles
    links: bool = True  #: comm links (and failed links)
    shading: bool = True  #: the covered part of the target
    voronoi: bool = False  #: the Voronoi cells Lloyd uses
    labels: bool = True  #: UAV index labels

    def toggle(self, name: str) -> bool:
        """Flip layer ``name``; returns its new state."""
        setattr(self, name, not getattr(self, name))
        return bool(getattr(self, name))

    def names(self) -> list[str]:
        return [f.name for f in fields(self)]


#: The layer toggles in key order: (key label, attribute, what it draws).
LAYER_KEYS: tuple[tuple[str, str, str], ...] = (
    ("1", "comm", "comm range circles"),
    ("2", "links", "comm links"),
    ("3", "shading", "coverage shading"),
    ("4", "voronoi", "Voronoi cells (Lloyd's partition)"),
    ("5", "labels", "UAV labels"),
    ("6", "rings", "coverage circles"),
)


def fault_zones(faults: Sequence[Any], t: int) -> list[dict[str, Any]]:
    """The polygons of ``jam_zone`` and ``wind`` faults: kind, polygon (K, 2), active at ``t``, wind force."""
    out = []
    for f in faults:
        poly = f.params.get("polygon") if f.kind in ("jam_zone", "wind") else None
        if poly is None:
            continue
        out.append(
            {
                "kind": f.kind,
                "polygon": np.asarray(poly, dtype=float),
                "active": bool(f.active(t)),
                "force": tuple(f.params.get("force", (0.0, 0.0))),
            }
        )
    return out


def studio_state(env: Any) -> dict[str, Any]:
    """``env.state_arrays()`` plus ``failed_links`` ((F, 2) world indices), ``fault_zones``, ``fault_lines``
    (``describe()`` of each fault active now) and ``wind`` (the force of active wind faults without a zone)."""
    st = env.state_arrays()
    effects = getattr(env, "_faults", None)
    faults = tuple(effects.faults) if effects is not None else tuple(env.scenario.faults)
    t = int(env.t)
    st["failed_links"] = np.asarray(getattr(env, "failed_links", np.zeros((0, 2))), dtype=np.int64).reshape(-1, 2)
    st["fault_zones"] = fault_zones(faults, t)
    active = [f for f in faults if f.active(t)]
    st["fault_lines"] = [f.describe() for f in active]
    st["wind"] = [tuple(f.params["force"]) for f in active if f.kind == "wind" and "polygon" not in f.params]
    return st


def draw_zones(surface: pygame.Surface, r: Any, zones: Sequence[dict[str, Any]]) -> None:
    """Jam zones shaded (hatched while active), wind zones outlined with an arrow along the force."""
    for z in zones:
        pts = r.to_screen(z["polygon"])
        jam = z["kind"] == "jam_zone"
        fill, edge = (JAM, JAM_EDGE) if jam else (WIND, WIND_EDGE)
        x0, y0 = np.floor(pts.min(axis=0)).astype(int)
        x1, y1 = np.ceil(pts.max(axis=0)).astype(int)
        w, h = max(1, x1 - x0 + 1), max(1, y1 - y0 + 1)
        layer = pygame.Surface((w, h), pygame.SRCALPHA)
        local = (pts - [x0, y0]).tolist()
        alpha = 95 if z["active"] else 35
        pygame.draw.polygon(layer, (*fill, alpha), local)
        if jam and z["active"]:  # hatching: a jam zone reads as "blocked" even in grey scale
            hatch = pygame.Surface((w, h), pygame.SRCALPHA)
            for k in range(-h, w, 9):
                pygame.draw.line(hatch, (*edge, 120), (k, h), (k + h, 0))
            mask = pygame.Surface((w, h), pygame.SRCALPHA)
            pygame.draw.polygon(mask, (255, 255, 255, 255), local)
            hatch.blit(mask, (0, 0), special_flags=pygame.BLEND_RGBA_MULT)
            layer.blit(hatch, (0, 0))
        surface.blit(layer, (x0, y0))
        pygame.draw.aalines(surface, edge if z["active"] else _dim(edge), True, pts.tolist())
        if not jam:
            draw_arrow(surface, pts.mean(axis=0), z["force"], edge, max(18.0, 0.25 * min(w, h)))


def draw_arrow(
    surface: pygame.Surface, at: Sequence[float], force: Sequence[float], colour: Color, length: float
) -> None:
    """An arrow at ``at`` (screen) pointing along the world vector ``force`` (y up)."""
    fx, fy = float(force[0]), -float(force[1])
    norm = float(np.hypot(fx, fy))
    if norm == 0.0:
        return
    ux, uy = fx / norm, fy / norm
    x0, y0 = at[0] - ux * length / 2, at[1] - uy * length / 2
    x1, y1 = at[0] + ux * length / 2, at[1] + uy * length / 2
    pygame.draw.line(surface, colour, (x0, y0), (x1, y1), 2)
    head = max(5.0, length * 0.3)
    for s in (-1, 1):
        hx = x1 - head * (ux * 0.87 - s * uy * 0.5)
        hy = y1 - head * (uy * 0.87 + s * ux * 0.5)
        pygame.draw.line(surface, colour, (x1, y1), (hx, hy), 2)


def draw_dashed(
    surface: pygame.Surface, colour: Color, a: Sequence[float], b: Sequence[float], dash: float = 6.0, width: int = 1
) -> None:
    """A dashed segment from ``a`` to ``b`` (screen points): dashes and gaps of ``dash`` pixels."""
    ax, ay = float(a[0]), float(a[1])
    dx, dy = float(b[0]) - ax, float(b[1]) - ay
    length = float(np.hypot(dx, dy))
    if length < 1e-9:
        return
    ux, uy = dx / length, dy / length
    s = 0.0
    while s < length:
        e = min(s + dash, length)
        pygame.draw.line(surface, colour, (ax + ux * s, ay + uy * s), (ax + ux * e, ay + uy * e), width)
        s += 2 * dash


def draw_failed_links(
    surface: pygame.Surface, pts: Sequence[Sequence[float]], pairs: np.ndarray, alive: np.ndarray
) -> None:
    """The links that failed this step, dashed, between live UAVs."""
    for a, b in np.asarray(pairs, dtype=np.int64).reshape(-1, 2).tolist():
        if alive[a] and alive[b]:
            draw_dashed(surface, FAILED_LINK, pts[a], pts[b], 5.0, 2)


def voronoi_cells(positions: np.ndarray, target: shapely.Geometry) -> list[np.ndarray]:
    """Exterior rings of the Voronoi cells of ``positions`` clipped to ``target`` (what Lloyd's step moves to the
    centroids of)."""
    pts = np.asarray(positions, dtype=float).reshape(-1, 2)
    if len(pts) < 2 or target.is_empty:
        return []
    xmin, ymin, xmax, ymax = target.bounds
    pad = 2.0 * max(xmax - xmin, ymax - ymin, 1e-6)
    extent = shapely.box(xmin - pad, ymin - pad, xmax + pad, ymax + pad)
    cells = shapely.get_parts(shapely.voronoi_polygons(shapely.multipoints(pts), extend_to=extent))
    rings = []
    for cell in shapely.intersection(cells, target):
        for part in shapely.get_parts(cell):
            if part.geom_type == "Polygon" and not part.is_empty:
                rings.append(np.asarray(part.exterior.coords)[:-1])
    return rings


def draw_voronoi(surface: pygame.Surface, r: Any, rings: Sequence[np.ndarray]) -> None:
    for ring in rings:
        if len(ring) >= 2:
            pygame.draw.aalines(surface, VORONOI, True, r.to_screen(ring).tolist())


def _dim(c: Color) -> Color:
    return (c[0] // 2, c[1] // 2, c[2] // 2)
