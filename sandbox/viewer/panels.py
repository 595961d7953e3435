"""The studio's chrome around the field: the timeline and the control bar under it, the side column of panels.

:class:`Studio` decides the space (it sets the renderer's insets, so the
field is fitted into what is left and nothing is drawn over it), lays the
parts out once per window size and set of open panels, and draws them.
The side column opens when the inspector, the live plot or the legend is
shown; the panels share it top to bottom in that order.
"""

from __future__ import annotations

from typing import Any

import pygame

from . import inspector
from .legend import LegendPanel
from .plot import BranchHistory, PlotPanel
from .theme import BACKGROUND
from .timeline import Timeline
from .widgets import Button, ButtonBar, Readout

#: Smallest height the plot panel is given before the legend is shortened.
MIN_PLOT = 170


class Studio:
    def __init__(self) -> None:
        self.timeline = Timeline()
        self.bar = ButtonBar()
        self.plot = PlotPanel()
        self.legend = LegendPanel()
        self.branch = BranchHistory()
        self.side = pygame.Rect(0, 0, 0, 0)
        self.rects: dict[str, pygame.Rect] = {}
        self._key: Any = None
        self._bar_key: Any = None

    def font(self, r: Any) -> int:
        return max(11, r.hud.small - 1)

    def side_width(self, size: tuple[int, int]) -> int:
        return int(min(360, max(230, size[0] * 0.3)))

    def fit(self, app: Any) -> None:
        """Set the renderer's insets for what is open; lay the parts out again when that or the size changed."""
        r = app.renderer
        open_panels = app.side_panels()
        right = self.side_width(r.size) if open_panels else 0
        fs = max(11, r.hud.small)
        under = 2 * (r.font(fs).get_linesize() + 10)
        r.set_insets(right, under)
        fs = self.font(r)
        ins_h = inspector.panel_height(r, app.inspection(), fs) if "inspector" in open_panels else 0
        key = (r.size, tuple(open_panels), right, under, ins_h)
        if key == self._key:
            return
        self._key = key
        w, h = r.size
        top = h - r.hud.bottom - under
        row = under // 2
        self.timeline.layout(r, pygame.Rect(0, top, w, row), fs)
        self.bar_rect = pygame.Rect(6, top + row, w - 12, row)
        self._bar_key = None
        self.side = pygame.Rect(w - right, r.hud.top, right, top - r.hud.top)
        self.rects = self._stack(r, open_panels, ins_h, fs)

    def _stack(self, r: Any, names: list[str], ins_h: int, fs: int) -> dict[str, pygame.Rect]:
        col = self.side.inflate(-8, -8)
        heights = {"inspector": ins_h, "legend": LegendPanel.height(r, fs)}
        fixed = sum(heights[n] for n in names if n != "plot")
        if "plot" in names:
            room = col.height - fixed - 4 * (len(names) - 1)
            if room < MIN_PLOT and "legend" in names:  # the legend gives way: its layer section goes first
                short = LegendPanel.height(r, fs, layers=False)
                room += heights["legend"] - short
                heights["legend"] = short
            heights["plot"] = max(60, room)
        out, y = {}, col.y
        for n in names:
            hh = min(heights[n], col.bottom - y)
            if hh <= 20:
                break
            out[n] = pygame.Rect(col.x, y, col.width, hh)
            y += hh + 4
        return out

    def buttons(self, app: Any) -> list[list[Button | Readout]]:
        """The control bar's groups: time, run, ranges, scenario, panels."""
        s = app.scenario
        speed = app.speed
        return [
            [
                Button("play" if app.paused else "pause", app.toggle_pause, app.paused, "pause"),
                Button("step", app.step_once, False, "step"),
                Button("slow", lambda: app.set_speed(0.25), speed == 0.25, "slow"),
                Button("normal", lambda: app.set_speed(1.0), speed == 1.0, "normal"),
                Button("fast", lambda: app.set_speed(4.0), speed == 4.0, "fast"),
                Button("reset", app.reset_run, False, "reset"),
            ],
            [
                Button("-", lambda: app.change_range("comm_range", -1), False, "comm-"),
                Readout(f"comm {s.comm_range:.2f}", "comm"),
                Button("+", lambda: app.change_range("comm_range", 1), False, "comm+"),
                Button("-", lambda: app.change_range("coverage_radius", -1), False, "radius-"),
                Readout(f"r {s.coverage_radius:.2f}", "radius"),
                Button("+", lambda: app.change_range("coverage_radius", 1), False, "radius+"),
            ],
            [
                Button("<", lambda: app.cycle_scenario(-1), False, "scenario-"),
                Button("scenario >", lambda: app.cycle_scenario(1), False, "scenario+"),
            ],
            [
                Button("plot", app.toggle_plot, app.show_plot, "plot"),
                Button("legend", app.toggle_legend, app.show_legend, "legend"),
                Button("help", app.toggle_help, app.show_help, "help"),
            ],
        ]

    def draw(self, app: Any, surface: pygame.Surface) -> None:
        r = app.renderer
        fs = self.font(r)
        faults = getattr(app.sb.env, "_faults", None)
        self.timeline.draw(r, surface, app.sb, tuple(faults.faults) if faults is not None else app.scenario.faults)
        groups = self.buttons(app)
        key = (self._key, tuple((it.label, getattr(it, "active", False)) for g in groups for it in g))
        if key != self._bar_key:
            self._bar_key = key
            self.bar.layout(r, self.bar_rect, groups, max(11, r.hud.small))
        else:  # same labels: keep the rects, take the fresh callbacks
            for old, new in zip(self.bar.items(), (it for g in groups for it in g)):
                if isinstance(old, Button) and isinstance(new, Button):
                    old.action = new.action
        self.bar.draw(r, surface)
        if self.side.width:
            surface.fill(BACKGROUND, self.side)
        for name, rect in self.rects.items():
            if name == "inspector":
                inspector.draw_panel(r, surface, rect, app.inspection(), app.sb.policy_name, fs)
            elif name == "plot":
                self._draw_plot(app, surface, rect, fs)
            elif name == "legend":
                self.legend.draw(r, surface, rect, r.layers, fs)

    def _draw_plot(self, app: Any, surface: pygame.Surface, rect: pygame.Rect, fs: int) -> None:
        sb = app.sb
        rows = self.branch.update(sb)
        marks = sorted({int(s) for s, _ in sb.kills} | {int(e["t"]) for e in sb.log if e["kind"] in ("kill", "inject")})
        effects = getattr(sb.env, "_faults", None)
        faults = tuple(effects.faults) if effects is not None else tuple(app.scenario.faults)
        windows = [(int(f.start), None if f.end is None else int(f.end)) for f in faults]
        area = float(getattr(sb.env, "target_area", 0.0))
        self.plot.draw(
            app.renderer, surface, rect, rows, sb.t, app.scenario.coverage_radius, area, marks, windows, fs,
            self.branch.ghost,
        )  # fmt: skip

    def panel_at(self, pos: Any) -> bool:
        return bool(self.side.width and self.side.collidepoint(pos))
