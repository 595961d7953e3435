"""Drawing the target editor: the field, the rings being edited, the vertices, and the text around them.

Uses the renderer only for its camera (``to_screen``, ``scale``,
``field_rect``) and its cached text, so edit mode puts the world where run
mode does. Rings with a problem (crossing edges, a hole outside the
boundary) are outlined in red while they are drawn, before Ctrl+S refuses
them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pygame

from .editor_sketch import DRAFT
from .sprites import grid_step
from .theme import (
    BACKGROUND,
    GRID,
    HOLE,
    HOLE_EDGE,
    HUD_BG,
    PALETTE,
    TARGET,
    TARGET_EDGE,
    TEXT,
    TEXT_DIM,
    WORLD,
    WORLD_EDGE,
    WRECK,
    mix,
)

DRAFT_COLOUR = PALETTE[0]
VERTEX_PX = 4


def draw_editor(ed: Any, surface: pygame.Surface) -> None:
    """Draw edit mode's frame for the :class:`~sandbox.viewer.editor.Editor` ``ed`` onto ``surface``."""
    r = ed.renderer
    fs = max(11, int(min(r.size) * 0.026))
    _field(r, surface)
    sketch = ed.sketch
    problems = sketch.problems()
    hover = ed.hovered() if ed.dragging is None else ed.dragging
    for i, ring in enumerate(sketch.rings):
        if len(ring) < 3:
            continue
        px = r.to_screen(np.asarray(ring)).tolist()
        pygame.draw.polygon(surface, TARGET if i == 0 else HOLE, px)
    for i, ring in enumerate(sketch.rings):
        px = r.to_screen(np.asarray(ring)).tolist()
        edge = WRECK if i in problems else TARGET_EDGE if i == 0 else HOLE_EDGE
        if len(px) >= 2:
            pygame.draw.aalines(surface, edge, True, px)
            if i in problems:  # a second pass one pixel over so the red reads at a glance
                pygame.draw.lines(surface, edge, True, px, 2)
    _draft(ed, surface)
    for i, ring in [(DRAFT, sketch.draft), *enumerate(sketch.rings)]:
        colour = DRAFT_COLOUR if i == DRAFT else WRECK if i in problems else TEXT
        for k, p in enumerate(r.to_screen(np.asarray(ring).reshape(-1, 2)).tolist()):
            pygame.draw.circle(surface, mix(colour, BACKGROUND, 0.15), p, VERTEX_PX)
            if hover == (i, k):
                pygame.draw.aacircle(surface, (255, 255, 255), p, VERTEX_PX + 4, 2)
    if r.field_rect.collidepoint(ed.cursor) and hover is None:  # where a click would put a vertex
        x, y = ed.cursor
        pygame.draw.line(surface, TEXT_DIM, (x - 6, y), (x + 6, y))
        pygame.draw.line(surface, TEXT_DIM, (x, y - 6), (x, y + 6))
    _bands(ed, surface, fs)
    if ed.message is not None:
        text, problem, until = ed.message
        if ed.frame_count <= until:
            _message(ed, surface, text, problem, fs)
        else:
            ed.message = None
    if ed.show_help:
        _help(ed, surface, fs)


def _field(r: Any, surface: pygame.Surface) -> None:
    """Background, the world's rectangle and a grid of round spacing."""
    surface.fill(BACKGROUND)
    rect = r.field_rect
    surface.fill(WORLD, rect)
    xmin, ymin, xmax, ymax = r.bounds
    step = grid_step(max(xmax - xmin, ymax - ymin))
    for gx in np.arange(np.ceil(xmin / step) * step, xmax + 1e-9, step):
        x = r.to_screen(np.array([gx, ymin]))[0]
        pygame.draw.line(surface, GRID, (x, rect.top), (x, rect.bottom - 1))
    for gy in np.arange(np.ceil(ymin / step) * step, ymax + 1e-9, step):
        y = r.to_screen(np.array([xmin, gy]))[1]
        pygame.draw.line(surface, GRID, (rect.left, y), (rect.right - 1, y))
    pygame.draw.rect(surface, WORLD_EDGE, rect, 1)


def _draft(ed: Any, surface: pygame.Surface) -> None:
    """The open polygon, a rubber band to the cursor, and a faint closing edge back to its first vertex."""
    draft = ed.sketch.draft
    if not draft:
        return
    r = ed.renderer
    px = r.to_screen(np.asarray(draft)).tolist()
    if len(px) >= 2:
        pygame.draw.aalines(surface, DRAFT_COLOUR, False, px)
    if ed.dragging is None and ed.moving is None and r.field_rect.collidepoint(ed.cursor):
        pygame.draw.aaline(surface, mix(DRAFT_COLOUR, WORLD, 0.4), px[-1], ed.cursor)
        if len(px) >= 2:
            pygame.draw.aaline(surface, mix(DRAFT_COLOUR, WORLD, 0.75), ed.cursor, px[0])


def _fit(r: Any, text: str, size: int, room: int, colour: tuple[int, int, int]) -> pygame.Surface:
    """``text`` rendered, cut short with an ellipsis until it fits ``room`` pixels."""
    font = r.font(size)
    while len(text) > 1 and font.size(text)[0] > room:
        text = text[:-2].rstrip() + "\u2026"
    return r.text(text, size, colour)


def _bands(ed: Any, surface: pygame.Surface, fs: int) -> None:
    """The band above the field (mode, name, what the target has) and the one below it (the main keys)."""
    r = ed.renderer
    w, h = r.size
    rect = r.field_rect
    pad = max(6, fs // 2)
    top, bottom = max(rect.top - 2, fs + 8), max(h - rect.bottom - 2, fs + 8)
    surface.fill(HUD_BG, (0, 0, w, top))
    surface.fill(HUD_BG, (0, h - bottom, w, bottom))
    sk = ed.sketch
    n_holes = max(len(sk.rings) - 1, 0)
    parts = [f"boundary {len(sk.rings[0])}" if sk.rings else "no boundary"]
    parts.append(f"{n_holes} hole{'s' * (n_holes != 1)}")
    if sk.draft:
        parts.append(f"drawing {len(sk.draft)}")
    x, y = ed.cursor_world()
    badge = "EDIT*" if ed.dirty else "EDIT"  # * : edited since the last save
    head = r.text(badge, fs + 2, PALETTE[0], True)
    surface.blit(head, (pad, (top - head.get_height()) // 2))
    left = 2 * pad + head.get_width()
    # the figures and the cursor's position first; the scenario's name gets what is left
    right = _fit(r, " \u00b7 ".join(parts) + f"   x {x:+.3f}  y {y:+.3f}", fs, w - left - pad, TEXT_DIM)
    surface.blit(right, (w - pad - right.get_width(), (top - right.get_height()) // 2))
    room = w - left - right.get_width() - 3 * pad
    if room > 30:
        name = _fit(r, ed.base.name, fs, room, TEXT)
        surface.blit(name, (left, (top - name.get_height()) // 2))
    hint = "click: vertex   Enter: close   Ctrl+S: save   Tab: run   H: help"
    foot = _fit(r, hint, fs, w - 2 * pad, TEXT_DIM)
    surface.blit(foot, (pad, h - bottom + (bottom - foot.get_height()) // 2))


def _wrap(r: Any, text: str, size: int, room: int) -> list[str]:
    """``text`` broken at spaces into lines of at most ``room`` pixels (a longer word gets its own line)."""
    font = r.font(size)
    lines: list[str] = []
    line = ""
    for word in text.split(" "):
        trial = f"{line} {word}" if line else word
        if line and font.size(trial)[0] > room:
            lines.append(line)
            line = word
        else:
            line = trial
    return [*lines, line] if line else lines


def _message(ed: Any, surface: pygame.Surface, text: str, problem: bool, fs: int) -> None:
    """The one message: a box over the bottom of the field, red-edged for a problem."""
    r = ed.renderer
    w, h = r.size
    room = max(40, min(w - 40, int(w * 0.9)) - 20)
    lines = _wrap(r, text, fs, room)[:4]
    colour = mix(WRECK, (255, 255, 255), 0.35) if problem else TEXT
    rendered = [r.text(line, fs, colour) for line in lines]
    bw = max(t.get_width() for t in rendered) + 20
    lh = rendered[0].get_height()
    bh = lh * len(rendered) + 12
    box = pygame.Surface((bw, bh), pygame.SRCALPHA)
    box.fill((10, 13, 19, 230))
    for k, t in enumerate(rendered):
        box.blit(t, (10, 6 + k * lh))
    if problem:
        pygame.draw.rect(box, WRECK, box.get_rect(), 2)
    x, y = (w - bw) // 2, r.field_rect.bottom - bh - 8
    surface.blit(box, (x, max(0, y)))


def _help(ed: Any, surface: pygame.Surface, fs: int) -> None:
    """The help overlay: keys in one column, what they do in a second, aligned."""
    r = ed.renderer
    w, h = r.size
    keys = [r.text(k, fs, PALETTE[0], True) for k, _ in ed.help]
    kw = max(t.get_width() for t in keys)
    room = max(60, w - kw - 70)
    says = [_fit(r, d, fs, room, TEXT) for _, d in ed.help]
    title = r.text("Target editor", fs + 2, TEXT, True)
    lh = max(t.get_height() for t in keys) + 4
    bw = min(w - 10, kw + max(t.get_width() for t in says) + 50)
    bh = title.get_height() + 16 + lh * len(keys) + 12
    box = pygame.Surface((bw, bh), pygame.SRCALPHA)
    box.fill((10, 13, 19, 235))
    pygame.draw.rect(box, WORLD_EDGE, box.get_rect(), 1)
    box.blit(title, (16, 10))
    y0 = title.get_height() + 20
    for k, (kt, st) in enumerate(zip(keys, says)):
        box.blit(kt, (16, y0 + k * lh))
        box.blit(st, (16 + kw + 18, y0 + k * lh))
    surface.blit(box, ((w - bw) // 2, max(0, (h - bh) // 2)))
