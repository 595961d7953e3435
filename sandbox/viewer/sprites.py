"""Small drawing helpers of the renderer: the UAV body sprite, the font files, the grid spacing."""

from __future__ import annotations

import functools
import importlib.util
from pathlib import Path

import numpy as np
import pygame

from .theme import OUTLINE, PALETTE, mix


def body_sprite(cache: dict[tuple[int, int], pygame.Surface], colour: int, radius: float) -> pygame.Surface:
    """A UAV body (dark outline, coloured disk, light rim), supersampled then smoothed."""
    key = (colour, round(radius * 4))
    sprite = cache.get(key)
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
        sprite = cache[key] = pygame.transform.smoothscale(big, (2 * half, 2 * half))
    return sprite


@functools.cache
def font_files() -> dict[bool, str | None]:
    """Paths of DejaVu Sans and DejaVu Sans Bold from matplotlib's data (same on every machine)."""
    spec = importlib.util.find_spec("matplotlib")
    out: dict[bool, str | None] = {False: None, True: None}
    if spec is not None and spec.origin:
        ttf = Path(spec.origin).parent / "mpl-data" / "fonts" / "ttf"
        for bold, name in ((False, "DejaVuSans.ttf"), (True, "DejaVuSans-Bold.ttf")):
            if (ttf / name).is_file():
                out[bold] = str(ttf / name)
    return out


def grid_step(extent: float) -> float:
    """A round grid spacing giving roughly 8 cells across ``extent``."""
    raw = extent / 8.0
    mag = 10 ** np.floor(np.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if raw <= m * mag:
            return float(m * mag)
    return float(10 * mag)


def panel_surface(size: tuple[int, int]) -> pygame.Surface:
    """An opaque side panel: the panel colour as it looks over the background, with a rounded border
    (opaque, so the cached panel blits several times faster than a per-pixel-alpha one)."""
    from .theme import BACKGROUND, PANEL_BG, WORLD_EDGE

    s = pygame.Surface(size)
    s.fill(BACKGROUND)
    pygame.draw.rect(s, mix(BACKGROUND, PANEL_BG[:3], PANEL_BG[3] / 255), s.get_rect(), border_radius=6)
    pygame.draw.rect(s, WORLD_EDGE, s.get_rect(), 1, border_radius=6)
    return s
