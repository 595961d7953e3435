"""The timeline bar under the field: the run's length, its events, the current step; drag it to scrub.

The bar spans steps 0..``session.length`` (the recorded branch). Marks:
edits from ``session.log`` (kills, adds, grabs, policy switches, injected
faults, each in its own colour), failures from ``session.kills`` (scheduled
or made), and the windows of the scenario's fault processes as a band under
the bar. Dragging asks the app to seek; the app does at most one seek per
frame, to the step last asked for, so a fast drag stays smooth.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pygame

from .theme import BAR_BG, HUD_BG, JAM, PALETTE, TEXT, TEXT_DIM, WORLD_EDGE, WRECK, Color, mix

#: Mark colour of each kind of logged edit.
MARK_COLOURS: dict[str, Color] = {
    "kill": WRECK,
    "add": PALETTE[3],
    "grab": PALETTE[1],
    "policy": PALETTE[4],
    "inject": PALETTE[6],
}


class Timeline:
    """Layout, drawing and hit-testing of the bar; the app owns the session and does the seeking."""

    def __init__(self) -> None:
        self.rect = pygame.Rect(0, 0, 0, 0)  #: the whole strip
        self.bar = pygame.Rect(0, 0, 0, 0)  #: the scrubbable bar inside it
        self.scrubbing = False
        self._label_w = 0

    def layout(self, r: Any, rect: pygame.Rect, font: int) -> None:
        self.rect = pygame.Rect(rect)
        self.font = font
        self._label_w = r.font(font).size("step 00000 / 00000")[0] + 8
        h = max(8, rect.height - 10)
        self.bar = pygame.Rect(rect.x + 6, rect.y + (rect.height - h) // 2, max(10, rect.width - 12 - self._label_w), h)

    def span(self, session: Any) -> int:
        return max(int(session.length), int(session.t), 1)

    def step_at(self, x: float, span: int) -> int:
        """The step under screen x (clamped to the bar)."""
        frac = (float(x) - self.bar.x) / max(self.bar.width, 1)
        return int(round(min(max(frac, 0.0), 1.0) * span))

    def x_of(self, step: float, span: int) -> float:
        return self.bar.x + self.bar.width * float(step) / max(span, 1)

    def hit(self, pos: Sequence[float]) -> bool:
        return bool(self.bar.inflate(10, 8).collidepoint(pos))  # the handle at either end sticks out

    def marks(self, session: Any) -> list[tuple[int, Color, bool]]:
        """(step, colour, tall) of every event: logged edits (drags only where they start) and failures."""
        out = [
            (int(e["t"]), MARK_COLOURS[e["kind"]], e["kind"] == "kill")
            for e in session.log
            if e["kind"] in MARK_COLOURS
        ]
        out += [(int(step), WRECK, True) for step, _ in session.kills]
        return out

    def draw(self, r: Any, surface: pygame.Surface, session: Any, faults: Sequence[Any] = ()) -> None:
        surface.fill(HUD_BG, self.rect)
        span = self.span(session)
        bar = self.bar
        pygame.draw.rect(surface, BAR_BG, bar, border_radius=3)
        for f in faults:  # fault windows as a band along the bar's foot
            x0 = self.x_of(min(f.start, span), span)
            x1 = self.x_of(span if f.end is None else min(f.end, span), span)
            if x1 > x0:
                pygame.draw.rect(surface, JAM, (x0, bar.bottom - 3, max(1, x1 - x0), 3))
        done = self.x_of(session.t, span) - bar.x
        if done > 0:
            pygame.draw.rect(surface, mix(BAR_BG, PALETTE[0], 0.18), (bar.x, bar.y, done, bar.height), border_radius=3)
        for step, colour, tall in self.marks(session):
            x = round(self.x_of(step, span))
            y0 = bar.y - 2 if tall else bar.y + bar.height // 3
            pygame.draw.line(surface, colour, (x, y0), (x, bar.bottom + (1 if tall else -1)), 2)
        pygame.draw.rect(surface, WORLD_EDGE, bar, 1, border_radius=3)
        hx = round(self.x_of(session.t, span))
        handle = pygame.Rect(0, 0, 6, bar.height + 6)
        handle.center = (hx, bar.centery)
        pygame.draw.rect(surface, PALETTE[0] if self.scrubbing else TEXT, handle, border_radius=2)
        label = r.text(f"step {session.t} / {session.length}", self.font, TEXT_DIM)
        surface.blit(label, (bar.right + 8, self.rect.centery - label.get_height() // 2))
