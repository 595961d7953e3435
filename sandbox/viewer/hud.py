"""The text around the field: the HUD band on top, the footer, the help overlay, toasts.

The HUD band and the footer are laid out once per frame size
(:func:`layout`) and the field is fitted between them, so no text is ever
drawn over the field: a line that does not fit its row is set in a smaller
font, then loses its last items, never spills out. The help overlay draws
its key column and its description column separately, so the descriptions
line up whatever the font.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import pygame

from .theme import FAILED_LINK as FAULT_TEXT
from .theme import HUD_BG, PALETTE, TEXT, TEXT_DIM, WORLD_EDGE, Color

#: Smallest font size (px) the HUD shrinks a line to before dropping items.
MIN_FONT = 10
#: A stats line as long as the usual one (three-digit step, 100 UAVs, a policy, fps): the
#: band gets a second row when this does not fit beside the headline.
TYPICAL_STATS = ("step 1000", "alive 100/100", "10 comp.", "lloyd-fine", "60 fps")
GAP = "   "


@dataclass(frozen=True)
class HudLayout:
    """Where the text goes for one frame size (pixels)."""

    width: int
    height: int
    top: int  #: height of the HUD band
    bottom: int  #: height of the footer
    pad: int
    big: int  #: font size of the headline (connected / total coverage)
    small: int  #: font size of the stats line and the footer
    two_rows: bool  #: stats on a row of their own under the headline


def layout(r: Any, size: tuple[int, int]) -> HudLayout:
    """The HUD band and footer for a frame of ``size``, using the renderer's fonts."""
    w, h = size
    base = max(34, int(round(min(w, h) * 0.085)))
    big = max(13, int(base * 0.40))
    small = max(11, int(base * 0.29))
    pad = max(6, base // 5)
    head = _headline_width(r, big, pad)
    stats = r.font(small).size(GAP.join(TYPICAL_STATS))[0]
    two_rows = pad + head + 2 * pad + stats + pad > w
    row1 = r.font(big, True).get_linesize() + 6  # the headline and its coverage bar
    row2 = r.font(small).get_linesize() if two_rows else 0
    top = max(base, pad // 2 + row1 + row2 + pad // 2)
    bottom = r.font(small).get_linesize() + 6
    return HudLayout(w, h, top, bottom, pad, big, small, two_rows)


def _headline_width(r: Any, big: int, pad: int) -> int:
    a = r.font(big, True).size("connected 100.0%")[0]
    b = r.font(big, True).size("total 100.0%")[0]
    return a + 2 * pad + b


def fit_line(r: Any, parts: Sequence[str], room: int, size: int, colour: Color = TEXT_DIM) -> pygame.Surface | None:
    """``parts`` joined on one line no wider than ``room``: a smaller font first, then fewer parts."""
    parts = list(parts)
    while parts:
        line = GAP.join(parts)
        for fs in range(size, MIN_FONT - 1, -1):
            if r.font(fs).size(line)[0] <= room:
                return r.text(line, fs, colour)
        parts.pop()
    return None


def draw_hud(
    r: Any,
    surface: pygame.Surface,
    m: dict[str, float],
    n_total: int,
    policy: str | None,
    fps: float | None,
) -> None:
    """The band on top: connected and total coverage, then step, alive, components, policy and fps."""
    lay: HudLayout = r.hud
    w, hh, pad = lay.width, lay.top, lay.pad
    surface.fill(HUD_BG, (0, 0, w, hh))
    pygame.draw.line(surface, WORLD_EDGE, (0, hh - 1), (w, hh - 1))
    conn = 100.0 * float(m.get("connected_coverage", 0.0))
    total = 100.0 * float(m.get("total_coverage", 0.0))
    y = pad // 2 + 1
    t1 = r.text(f"connected {conn:5.1f}%", lay.big, PALETTE[0], bold=True)
    surface.blit(t1, (pad, y))
    bar_y = y + t1.get_height() + 1
    pygame.draw.rect(surface, (40, 46, 58), (pad, bar_y, t1.get_width(), 4))
    pygame.draw.rect(surface, PALETTE[0], (pad, bar_y, int(t1.get_width() * min(conn, 100.0) / 100.0), 4))
    t2 = r.text(f"total {total:5.1f}%", lay.big, TEXT, bold=True)
    x = pad + t1.get_width() + 2 * pad
    surface.blit(t2, (x, y))
    x += t2.get_width() + 2 * pad
    parts = [
        f"step {int(m.get('step', 0))}",
        f"alive {int(m.get('alive', 0))}/{n_total}",
        f"{int(m.get('components', 0))} comp.",
    ]
    if policy:
        parts.append(policy)
    if fps is not None:
        parts.append(f"{fps:4.0f} fps")
    if lay.two_rows:
        row_top = bar_y + 5
        line = fit_line(r, parts, w - 2 * pad, lay.small)
        if line is not None:
            surface.blit(line, (pad, row_top + max(0, (hh - 1 - row_top - line.get_height()) // 2)))
    else:
        line = fit_line(r, parts, w - pad - x, lay.small)
        if line is not None:
            surface.blit(line, (w - pad - line.get_width(), (hh - line.get_height()) // 2))


def draw_footer(
    r: Any,
    surface: pygame.Surface,
    left: str | None,
    right: str = "",
    right_colour: Color = TEXT_DIM,
    faults: Sequence[str] = (),
) -> None:
    """The strip under the field: ``left`` (the scenario's name) and ``right`` (badges), each shortened to fit.

    Active ``faults`` (one ``describe()`` line each) take the left side's place: as many as fit, in a
    smaller font first, with how many were left out."""
    lay: HudLayout = r.hud
    w, h, pad = lay.width, lay.height, lay.pad
    top = h - lay.bottom
    surface.fill(HUD_BG, (0, top, w, lay.bottom))
    right_w = 0
    if right:
        t = fit_line(r, [right], w - 2 * pad, lay.small, right_colour)
        if t is not None:
            right_w = t.get_width() + 2 * pad
            surface.blit(t, (w - pad - t.get_width(), top + (lay.bottom - t.get_height()) // 2))
    if faults:
        room = w - 2 * pad - right_w
        t = _fault_line(r, faults, room, lay.small)
        if t is not None:
            surface.blit(t, (pad, top + (lay.bottom - t.get_height()) // 2))
            return
    if left:
        room = w - 2 * pad - right_w
        t = fit_line(r, [left], room, lay.small) or fit_line(r, [_elide(r, left, room, MIN_FONT)], room, MIN_FONT)
        if t is not None:
            surface.blit(t, (pad, top + (lay.bottom - t.get_height()) // 2))


def _fault_line(r: Any, faults: Sequence[str], room: int, size: int) -> pygame.Surface | None:
    """``faults: a | b | ...`` in the fault colour, dropping the last ones (counted as ``+k``) until it fits."""
    for keep in range(len(faults), 0, -1):
        more = f" +{len(faults) - keep}" if keep < len(faults) else ""
        line = "faults: " + " | ".join(faults[:keep]) + more
        for fs in range(size, MIN_FONT - 1, -1):
            if r.font(fs).size(line)[0] <= room:
                return r.text(line, fs, FAULT_TEXT)
    t = fit_line(r, [_elide(r, f"{len(faults)} faults: " + faults[0], room, MIN_FONT)], room, MIN_FONT, FAULT_TEXT)
    return t


def _elide(r: Any, text: str, room: int, size: int) -> str:
    """``text`` cut to fit ``room`` at ``size``, ending in an ellipsis."""
    font = r.font(size)
    while text and font.size(text + "...")[0] > room:
        text = text[:-1]
    return text + "..." if text else ""


def _panel_font(r: Any) -> int:
    return max(12, int(min(r.size) * 0.026))


def _blit_panel(r: Any, surface: pygame.Surface, width: int, height: int) -> tuple[pygame.Surface, tuple[int, int]]:
    panel = pygame.Surface((width, height), pygame.SRCALPHA)
    panel.fill((10, 13, 19, 225))
    pygame.draw.rect(panel, (*WORLD_EDGE, 255), panel.get_rect(), 1, border_radius=6)
    sw, sh = surface.get_size()
    top = r.hud.top + 4 if r.hud.top + 4 + height <= sh else max(0, (sh - height) // 2)
    return panel, ((sw - width) // 2, max(top, (sh - height) // 2))


def draw_help(
    r: Any, surface: pygame.Surface, rows: Sequence[tuple[str, str]], title: str = ""
) -> list[tuple[pygame.Rect, pygame.Rect]]:
    """A centred panel of ``(keys, what they do)`` rows in two aligned columns.

    Too many rows for the window: a smaller font first, then the rows split into two blocks side by side,
    each with its own aligned key and description columns. Returns, per row, where its key text and its
    description were drawn on ``surface``.
    """
    sw, sh = surface.get_size()
    start = _panel_font(r)
    for room_h in (sh - r.hud.top - 8, sh - 8):  # under the HUD band if it fits, else over it too
        for blocks in (1, 2):
            for fs in range(start, MIN_FONT - 1, -1):
                plan = _help_plan(r, rows, title, fs, blocks)
                if plan[1] <= room_h and plan[0] <= sw - 8:
                    return _draw_help_plan(r, surface, rows, title, fs, blocks, plan)
    return _draw_help_plan(r, surface, rows, title, MIN_FONT, 2, _help_plan(r, rows, title, MIN_FONT, 2))


def _split(rows: Sequence[tuple[str, str]], blocks: int) -> list[Sequence[tuple[str, str]]]:
    per = -(-len(rows) // blocks)
    return [rows[k * per : (k + 1) * per] for k in range(blocks)]


def _help_plan(r: Any, rows: Sequence[tuple[str, str]], title: str, fs: int, blocks: int) -> tuple[int, int, list]:
    """(width, height, per block (key column width, description column width)) of the help panel."""
    cols = []
    for part in _split(rows, blocks):
        key_w = max((r.font(fs, True).size(k)[0] for k, _ in part), default=0)
        desc_w = max((r.font(fs).size(d)[0] for _, d in part), default=0)
        cols.append((key_w, desc_w))
    gap = 2 * fs
    line_h = r.font(fs).get_linesize() + 4
    width = sum(k + gap + d for k, d in cols) + gap * (blocks - 1)
    head_h = r.font(fs + 4, True).get_linesize() + 4 if title else 0
    if title:
        width = max(width, r.font(fs + 4, True).size(title)[0])
    height = head_h + line_h * len(_split(rows, blocks)[0]) + 2 * fs
    return width + 2 * fs, height, cols


def _draw_help_plan(
    r: Any, surface: pygame.Surface, rows: Sequence[tuple[str, str]], title: str, fs: int, blocks: int, plan: tuple
) -> list[tuple[pygame.Rect, pygame.Rect]]:
    width, height, cols = plan
    gap = 2 * fs
    line_h = r.font(fs).get_linesize() + 4
    panel, (px, py) = _blit_panel(r, surface, width, height)
    y0 = fs
    if title:
        head = r.text(title, fs + 4, PALETTE[0], bold=True)
        panel.blit(head, (fs, y0))
        y0 += r.font(fs + 4, True).get_linesize() + 4
    placed = []
    x = fs
    for part, (key_w, desc_w) in zip(_split(rows, blocks), cols):
        y = y0
        for key, desc in part:
            k = r.text(key, fs, PALETTE[0], bold=True)
            d = r.text(desc, fs, TEXT)
            panel.blit(k, (x, y))
            panel.blit(d, (x + key_w + gap, y))
            placed.append((k.get_rect(topleft=(px + x, py + y)), d.get_rect(topleft=(px + x + key_w + gap, py + y))))
            y += line_h
        x += key_w + gap + desc_w + gap
    surface.blit(panel, (px, py))
    return placed


def draw_toast(r: Any, surface: pygame.Surface, message: str) -> None:
    """A one-line message just above the footer."""
    fs = _panel_font(r)
    t = r.text(message, fs, TEXT)
    w, h = t.get_width() + 16, t.get_height() + 10
    box = pygame.Surface((w, h), pygame.SRCALPHA)
    box.fill((10, 13, 19, 220))
    box.blit(t, (8, 5))
    sw, sh = surface.get_size()
    surface.blit(box, ((sw - w - r.insets[0]) // 2, sh - r.hud.bottom - r.insets[1] - h - 6))
