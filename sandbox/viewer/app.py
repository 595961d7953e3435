"""``play``: the interactive sandbox (pygame-ce window, resizable), a small teaching studio.

Mouse: left-drag a UAV (a PivotJoint to a kinematic mouse body, so it keeps
colliding), left-click one (without dragging) to inspect it, right-click one
to kill it, drag the timeline to scrub, click the control bar's buttons.
Keys: see :data:`HELP` (:mod:`sandbox.viewer.keys`).

The simulation advances in fixed steps of the scenario's ``dt`` (0.1 s of
simulated time) at ``speed`` x real time; between two steps the bodies are
drawn at positions interpolated from the last two states, so motion looks
smooth at the display's frame rate. Scenario ``[[events]]`` fire on
schedule, at the same moment of a step as a kill made here.

The app gets a :class:`~sandbox.session.Session` and, for P, a menu of
policies (name -> a function of the env that builds one): the CLI wires the
policies in; the viewer never imports ``agents``. A run is data: the
timeline seeks in it (``Session.seek``), Ctrl+S saves it, and an edit at a
past step forks it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from . import hud
from .actions import MAX_RECORDING, RECORD_SIZE, SPEEDS, Actions
from .classroom import untrained_warning
from .inspector import Inspection
from .keys import HELP, on_key
from .overlays import studio_state
from .panels import Studio
from .scripted import Script, frame_events

__all__ = ["App", "HELP", "SPEEDS", "MAX_STEPS_PER_FRAME", "MAX_RECORDING", "RECORD_SIZE"]

MAX_STEPS_PER_FRAME = 4
#: A press that moves less than this many pixels before release is a click (inspect), not a drag.
CLICK_SLOP = 4.0


class App(Actions):
    """The interactive viewer around one :class:`~sandbox.session.Session`.

    ``window=False`` draws off-screen (benchmarks); ``realtime=False``
    advances a fixed 1/``fps`` of a second per frame without sleeping (tests);
    ``steps_per_frame`` forces that many env steps per unpaused frame.
    """

    def __init__(
        self,
        session: Any,
        policies: Mapping[str, Callable[[Any], Any]] | None = None,
        size: tuple[int, int] = (800, 800),
        window: bool = True,
        realtime: bool = True,
        fps: int = 60,
        steps_per_frame: int | None = None,
        out_dir: str | os.PathLike[str] = ".",
    ) -> None:
        from .render import Renderer, pygame

        self.pg = pygame
        self.sb = session
        self.scenario = session.scenario
        self.policies: dict[str, Callable[[Any], Any]] = dict(policies or {})
        self.window = window
        self.renderer = Renderer(
            self.scenario.bounds, size=size, window=window, title=f"DDMDAC sandbox | {self.scenario.name}"
        )
        self.realtime = realtime
        self.fps_cap = fps
        self.steps_per_frame = steps_per_frame
        self.out_dir = Path(out_dir)
        self.clock = pygame.time.Clock()
        self.running = True
        self.paused = False
        self.speed_index = SPEEDS.index(1.0)
        self.show_help = False
        self.show_plot = False
        self.show_legend = False
        self.cursor: tuple[float, float] = (size[0] / 2, size[1] / 2)
        self.dragging: str | None = None
        self.pressed: tuple[str, tuple[float, float]] | None = None  # a press on a UAV: click or drag?
        #: dragging the whole target: (the world point grabbed, the target's offset then)
        self.target_grab: tuple[tuple[float, float], tuple[float, float]] | None = None
        self.selected: str | None = None
        self.recording: Any = None
        self.toast: tuple[str, int] | None = None
        self.frame_count = 0
        self.fps = 0.0
        self._acc = 0.0
        self._prev = self.sb.body_positions()
        self._cur = self._prev.copy()
        self._step_request = 0
        self._seek_to: int | None = None
        self._inspection: tuple[Any, Inspection] | None = None
        self.studio = Studio()
        self.studio.fit(self)

    # -- geometry and state helpers ------------------------------------------------------
    def cursor_world(self) -> tuple[float, float]:
        return self.renderer.to_world(self.cursor)

    def _pick_radius(self) -> float:
        return max(1.8 * self.scenario.body_radius, 12.0 / self.renderer.scale)

    def uav_under_cursor(self) -> str | None:
        if not self.renderer.field_area.collidepoint(self.cursor):
            return None
        return self.sb.uav_at(self.cursor_world(), self._pick_radius())

    def say(self, message: str, frames: int = 150) -> None:
        """Show a one-line message for a while."""
        self.toast = (message, self.frame_count + frames)

    def side_panels(self) -> list[str]:
        """The side column's open panels, top to bottom."""
        out = ["inspector"] if self.selected is not None else []
        return out + (["plot"] if self.show_plot else []) + (["legend"] if self.show_legend else [])

    def inspection(self) -> Inspection:
        """What the inspector shows of the selected UAV, computed once per step."""
        sb = self.sb
        key = (id(sb), sb.t, len(sb.log), self.selected, sb.policy_name, len(sb.env.agents))
        if self._inspection is None or self._inspection[0] != key:
            self._inspection = (key, Inspection(sb.env, sb.policy, str(self.selected)))
        return self._inspection[1]

    # -- the loop -------------------------------------------------------------------------
    def run(self, frames: int | None = None, script: Script | None = None) -> int:
        """Run until quit (or ``frames`` frames); ``script`` injects events per frame index.

        Returns the number of frames run.
        """
        pg = self.pg
        start = self.frame_count
        while self.running and (frames is None or self.frame_count - start < frames):
            k = self.frame_count - start
            events = frame_events(pg, script, k)
            self._handle_events(events)
            if self.realtime:
                dt = self.clock.tick(self.fps_cap) / 1000.0
            else:
                dt = 1.0 / (self.fps_cap or 60)
                self.clock.tick()
            self.fps = self.clock.get_fps()
            self._update(dt)
            self._draw()
            self.frame_count += 1
        return self.frame_count - start

    def _handle_events(self, events: Sequence[Any]) -> None:
        pg = self.pg
        tl = self.studio.timeline
        for ev in events:
            if ev.type == pg.QUIT:
                self.running = False
            elif ev.type == pg.VIDEORESIZE:
                self.renderer.resize((ev.w, ev.h))
            elif ev.type == pg.MOUSEMOTION:
                self.cursor = tuple(ev.pos)  # _update drags the grabbed UAV there
                if tl.scrubbing:
                    self.request_seek(tl.step_at(ev.pos[0], tl.span(self.sb)))
                elif self.target_grab is not None:
                    self._drag_target()
                elif self.pressed is not None and np.hypot(*np.subtract(ev.pos, self.pressed[1])) > CLICK_SLOP:
                    name, self.pressed = self.pressed[0], None
                    if name in self.sb.env.agents:
                        self.sb.grab(name, self.cursor_world())
                        self.dragging = name
            elif ev.type == pg.MOUSEBUTTONDOWN:
                self.cursor = tuple(ev.pos)
                self._press(ev)
            elif ev.type == pg.MOUSEBUTTONUP and ev.button == 1:
                if tl.scrubbing:
                    tl.scrubbing = False
                elif self.target_grab is not None:
                    self.target_grab = None
                elif self.pressed is not None:
                    self.selected, self.pressed = self.pressed[0], None
                elif self.dragging:
                    self.sb.release()
                self.dragging = None
            elif ev.type == pg.KEYDOWN:
                on_key(self, ev)

    def _press(self, ev: Any) -> None:
        tl = self.studio.timeline
        if ev.button == 3:
            self.kill_under_cursor()
        elif ev.button != 1:
            return
        elif self.studio.bar.click(ev.pos) or self.studio.panel_at(ev.pos):
            return
        elif tl.hit(ev.pos):
            tl.scrubbing = True
            self.request_seek(tl.step_at(ev.pos[0], tl.span(self.sb)))
        else:
            name = self.uav_under_cursor()
            if name is not None:
                self.pressed = (name, tuple(ev.pos))
            elif self.renderer.field_area.collidepoint(ev.pos):
                self.selected = None
                x, y = self.cursor_world()
                if self.sb.env.target.contains(shapely.Point(x, y)):  # a drag on the target moves it
                    self.target_grab = ((x, y), tuple(float(v) for v in self.sb.env.target_offset))

    def _drag_target(self) -> None:
        """Move the target with the mouse, stopping at the world's edge (the swarm follows it)."""
        (x0, y0), (dx, dy) = self.target_grab
        x, y = self.cursor_world()
        bx0, by0, bx1, by1 = self.sb.env.target.bounds
        ox, oy = self.sb.env.target_offset
        xmin, ymin, xmax, ymax = self.sb.scenario.bounds
        # the shift that keeps the target's box inside the world
        want_x = min(max(dx + x - x0, ox + xmin - bx0), ox + xmax - bx1)
        want_y = min(max(dy + y - y0, oy + ymin - by0), oy + ymax - by1)
        self.sb.move_target((want_x, want_y))

    def _sync_positions(self) -> None:
        self._cur = self.sb.body_positions()
        self._prev = self._cur.copy()

    # -- update and draw ------------------------------------------------------------------
    def _update(self, dt: float) -> None:
        if self._seek_to is not None:  # one seek per frame, to the step last asked for
            t, self._seek_to = self._seek_to, None
            if t != self.sb.t:
                self.dragging = self.pressed = None
                self.sb.seek(t)
                self._sync_positions()
        steps = 0
        if self.paused:
            steps, self._step_request = self._step_request, 0
        elif self.steps_per_frame is not None:
            steps = self.steps_per_frame
        else:
            self._acc += dt * self.speed
            steps = int(self._acc // self.scenario.dt)
            self._acc -= steps * self.scenario.dt
            if steps > MAX_STEPS_PER_FRAME:  # too slow to keep up: drop time rather than spiral
                steps, self._acc = MAX_STEPS_PER_FRAME, 0.0
        if self.dragging:
            self.sb.drag_to(self.cursor_world())
        for _ in range(steps):
            self._prev = self._cur  # _cur follows every step and every kill, add and reset
            self.sb.step()
            self._cur = self.sb.body_positions()
            if self.recording is not None:
                self.recording.append(self.sb.frame(RECORD_SIZE))
                if len(self.recording) >= MAX_RECORDING:
                    self.stop_recording()
        if self.selected is not None and self.selected not in self.sb.env.possible_agents:
            self.selected = None

    def display_positions(self) -> np.ndarray:
        """Positions to draw: interpolated between the last two steps."""
        cur = self._cur
        if self.paused or self.steps_per_frame is not None or self._prev.shape != cur.shape:
            return cur
        alpha = min(max(self._acc / self.scenario.dt, 0.0), 1.0)
        return self._prev + (cur - self._prev) * alpha

    def _draw(self) -> None:
        pg = self.pg
        r = self.renderer
        self.studio.fit(self)
        surf = r.surface
        shown = self.display_positions()
        state = studio_state(self.sb.env)
        r.draw(
            surf,
            state,
            positions=shown,
            policy=getattr(self.sb.policy, "label", self.sb.policy_name),
            fps=self.fps,
            title=self.scenario.name,
        )
        if self.selected is not None:
            self.inspection().draw_field(r, surf, shown)
        if self.dragging is not None:
            i = int(self.dragging[4:])
            p = r.to_screen(shown[i])
            pg.draw.aaline(surf, (255, 255, 255), p.tolist(), self.cursor)
            x, y = self.cursor
            pg.draw.aacircle(surf, (255, 255, 255), (x, y), 4, 1)
        self.studio.draw(self, surf)
        hud.draw_footer(r, surf, self.scenario.name, *self._badges(), faults=state["fault_lines"])
        if self.show_help:
            hud.draw_help(r, surf, HELP, "DDMDAC sandbox")
        if self.toast is not None:
            msg, until = self.toast
            if self.show_help:
                pass  # held until the help closes
            elif self.frame_count < until:
                hud.draw_toast(r, surf, msg)
            else:
                self.toast = None
        if self.window and pg.display.get_init() and pg.display.get_surface() is not None:
            pg.display.flip()

    def _badges(self) -> tuple[str, tuple[int, int, int]]:
        badges = []
        if self.paused:
            badges.append("PAUSED")
        if self.speed != 1.0:
            badges.append(f"{self.speed:g}x")
        if self.recording is not None:
            badges.append(f"REC {len(self.recording)}")
        warning = untrained_warning(self.sb.policy, self.scenario)
        if warning:
            badges.append(warning)
        if badges:
            return "  ".join(badges), (255, 120, 117)
        if self.frame_count < 240 and not self.show_help:
            return "H: help", (140, 152, 170)
        return "", (140, 152, 170)

    def close(self) -> None:
        """Finish a running recording and close the window."""
        if self.recording is not None:
            self.stop_recording()
        self.renderer.close()
