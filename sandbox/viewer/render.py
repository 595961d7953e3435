"""Draw any env state onto any pygame Surface, on-screen or off.

The camera is fixed on the scenario's bounds (no auto-zoom), so a still
target stays still in a lesson GIF; only the window size changes the scale.
Layers, back to front: a cached static layer (background, grid, world
bounds, the target with its holes), the covered part of the target shaded
in component colours, coverage circles, comm links, wrecks, UAV bodies and
a HUD band with the swarm's figures.

The shading is done in pixels: the coverage disks are painted onto a layer
the size of the target's bounding box, and a cached mask of the target
(holes cut out) zeroes everything outside it, so the shaded region is the
union of the disks clipped to the target at the frame's resolution.

pygame is imported here only; the simulation modules never import it.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402
import shapely  # noqa: E402

from ..core import graph  # noqa: E402
from .hud import draw_footer, draw_hud, layout  # noqa: E402
from .overlays import Layers, draw_failed_links, draw_voronoi, draw_zones, studio_state, voronoi_cells  # noqa: E402
from .sprites import body_sprite, font_files, grid_step  # noqa: E402
from .theme import (  # noqa: E402
    BACKGROUND,
    COMM_RANGE,
    GRID,
    HOLE,
    HOLE_EDGE,
    LABEL,
    LINKS,
    PALETTE,
    RINGS,
    SHADES,
    TARGET,
    TARGET_EDGE,
    TEXT,
    TEXT_DIM,
    WORLD,
    WORLD_EDGE,
    WRECK,
    WRECK_DISK,
    Color,
)

#: Above this many comm links they are drawn without anti-aliasing (speed).
AA_LINK_LIMIT = 400


def surface_to_array(surface: pygame.Surface) -> np.ndarray:
    """An ``(H, W, 3)`` uint8 copy of a Surface's pixels."""
    w, h = surface.get_size()
    data = pygame.image.tobytes(surface, "RGB")
    return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3).copy()


class Renderer:
    """Draws env states with a fixed camera on ``bounds``.

    ``window=True`` opens (or reuses) the pygame display for
    :meth:`render_env`; otherwise everything stays off-screen and only
    ``pygame.font`` is initialised.
    """

    def __init__(
        self,
        bounds: Sequence[float],
        size: tuple[int, int] = (480, 480),
        window: bool = False,
        title: str = "DDMDAC sandbox",
    ) -> None:
        self.bounds = tuple(float(b) for b in bounds)
        self.window = window
        self.title = title
        if not pygame.font.get_init():
            pygame.font.init()
        self._fonts: dict[tuple[int, bool], pygame.font.Font] = {}
        self._text_cache: dict[tuple[str, int, Color, bool], pygame.Surface] = {}
        self._static: pygame.Surface | None = None
        self._static_key: Any = None
        self._mask: pygame.Surface | None = None
        self._mask_rect = pygame.Rect(0, 0, 0, 0)
        self._cov: pygame.Surface | None = None
        self._sprites: dict[tuple[int, int], pygame.Surface] = {}
        self.hud: Any = None
        self.screen: pygame.Surface | None = None
        self.size = (0, 0)
        #: Pixels kept free right of and under the field (the app's side panels and timeline).
        self.insets = (0, 0)
        self.layers = Layers()
        self._voronoi: tuple[Any, list[np.ndarray]] = (None, [])
        self.resize(size)

    # -- camera -------------------------------------------------------------
    def resize(self, size: tuple[int, int]) -> None:
        """Fit the world into a new frame size (keeps the aspect ratio)."""
        w, h = max(64, int(size[0])), max(64, int(size[1]))
        if (w, h) == self.size and self.hud is not None:
            return
        self.size = (w, h)
        self.hud = layout(self, (w, h))
        xmin, ymin, xmax, ymax = self.bounds
        pad = max(6, int(min(w, h) * 0.02))
        right, under = self.insets
        top, bottom = self.hud.top, self.hud.bottom + under
        avail_w, avail_h = max(w - right - 2 * pad, 1), h - top - bottom - 2 * pad
        self.scale = max(1e-6, min(avail_w / (xmax - xmin), max(avail_h, 1) / (ymax - ymin)))
        self.origin = (
            (w - right - (xmax - xmin) * self.scale) / 2.0,
            top + (h - top - bottom - (ymax - ymin) * self.scale) / 2.0,
        )
        #: Where the field may go: between the HUD band and the insets.
        self.field_area = pygame.Rect(0, top, w - right, h - top - bottom)
        (x0, y1), (x1, y0) = self.to_screen(np.array([[xmin, ymin], [xmax, ymax]]))
        #: The world's bounds on screen: the HUD and footer never draw inside it.
        self.field_rect = pygame.Rect(round(x0), round(y0), round(x1 - x0), round(y1 - y0))
        self._static_key = None
        if self.window and (self.screen is None or self.screen.get_size() != (w, h)):
            self._open_window()
        self.surface = self.screen if self.screen is not None else pygame.Surface((w, h))

    def set_insets(self, right: int, under: int) -> None:
        """Keep ``right`` pixels free beside the field and ``under`` pixels under it (the camera refits)."""
        insets = (max(0, int(right)), max(0, int(under)))
        if insets != self.insets:
            self.insets = insets
            self.hud = None
            self.resize(self.size)

    def set_bounds(self, bounds: Sequence[float]) -> None:
        """Point the camera at new world bounds (another scenario)."""
        self.bounds = tuple(float(b) for b in bounds)
        self.hud = None
        self.resize(self.size)

    def _open_window(self) -> None:
        if not pygame.display.get_init():
            pygame.display.init()
        self.screen = pygame.display.set_mode(self.size, pygame.RESIZABLE)
        pygame.display.set_caption(self.title)

    def to_screen(self, pts: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` points to pixel coordinates (float)."""
        pts = np.asarray(pts, dtype=float)
        xmin, _, _, ymax = self.bounds
        out = np.empty_like(pts)
        out[..., 0] = self.origin[0] + (pts[..., 0] - xmin) * self.scale
        out[..., 1] = self.origin[1] + (ymax - pts[..., 1]) * self.scale
        return out

    def to_world(self, px: Sequence[float]) -> tuple[float, float]:
        """Pixel coordinates to a world point."""
        xmin, _, _, ymax = self.bounds
        return (xmin + (px[0] - self.origin[0]) / self.scale, ymax - (px[1] - self.origin[1]) / self.scale)

    # -- text -----------------------------------------------------------------
    def font(self, size: int, bold: bool = False) -> pygame.font.Font:
        """DejaVu Sans (shipped with matplotlib) at ``size`` px, else pygame's default font."""
        key = (size, bold)
        f = self._fonts.get(key)
        if f is None:
            path = font_files()[bold]
            f = self._fonts[key] = pygame.font.Font(path, size) if path else pygame.font.Font(None, int(size * 1.3))
        return f

    def text(self, s: str, size: int, color: Color = TEXT, bold: bool = False) -> pygame.Surface:
        """A cached anti-aliased rendering of ``s``."""
        key = (s, size, color, bold)
        surf = self._text_cache.get(key)
        if surf is None:
            if len(self._text_cache) > 512:
                self._text_cache.clear()
            surf = self._text_cache[key] = self.font(size, bold).render(s, True, color)
        return surf

    # -- static layer ---------------------------------------------------------
    def _rings(self, target: shapely.Geometry) -> list[tuple[np.ndarray, list[np.ndarray]]]:
        out = []
        for poly in shapely.get_parts(target):
            if poly.is_empty or poly.geom_type != "Polygon":
                continue
            ext = self.to_screen(np.asarray(poly.exterior.coords)[:-1])
            holes = [self.to_screen(np.asarray(r.coords)[:-1]) for r in poly.interiors]
            out.append((ext, holes))
        return out

    def _build_static(self, target: shapely.Geometry) -> None:
        w, h = self.size
        s = pygame.Surface((w, h))
        s.fill(BACKGROUND)
        xmin, ymin, xmax, ymax = self.bounds
        (x0, y1), (x1, y0) = self.to_screen(np.array([[xmin, ymin], [xmax, ymax]]))
        world_rect = self.field_rect
        s.fill(WORLD, world_rect)
        step = grid_step(max(xmax - xmin, ymax - ymin))
        for gx in np.arange(np.ceil(xmin / step) * step, xmax + 1e-9, step):
            px = self.to_screen(np.array([gx, ymin]))[0]
            pygame.draw.line(s, GRID, (px, y0), (px, y1))
        for gy in np.arange(np.ceil(ymin / step) * step, ymax + 1e-9, step):
            py = self.to_screen(np.array([xmin, gy]))[1]
            pygame.draw.line(s, GRID, (x0, py), (x1, py))
        pygame.draw.rect(s, WORLD_EDGE, world_rect, 1)
        rings = self._rings(target)
        for ext, holes in rings:
            pygame.draw.polygon(s, TARGET, ext.tolist())
            for hole in holes:
                pygame.draw.polygon(s, HOLE, hole.tolist())
        # mask of the target (holes cut out) over its bounding box, for the shading
        bx0, by0, bx1, by1 = target.bounds if not target.is_empty else (0, 0, 0, 0)
        (px0, py1), (px1, py0) = self.to_screen(np.array([[bx0, by0], [bx1, by1]]))
        rect = pygame.Rect(int(np.floor(px0)) - 1, int(np.floor(py0)) - 1, 0, 0)
        rect.width = int(np.ceil(px1)) + 2 - rect.x
        rect.height = int(np.ceil(py1)) + 2 - rect.y
        rect = rect.clip(pygame.Rect(0, 0, w, h))
        mask = pygame.Surface(rect.size, pygame.SRCALPHA)
        mask.fill((255, 255, 255, 0))
        off = np.array([rect.x, rect.y])
        for ext, holes in rings:
            pygame.draw.polygon(mask, (255, 255, 255, 255), (ext - off).tolist())
            for hole in holes:
                pygame.draw.polygon(mask, (255, 255, 255, 0), (hole - off).tolist())
        self._static = s
        self._mask = mask
        self._mask_rect = rect
        self._cov = pygame.Surface(rect.size, pygame.SRCALPHA)
        self._rings_px = rings

    def _ensure_static(self, target: shapely.Geometry) -> None:
        key = (self.size, shapely.to_wkb(target))
        if key != self._static_key:
            self._build_static(target)
            self._static_key = key

    # -- drawing --------------------------------------------------------------
    def draw(
        self,
        surface: pygame.Surface,
        state: dict[str, Any],
        *,
        positions: np.ndarray | None = None,
        policy: str | None = None,
        fps: float | None = None,
        title: str | None = None,
    ) -> None:
        """Draw ``state`` (from ``env.state_arrays()``, or :func:`~sandbox.viewer.overlays.studio_state`'s
        fuller dict with the faults) onto ``surface``, the layers :attr:`layers` selects.

        ``surface`` must have this renderer's size. ``positions`` overrides
        the state's positions (the app passes interpolated ones).
        """
        lay = self.layers
        target = state["target"]
        self._ensure_static(target)
        assert self._static is not None and self._mask is not None and self._cov is not None
        surface.blit(self._static, (0, 0))
        pos = np.asarray(state["positions"] if positions is None else positions, dtype=float)
        alive = np.asarray(state["alive"], dtype=bool)
        live = np.asarray(state["live_index"], dtype=np.int64)
        labels = np.asarray(state["labels"], dtype=np.int64)
        n_total = len(pos)
        colour_of = self._component_colours(labels, state.get("component_areas"))
        comp = np.full(n_total, -1, dtype=np.int64)
        if len(live):
            comp[live] = colour_of[labels]
        px = self.to_screen(pos) if n_total else np.zeros((0, 2))
        s = self.scale
        r_cov = state["coverage_radius"] * s
        r_body = max(3.5, state["body_radius"] * s)

        # covered part of the target: disks painted in component colours, clipped by the mask
        live_idx = live
        ncol = len(PALETTE)
        col = comp % ncol
        order = live_idx[np.argsort(-comp[live_idx], kind="stable")]  # largest component painted last
        cov, rect = self._cov, self._mask_rect
        if lay.shading:
            cov.fill((0, 0, 0, 0))
            local = (px - np.array([rect.x, rect.y], dtype=float)).tolist()
            for i in order.tolist():
                pygame.draw.circle(cov, SHADES[col[i]], local[i], r_cov)
            cov.blit(self._mask, (0, 0), special_flags=pygame.BLEND_RGBA_MULT)
            surface.blit(cov, rect.topleft)
        if state.get("fault_zones"):
            draw_zones(surface, self, state["fault_zones"])
        if lay.voronoi:
            draw_voronoi(surface, self, self._voronoi_rings(state, pos, comp))
        for ext, holes in self._rings_px:
            pygame.draw.aalines(surface, TARGET_EDGE, True, ext.tolist())
            for hole in holes:
                pygame.draw.aalines(surface, HOLE_EDGE, True, hole.tolist())

        pts = px.tolist()
        if lay.rings:  # coverage circles
            for i in live_idx.tolist():
                pygame.draw.aacircle(surface, RINGS[col[i]], pts[i], r_cov, 1)
        if lay.comm:  # comm range circles
            r_comm = state["comm_range"] * s
            for i in live_idx.tolist():
                pygame.draw.circle(surface, COMM_RANGE, pts[i], r_comm, 1)

        # comm links: anti-aliased unless the graph is dense (then plain lines, ~7x cheaper)
        edges = np.asarray(state["edges"], dtype=np.int64).reshape(-1, 2) if lay.links else np.zeros((0, 2), int)
        if lay.links and len(state.get("failed_links", ())):
            draw_failed_links(surface, pts, state["failed_links"], alive)
        if len(edges) <= AA_LINK_LIMIT:
            lw = 2 if s >= 300 else 1
            for a, b in edges.tolist():
                pygame.draw.aaline(surface, LINKS[col[a]], pts[a], pts[b], lw)
        else:
            for a, b in edges.tolist():
                pygame.draw.line(surface, LINKS[col[a]], pts[a], pts[b])

        # wrecks
        arm = r_body * 1.1
        for i in np.flatnonzero(~alive).tolist():
            x, y = pts[i]
            pygame.draw.aacircle(surface, WRECK_DISK, (x, y), arm * 1.25)
            pygame.draw.aaline(surface, WRECK, (x - arm, y - arm), (x + arm, y + arm), 2)
            pygame.draw.aaline(surface, WRECK, (x - arm, y + arm), (x + arm, y - arm), 2)

        # bodies: cached anti-aliased sprites
        grabbed = state.get("grabbed")
        for i in live_idx.tolist():
            sprite = body_sprite(self._sprites, int(col[i]), r_body)
            h = sprite.get_width() / 2.0
            surface.blit(sprite, (round(pts[i][0] - h), round(pts[i][1] - h)))
            if grabbed == i:
                pygame.draw.aacircle(surface, (255, 255, 255), pts[i], r_body + 5, 2)

        if lay.labels and n_total <= 40 and r_body >= 4:  # index labels while they stay legible
            fs = max(10, int(r_body * 2.0))
            for i in range(n_total):
                lab = self.text(str(i), fs, TEXT_DIM if not alive[i] else LABEL)
                surface.blit(lab, (px[i][0] + r_body + 2, px[i][1] - r_body - lab.get_height() + 4))

        draw_hud(self, surface, state["metrics"], n_total, policy, fps)
        draw_footer(self, surface, title, faults=state.get("fault_lines", ()))

    def _voronoi_rings(self, state: dict[str, Any], pos: np.ndarray, comp: np.ndarray) -> list[np.ndarray]:
        """Voronoi cells of the main component (colour rank 0), cached per step and target."""
        main = np.flatnonzero(comp == 0)
        key = (int(state["metrics"].get("step", 0)), tuple(main.tolist()), shapely.to_wkb(state["target"]))
        if self._voronoi[0] != key:
            self._voronoi = (key, voronoi_cells(np.asarray(state["positions"])[main], state["target"]))
        return self._voronoi[1]

    def _component_colours(self, labels: np.ndarray, areas: Any) -> np.ndarray:
        """Colour rank per component label: 0 for the largest (by size, then area)."""
        if not len(labels):
            return np.zeros(0, dtype=np.int64)
        count = int(labels.max()) + 1
        return graph.component_rank(labels, count, areas if areas is not None and len(areas) == count else None)

    # -- env entry points -------------------------------------------------------
    def render_env(self, env: Any) -> np.ndarray:
        """Draw ``env``'s current state; returns it as an ``(H, W, 3)`` uint8 array.

        With ``window=True`` the frame is also shown on the display.
        """
        self.draw(self.surface, studio_state(env), title=env.scenario.name)
        if self.window and self.screen is not None:
            pygame.display.flip()
            pygame.event.pump()
        return surface_to_array(self.surface)

    def close(self) -> None:
        """Close the window if this renderer opened one."""
        if self.window and pygame.display.get_init():
            pygame.display.quit()
        self.screen = None


def headless() -> None:
    """Select SDL's dummy video and audio drivers (before pygame opens anything)."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
