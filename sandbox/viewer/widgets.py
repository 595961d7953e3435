"""Small hand-drawn buttons for the classroom control bar.

A bar is laid out once per size and set of labels (:meth:`ButtonBar.layout`),
then each frame only blits cached text, so it costs a few blits per frame;
clicks are hit-tested against the rectangles it last drew. A label that
does not fit makes the whole bar shrink its font, then drop its last groups.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import pygame

from .hud import MIN_FONT
from .theme import BAR_BG, HUD_BG, PALETTE, TEXT, TEXT_DIM, WORLD_EDGE


@dataclass
class Button:
    """One button: its label, what a click does, and whether it shows as switched on."""

    label: str
    action: Callable[[], None]
    active: bool = False
    name: str = ""  #: a stable id (tests and the help table use it); the label may change
    rect: pygame.Rect = field(default_factory=lambda: pygame.Rect(0, 0, 0, 0))


@dataclass
class Readout:
    """Text between buttons (a value such as ``comm 0.50``); not clickable."""

    label: str
    name: str = ""
    rect: pygame.Rect = field(default_factory=lambda: pygame.Rect(0, 0, 0, 0))


Item = Button | Readout


class ButtonBar:
    """Groups of buttons and readouts in one row; groups are separated by a gap."""

    def __init__(self) -> None:
        self.groups: list[list[Item]] = []
        self.rect = pygame.Rect(0, 0, 0, 0)
        self.font_size = 12
        self.shown = 0  #: how many groups fitted at the last layout

    def layout(self, r: Any, rect: pygame.Rect, groups: Sequence[Sequence[Item]], size: int) -> None:
        """Place ``groups`` left to right in ``rect``, in the largest font from ``size`` down that fits."""
        self.groups = [list(g) for g in groups]
        self.rect = pygame.Rect(rect)
        for keep in range(len(self.groups), 0, -1):
            for fs in range(size, MIN_FONT - 1, -1):
                if self._width(r, fs, keep) <= rect.width:
                    self._place(r, fs, keep)
                    return
        self._place(r, MIN_FONT, 0)

    def _metrics(self, r: Any, fs: int) -> tuple[int, int]:
        return max(4, fs // 2), max(6, fs)  # padding inside a button, gap between groups

    def _width(self, r: Any, fs: int, keep: int) -> int:
        inner, gap = self._metrics(r, fs)
        total = 0
        for g in self.groups[:keep]:
            total += sum(r.font(fs).size(it.label)[0] + 2 * inner + 2 for it in g) + gap
        return total

    def _place(self, r: Any, fs: int, keep: int) -> None:
        self.font_size, self.shown = fs, keep
        inner, gap = self._metrics(r, fs)
        h = min(self.rect.height, r.font(fs).get_linesize() + 6)
        y = self.rect.y + (self.rect.height - h) // 2
        x = self.rect.x
        for k, g in enumerate(self.groups):
            for it in g:
                if k >= keep:
                    it.rect = pygame.Rect(0, 0, 0, 0)
                    continue
                w = r.font(fs).size(it.label)[0] + 2 * inner
                it.rect = pygame.Rect(x, y, w, h)
                x += w + 2
            x += gap

    def items(self) -> list[Item]:
        return [it for g in self.groups for it in g]

    def find(self, name: str) -> Item | None:
        return next((it for it in self.items() if it.name == name), None)

    def click(self, pos: Sequence[float]) -> bool:
        """Run the button under ``pos``; True if the click landed on the bar (a button or not)."""
        for it in self.items():
            if isinstance(it, Button) and it.rect.width and it.rect.collidepoint(pos):
                it.action()
                return True
        return bool(self.rect.collidepoint(pos))

    def draw(self, r: Any, surface: pygame.Surface) -> None:
        surface.fill(HUD_BG, self.rect)
        for it in self.items():
            if not it.rect.width:
                continue
            if isinstance(it, Button):
                bg = PALETTE[0] if it.active else BAR_BG
                pygame.draw.rect(surface, bg, it.rect, border_radius=4)
                pygame.draw.rect(surface, WORLD_EDGE, it.rect, 1, border_radius=4)
                colour = HUD_BG if it.active else TEXT
            else:
                colour = TEXT_DIM
            t = r.text(it.label, self.font_size, colour, bold=isinstance(it, Button) and it.active)
            surface.blit(t, t.get_rect(center=it.rect.center))
