"""The live plot panel: connected and total coverage over time, the survivors' limit, faults, components.

Drawn with pygame primitives onto a cached surface that is redrawn only when
the run moves (a step, a seek, a fork) or the panel changes size, so an open
panel costs one blit per frame. The series is the recorded branch
(:class:`BranchHistory`): after a seek back, the steps ahead of the current
one stay on the plot, dimmer, until an edit forks the run.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pygame

from ..core.recovery import coverage_limit
from .sprites import panel_surface
from .theme import FAILED_LINK, JAM, PALETTE, PANEL_BG, TEXT, TEXT_DIM, WORLD_EDGE, WRECK, mix

#: The cut branch's connected coverage.
GHOST = mix(TEXT_DIM, PALETTE[0], 0.3)


class BranchHistory:
    """Metrics of every step of the recorded branch, also those ahead of ``session.t`` after a seek back.

    ``session.history`` holds steps 0..t only; this keeps the rest of the
    branch it has seen, and forgets it as soon as the branch is cut (a fork).
    The branch that was cut stays as :attr:`ghost`, so a "what if" can be
    compared with what happened before it.
    """

    def __init__(self) -> None:
        self.rows: list[dict[str, float]] = []
        self.ghost: list[dict[str, float]] = []  #: the branch before the last fork (or reset)
        self._key: Any = None

    def update(self, session: Any) -> list[dict[str, float]]:
        h = session.history
        key = (id(session), session.t, session.length, len(session.log), id(h[-1]) if h else None)
        if key != self._key:
            self._key = key
            self.rows[: len(h)] = h  # the steps up to t are the branch's, whatever was here before
            if len(self.rows) > session.length + 1:  # a fork cut the branch: its old future goes
                self.ghost = list(self.rows)
                del self.rows[session.length + 1 :]
        return self.rows

    def reset(self, ghost: Sequence[dict[str, float]] = ()) -> None:
        """Forget the branch (another session); ``ghost`` is what to compare the new one with."""
        self.rows, self.ghost, self._key = [], list(ghost), None


class PlotPanel:
    """The panel; :meth:`draw` blits the cached plot, redrawing it when its key changes."""

    def __init__(self) -> None:
        self._surf: pygame.Surface | None = None
        self._key: Any = None

    def draw(
        self,
        r: Any,
        surface: pygame.Surface,
        rect: pygame.Rect,
        rows: Sequence[dict[str, float]],
        t: int,
        radius: float,
        target_area: float,
        marks: Sequence[int],
        windows: Sequence[tuple[int, int | None]],
        font: int,
        ghost: Sequence[dict[str, float]] = (),
    ) -> None:
        key = (rect.size, len(rows), t, id(rows[-1]) if rows else None, tuple(marks), tuple(windows), font, radius)
        key += (len(ghost), id(ghost[-1]) if ghost else None)
        if key != self._key or self._surf is None:
            self._key = key
            self._surf = self._render(r, rect.size, rows, t, radius, target_area, marks, windows, font, ghost)
        surface.blit(self._surf, rect.topleft)

    def _render(
        self,
        r: Any,
        size: tuple[int, int],
        rows: Sequence[dict[str, float]],
        t: int,
        radius: float,
        target_area: float,
        marks: Sequence[int],
        windows: Sequence[tuple[int, int | None]],
        font: int,
        ghost: Sequence[dict[str, float]] = (),
    ) -> pygame.Surface:
        w, h = size
        s = panel_surface(size)
        pad = max(6, font // 2)
        title = r.text("coverage over time", font, TEXT, bold=True)
        s.blit(title, (pad, pad // 2))
        y_top = pad // 2 + title.get_height() + 2
        legend_y = h - pad // 2 - r.font(font - 1).get_linesize()
        comp_h = max(18, int((legend_y - y_top) * 0.22))
        axis_w = r.font(font - 1).size("100%")[0] + 4
        cov = pygame.Rect(pad + axis_w, y_top, w - 2 * pad - axis_w, legend_y - y_top - comp_h - 6)
        comp_box = pygame.Rect(cov.x, cov.bottom + 4, cov.width, comp_h)
        for frac, lab in ((1.0, "100%"), (0.5, "50%"), (0.0, "0")):
            y = cov.bottom - frac * cov.height
            pygame.draw.line(s, mix(PANEL_BG[:3], WORLD_EDGE, 0.6), (cov.x, y), (cov.right, y))
            txt = r.text(lab, font - 1, TEXT_DIM)
            s.blit(txt, (cov.x - txt.get_width() - 3, y - txt.get_height() // 2))
        pygame.draw.rect(s, WORLD_EDGE, comp_box, 1)
        n = len(rows)
        span = max(n - 1, t, len(ghost) - 1, 1)

        def xs(k: np.ndarray) -> np.ndarray:
            return cov.x + cov.width * k / span

        for k, (start, end) in enumerate(windows[:4]):  # fault windows: one thin band each along the top
            x0, x1 = xs(np.array(min(start, span))), xs(np.array(span if end is None else min(end, span)))
            if x1 > x0:
                pygame.draw.rect(s, JAM, (x0, cov.y + 4 * k, max(1, x1 - x0), 3))
        for m in marks:  # failures and injected faults
            x = float(xs(np.array(min(m, span))))
            pygame.draw.line(s, WRECK, (x, cov.y), (x, comp_box.bottom), 1)
        if n >= 1:
            k = np.unique(np.linspace(0, n - 1, min(n, max(2, cov.width))).astype(int))
            conn = np.array([rows[i]["connected_coverage"] for i in k])
            total = np.array([rows[i]["total_coverage"] for i in k])
            alive = [rows[i]["alive"] for i in k]
            limit = np.array([coverage_limit(int(a), radius, target_area) for a in alive])
            comps = np.array([rows[i]["components"] for i in k], dtype=float)
            x = xs(k.astype(float))
            here = k <= t

            def ys(v: np.ndarray) -> np.ndarray:
                return cov.bottom - np.clip(v, 0.0, 1.0) * cov.height

            if len(ghost) >= 2:  # the branch before the fork, faint, for the what-if
                kg = np.unique(np.linspace(0, len(ghost) - 1, min(len(ghost), max(2, cov.width))).astype(int))
                yg = ys(np.array([ghost[i]["connected_coverage"] for i in kg]))
                self._series(s, xs(kg.astype(float)), yg, np.ones(len(kg), bool), GHOST, dashed=True)
            self._series(s, x, ys(limit), here, FAILED_LINK, dashed=True)
            self._series(s, x, ys(total), here, TEXT_DIM)
            self._series(s, x, ys(conn), here, PALETTE[0], width=2)
            top = max(2.0, float(comps.max()))
            yc = comp_box.bottom - 2 - (comps / top) * (comp_box.height - 4)
            self._series(s, x, yc, here, PALETTE[1])
            lab = r.text(f"components (max {int(top)})", font - 2, TEXT_DIM)
            s.blit(lab, (comp_box.x + 3, comp_box.y + 1))
        xt = float(xs(np.array(min(t, span))))
        pygame.draw.line(s, TEXT, (xt, cov.y), (xt, comp_box.bottom), 1)
        x = pad
        named = ((GHOST, "before fork"),) if len(ghost) >= 2 else ()
        for colour, name in named + (
            (PALETTE[0], "connected"),
            (TEXT_DIM, "total"),
            (FAILED_LINK, "limit"),
            (WRECK, "failure"),
            (JAM, "fault"),
        ):
            txt = r.text(name, font - 2, TEXT_DIM)
            if x + 15 + txt.get_width() > w - pad:
                break
            pygame.draw.line(s, colour, (x, legend_y + font // 2), (x + 12, legend_y + font // 2), 2)
            s.blit(txt, (x + 15, legend_y))
            x += 15 + txt.get_width() + 6
        return s

    @staticmethod
    def _series(
        s: pygame.Surface,
        x: np.ndarray,
        y: np.ndarray,
        here: np.ndarray,
        colour: tuple[int, int, int],
        width: int = 1,
        dashed: bool = False,
    ) -> None:
        """A polyline: bright up to the current step, dim after it (the branch ahead); dashed draws every
        other segment."""
        pts = np.stack([x, y], axis=1)
        cut = int(here.sum())
        for part, c in ((pts[:cut], colour), (pts[max(cut - 1, 0) :], mix(colour, PANEL_BG[:3], 0.6))):
            if len(part) < 2:
                continue
            if dashed:
                for a in range(0, len(part) - 1, 2):
                    pygame.draw.line(s, c, part[a], part[a + 1], width)
            else:
                pygame.draw.lines(s, c, False, part.tolist(), width)
