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

import functools
import importlib.util
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
import pygame  # noqa: E402
import shapely  # noqa: E402

from ..core import graph  # noqa: E402
from .hud import draw_footer, draw_hud, layout  # noqa: E402
from .theme import (  # noqa: E402
    BACKGROUND,
    GRID,
    HOLE,
    HOLE_EDGE,
    LABEL,
    LINKS,
    OUTLINE,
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
    mix,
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
        self.screen: pygame.Surface | None = None
        self.size = (0, 0)
        self.resize(size)

    # -- camera -------------------------------------------------------------
    def resize(self, size: tuple[int, int]) -> None:
        """Fit the world into a new frame size (keeps the aspect ratio)."""
        w, h = max(64, int(size[0])), max(64, int(size[1]))
        if (w, h) == self.size:
            return
        self.size = (w, h)
        self.hud = layout(self, (w, h))
        xmin, ymin, xmax, ymax = self.bounds
        pad = max(6, int(min(w, h) * 0.02))
        top, bottom = self.hud.top, self.hud.bottom
        avail_w, avail_h = w - 2 * pad, h - top - bottom - 2 * pad
        self.scale = max(1e-6, min(avail_w / (xmax - xmin), max(avail_h, 1) / (ymax - ymin)))
        self.origin = (
            (w - (xmax - xmin) * self.scale) / 2.0,
            top + (h - top - bottom - (ymax - ymin) * self.scale) / 2.0,
        )
        (x0, y1), (x1, y0) = self.to_screen(np.array([[xmin, ymin], [xmax, ymax]]))
        #: The world's bounds on screen: the HUD and footer never draw inside it.
        self.field_rect = pygame.Rect(round(x0), round(y0), round(x1 - x0), round(y1 - y0))
        self._static_key = None
        if self.window:
            self._open_window()
        self.surface = self.screen if self.screen is not None else pygame.Surface((w, h))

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
            path = _font_files()[bold]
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
        step = _grid_step(max(xmax - xmin, ymax - ymin))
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
        """Draw ``state`` (from ``env.state_arrays()``) onto ``surface``.

        ``surface`` must have this renderer's size. ``positions`` overrides
        the state's positions (the app passes interpolated ones).
        """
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
        cov.fill((0, 0, 0, 0))
        local = (px - np.array([rect.x, rect.y], dtype=float)).tolist()
        for i in order.tolist():
            pygame.draw.circle(cov, SHADES[col[i]], local[i], r_cov)
        cov.blit(self._mask, (0, 0), special_flags=pygame.BLEND_RGBA_MULT)
        surface.blit(cov, rect.topleft)
        for ext, holes in self._rings_px:
            pygame.draw.aalines(surface, TARGET_EDGE, True, ext.tolist())
            for hole in holes:
                pygame.draw.aalines(surface, HOLE_EDGE, True, hole.tolist())

        pts = px.tolist()
        # coverage circles
        for i in live_idx.tolist():
            pygame.draw.aacircle(surface, RINGS[col[i]], pts[i], r_cov, 1)

        # comm links: anti-aliased unless the graph is dense (then plain lines, ~7x cheaper)
        edges = np.asarray(state["edges"], dtype=np.int64).reshape(-1, 2)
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
            sprite = self._body_sprite(int(col[i]), r_body)
            h = sprite.get_width() / 2.0
            surface.blit(sprite, (round(pts[i][0] - h), round(pts[i][1] - h)))
            if grabbed == i:
                pygame.draw.aacircle(surface, (255, 255, 255), pts[i], r_body + 5, 2)

        if n_total <= 40 and r_body >= 4:  # index labels while they stay legible
            fs = max(10, int(r_body * 2.0))
            for i in range(n_total):
                lab = self.text(str(i), fs, TEXT_DIM if not alive[i] else LABEL)
                surface.blit(lab, (px[i][0] + r_body + 2, px[i][1] - r_body - lab.get_height() + 4))

        draw_hud(self, surface, state["metrics"], n_total, policy, fps)
        draw_footer(self, surface, title)

    def _body_sprite(self, colour: int, radius: float) -> pygame.Surface:
        """A UAV body (dark outline, coloured disk, light rim), supersampled then smoothed."""
        key = (colour, round(radius * 4))
        sprite = self._sprites.get(key)
        if sprite is None:
            k = 4
            rr = radius + 1.5
            half = int(np.ceil(rr)) + 1
            big = pygame.Surface((2 * half * k, 2 * half * k), pygame.SRCALPHA)
            big.fill((*OUTLINE, 0))
            c = (half * k, half * k)
            base = PALETTE[colour]
            pygame.draw.circle(big, (*OUTLINE, 255), c, rr * k)
            pygame.draw.circle(big, (*mix(base, (255, 255, 255), 0.55), 255), c, radius * k)
            pygame.draw.circle(big, (*base, 255), c, (radius - 1.0) * k)
            sprite = self._sprites[key] = pygame.transform.smoothscale(big, (2 * half, 2 * half))
        return sprite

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
        self.draw(self.surface, env.state_arrays(), title=env.scenario.name)
        if self.window and self.screen is not None:
            pygame.display.flip()
            pygame.event.pump()
        return surface_to_array(self.surface)

    def close(self) -> None:
        """Close the window if this renderer opened one."""
        if self.window and pygame.display.get_init():
            pygame.display.quit()
        self.screen = None


@functools.cache
def _font_files() -> dict[bool, str | None]:
    """Paths of DejaVu Sans and DejaVu Sans Bold from matplotlib's data (same on every machine)."""
    spec = importlib.util.find_spec("matplotlib")
    out: dict[bool, str | None] = {False: None, True: None}
    if spec is not None and spec.origin:
        ttf = Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf"
        for bold, name in ((False, "DejaVuSans.ttf"), (True, "DejaVuSans-Bold.ttf")):
            if (ttf / name).is_file():
                out[bold] = str(ttf / name)
    return out


def _grid_step(extent: float) -> float:
    """A round grid spacing giving roughly 8 cells across ``extent``."""
    raw = extent / 8.0
    mag = 10 ** np.floor(np.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if raw <= m * mag:
            return float(m * mag)
    return float(10 * mag)


def headless() -> None:
    """Select SDL's dummy video and audio drivers (before pygame opens anything)."""
    os.environ["SDL_VIDEODRIVER"] = "dummy"
    os.environ["SDL_AUDIODRIVER"] = "dummy"
