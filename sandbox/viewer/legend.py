"""The legend panel: one swatch per thing the field draws, drawn with the renderer's own colours.

It also lists the layer keys with each layer's state, so the legend
doubles as the layer panel. The surface is cached per size and layer state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pygame

from .overlays import LAYER_KEYS, draw_dashed
from .sprites import body_sprite, panel_surface
from .theme import (
    COMM_RANGE,
    FAILED_LINK,
    HOLE,
    HOLE_EDGE,
    JAM,
    JAM_EDGE,
    LINKS,
    PALETTE,
    RINGS,
    SHADES,
    TARGET,
    TARGET_EDGE,
    TEXT,
    TEXT_DIM,
    VORONOI,
    WRECK,
    WRECK_DISK,
)

Swatch = Callable[[pygame.Surface, pygame.Rect], None]


def _disk(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.circle(s, SHADES[0], b.center, b.height // 2)
    pygame.draw.circle(s, RINGS[0], b.center, b.height // 2, 1)


def _link(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.line(s, LINKS[0], b.midleft, b.midright, 2)


def _failed(s: pygame.Surface, b: pygame.Rect) -> None:
    draw_dashed(s, FAILED_LINK, b.midleft, b.midright, 4.0, 2)


def _comm(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.circle(s, COMM_RANGE, b.center, b.height // 2, 1)


def _components(s: pygame.Surface, b: pygame.Rect) -> None:
    cache: dict = {}
    for k in range(4):
        sprite = body_sprite(cache, k, b.height / 3)
        s.blit(sprite, sprite.get_rect(center=(b.x + b.height // 2 + k * (b.width // 4), b.centery)))


def _wreck(s: pygame.Surface, b: pygame.Rect) -> None:
    c, a = b.center, b.height // 3
    pygame.draw.circle(s, WRECK_DISK, c, a + 2)
    pygame.draw.line(s, WRECK, (c[0] - a, c[1] - a), (c[0] + a, c[1] + a), 2)
    pygame.draw.line(s, WRECK, (c[0] - a, c[1] + a), (c[0] + a, c[1] - a), 2)


def _target(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.rect(s, TARGET, b)
    pygame.draw.rect(s, TARGET_EDGE, b, 1)


def _hole(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.rect(s, TARGET, b)
    inner = b.inflate(-b.width // 2, -b.height // 3)
    pygame.draw.rect(s, HOLE, inner)
    pygame.draw.rect(s, HOLE_EDGE, inner, 1)


def _jam(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.rect(s, JAM, b)
    pygame.draw.rect(s, JAM_EDGE, b, 1)


def _voronoi(s: pygame.Surface, b: pygame.Rect) -> None:
    pygame.draw.rect(s, VORONOI, b, 1)
    pygame.draw.line(s, VORONOI, b.midtop, b.midbottom)


ITEMS: tuple[tuple[Swatch, str], ...] = (
    (_disk, "coverage disk"),
    (_link, "comm link"),
    (_failed, "failed link"),
    (_comm, "comm range"),
    (_components, "components"),
    (_wreck, "wreck"),
    (_target, "target"),
    (_hole, "hole"),
    (_jam, "jam zone"),
    (_voronoi, "Voronoi cell"),
)
#: Layer names as the legend shows them (short: two columns of them share the panel's width).
SHORT = {"comm": "comm", "links": "links", "shading": "shading", "voronoi": "Voronoi", "labels": "labels",
         "rings": "disks"}  # fmt: skip


def _rows(n: int) -> int:
    return -(-n // 2)


class LegendPanel:
    """Two columns of swatches, then the layer keys with their state; cached per size and layer state."""

    def __init__(self) -> None:
        self._surf: pygame.Surface | None = None
        self._key: Any = None

    @staticmethod
    def height(r: Any, font: int, layers: bool = True) -> int:
        """The panel's height, with or without its layer section."""
        line = r.font(font).get_linesize() + 2
        rows = _rows(len(ITEMS)) + 1 + ((_rows(len(LAYER_KEYS)) + 1) if layers else 0)
        return 2 * max(6, font // 2) + rows * line

    def draw(self, r: Any, surface: pygame.Surface, rect: pygame.Rect, layers: Any, font: int) -> None:
        key = (rect.size, font, tuple(getattr(layers, a) for _, a, _ in LAYER_KEYS))
        if key != self._key or self._surf is None:
            self._key, self._surf = key, self._render(r, rect.size, layers, font)
        surface.blit(self._surf, rect.topleft)

    def _render(self, r: Any, size: tuple[int, int], layers: Any, font: int) -> pygame.Surface:
        s = panel_surface(size)
        pad = max(6, font // 2)
        line = r.font(font).get_linesize() + 2
        sw = int(1.4 * line)
        col_w = (size[0] - 2 * pad) // 2
        y = pad
        s.blit(r.text("legend", font, TEXT, bold=True), (pad, y))
        y += line
        for k, (swatch, label) in enumerate(ITEMS):
            x, yy = pad + (k % 2) * col_w, y + (k // 2) * line
            swatch(s, pygame.Rect(x, yy + 3, sw, line - 6))
            s.blit(r.text(label, font - 1, TEXT), (x + sw + 5, yy + 1))
        y += _rows(len(ITEMS)) * line
        if y + line * (1 + _rows(len(LAYER_KEYS))) > size[1]:  # no room: the layers are in the help too
            return s
        s.blit(r.text("layers (keys)", font, TEXT, bold=True), (pad, y))
        y += line
        for k, (key, attr, _) in enumerate(LAYER_KEYS):
            on = getattr(layers, attr)
            x, yy = pad + (k % 2) * col_w, y + (k // 2) * line
            s.blit(r.text(key, font, PALETTE[0], bold=True), (x, yy))
            s.blit(r.text(SHORT.get(attr, attr), font, TEXT if on else TEXT_DIM), (x + sw // 2 + 4, yy))
            state = r.text("on" if on else "off", font, PALETTE[3] if on else TEXT_DIM)
            s.blit(state, (x + col_w - pad - state.get_width(), yy))
        return s
