"""``play``: the interactive sandbox (pygame-ce window, resizable).

Mouse: left-drag a UAV (a PivotJoint to a kinematic mouse body, so it keeps
colliding), right-click a UAV to kill it. Keys: see :data:`HELP`.

The simulation advances in fixed steps of the scenario's ``dt`` (0.1 s of
simulated time) at ``speed`` x real time; between two steps the bodies are
drawn at positions interpolated from the last two states, so motion looks
smooth at the display's frame rate. Scenario ``[[events]]`` fire on
schedule, at the same moment of a step as a kill made here.

The app gets a :class:`~sandbox.session.Session` and, for P, a menu of
policies (name -> a function of the env that builds one): the CLI wires the
policies in; the viewer never imports ``agents``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import UserError
from ..files import atomic_write
from . import hud
from .media import GifRecording

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
#: The help overlay: (keys, what they do), drawn in two aligned columns.
HELP: tuple[tuple[str, str], ...] = (
    ("left-drag", "move a UAV (it still collides)"),
    ("right-click", "kill the UAV under the cursor"),
    ("K", "kill the UAV under the cursor"),
    ("A", "add a UAV at the cursor"),
    ("R", "reset the episode (same seed)"),
    ("Space", "pause / resume"),
    (".", "single step while paused"),
    ("+ / -", "simulation speed"),
    ("P", "cycle the policy"),
    ("S", "save a PNG screenshot"),
    ("G", "start / stop recording a GIF"),
    ("H or ?", "this help"),
    ("Esc or Q", "quit"),
)
MAX_STEPS_PER_FRAME = 4
MAX_RECORDING = 900
RECORD_SIZE = (480, 480)

Script = Mapping[int, Sequence[Any]] | Callable[[int], Sequence[Any]]


class App:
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
        self.cursor: tuple[float, float] = (size[0] / 2, size[1] / 2)
        self.dragging: str | None = None
        self.recording: GifRecording | None = None
        self.toast: tuple[str, int] | None = None
        self.frame_count = 0
        self.fps = 0.0
        self._acc = 0.0
        self._prev = self.sb.body_positions()
        self._cur = self._prev.copy()
        self._step_request = 0

    # -- geometry helpers ----------------------------------------------------------------
    @property
    def speed(self) -> float:
        return SPEEDS[self.speed_index]

    def cursor_world(self) -> tuple[float, float]:
        return self.renderer.to_world(self.cursor)

    def _pick_radius(self) -> float:
        return max(1.8 * self.scenario.body_radius, 12.0 / self.renderer.scale)

    def uav_under_cursor(self) -> str | None:
        return self.sb.uav_at(self.cursor_world(), self._pick_radius())

    def say(self, message: str, frames: int = 150) -> None:
        """Show a one-line message for a while."""
        self.toast = (message, self.frame_count + frames)

    # -- the loop -------------------------------------------------------------------------
    def run(self, frames: int | None = None, script: Script | None = None) -> int:
        """Run until quit (or ``frames`` frames); ``script`` injects events per frame index.

        Returns the number of frames run.
        """
        pg = self.pg
        start = self.frame_count
        while self.running and (frames is None or self.frame_count - start < frames):
            k = self.frame_count - start
            events: list[Any] = list(pg.event.get()) if pg.display.get_init() else []
            if script is not None:
                extra = script(k) if callable(script) else script.get(k, ())
                events.extend(extra)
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
        for ev in events:
            if ev.type == pg.QUIT:
                self.running = False
            elif ev.type == pg.VIDEORESIZE:
                self._resize(ev.w, ev.h)
            elif ev.type == pg.MOUSEMOTION:
                self.cursor = tuple(ev.pos)  # _update drags the grabbed UAV there
            elif ev.type == pg.MOUSEBUTTONDOWN:
                self.cursor = tuple(ev.pos)
                if ev.button == 1:
                    name = self.uav_under_cursor()
                    if name is not None:
                        self.sb.grab(name, self.cursor_world())
                        self.dragging = name
                elif ev.button == 3:
                    self._kill_under_cursor()
            elif ev.type == pg.MOUSEBUTTONUP and ev.button == 1:
                if self.dragging:
                    self.sb.release()
                self.dragging = None
            elif ev.type == pg.KEYDOWN:
                self._on_key(ev)

    def _on_key(self, ev: Any) -> None:
        pg = self.pg
        key, ch = ev.key, getattr(ev, "unicode", "") or ""
        if key in (pg.K_ESCAPE, pg.K_q):
            self.running = False
        elif ch in ("h", "H", "?") or key == pg.K_h:
            self.show_help = not self.show_help
        elif key == pg.K_k:
            self._kill_under_cursor()
        elif key == pg.K_a:
            self._add_at_cursor()
        elif key == pg.K_r:
            self._reset()
        elif key == pg.K_SPACE:
            self.paused = not self.paused
            self._acc = 0.0
            self.say("paused: '.' steps, Space resumes" if self.paused else "running", 90)
        elif ch == "." or key in (pg.K_PERIOD, pg.K_KP_PERIOD):
            if self.paused:
                self._step_request += 1
        elif ch == "+" or key in (pg.K_PLUS, pg.K_EQUALS, pg.K_KP_PLUS):
            self.speed_index = min(self.speed_index + 1, len(SPEEDS) - 1)
            self.say(f"speed {self.speed:g}x", 60)
        elif ch == "-" or key in (pg.K_MINUS, pg.K_KP_MINUS):
            self.speed_index = max(self.speed_index - 1, 0)
            self.say(f"speed {self.speed:g}x", 60)
        elif key == pg.K_p:
            self._cycle_policy()
        elif key == pg.K_s:
            self.screenshot()
        elif key == pg.K_g:
            self._toggle_recording()

    # -- actions ----------------------------------------------------------------------------
    def _kill_under_cursor(self) -> None:
        name = self.uav_under_cursor()
        if name is None:
            return
        if name == self.dragging:
            self.dragging = None
        self.sb.kill([name])
        self._sync_positions()
        self.say(f"killed {name}", 90)

    def _add_at_cursor(self) -> None:
        x, y = self.cursor_world()
        xmin, ymin, xmax, ymax = self.scenario.bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return
        name = self.sb.add((x, y))
        self._sync_positions()
        self.say(f"added {name}", 90)

    def _reset(self) -> None:
        self.dragging = None
        self.sb.reset()
        self._acc = 0.0
        self._sync_positions()
        self.say("reset", 60)

    def _cycle_policy(self) -> None:
        names = list(self.policies)
        i = names.index(self.sb.policy_name) if self.sb.policy_name in names else -1
        for k in range(1, len(names) + 1):
            name = names[(i + k) % len(names)]
            try:
                self.sb.set_policy(self.policies[name])
            except UserError as exc:
                self.say(str(exc))
                continue
            self.say(f"policy {name}", 90)
            return

    def _next_free(self, stem: str, suffix: str) -> Path:
        for k in range(1, 10000):
            p = self.out_dir / f"{stem}-{k:03d}{suffix}"
            if not p.exists():
                return p
        raise UserError(f"{self.out_dir}: too many {stem} files")

    def screenshot(self) -> Path | None:
        """Save the current frame as a PNG in ``out_dir``."""
        try:
            path = self._next_free("ddmdac-screenshot", ".png")
            atomic_write(path, lambda tmp: self.pg.image.save(self.renderer.surface, tmp))
        except (OSError, UserError) as exc:
            self.say(f"screenshot failed: {exc}")
            return None
        self.say(f"saved {path}", 120)
        return path

    def _toggle_recording(self) -> None:
        if self.recording is None:
            self.recording = GifRecording()
            self.recording.append(self.sb.frame(RECORD_SIZE))
            self.say("recording: press G to stop", 120)
        else:
            self.stop_recording()

    def stop_recording(self) -> Path | None:
        """Write the recorded frames as a GIF in ``out_dir``."""
        frames, self.recording = self.recording, None
        if frames is None or not len(frames):
            return None
        try:
            path = self._next_free("ddmdac-recording", ".gif")
            frames.save(path, min(1.0 / self.scenario.dt, 50.0))  # real time
        except (OSError, UserError) as exc:
            self.say(f"recording failed: {exc}")
            return None
        self.say(f"saved {path} ({len(frames)} frames)", 150)
        return path

    def _resize(self, w: int, h: int) -> None:
        self.renderer.resize((w, h))

    def _sync_positions(self) -> None:
        self._cur = self.sb.body_positions()
        self._prev = self._cur.copy()

    # -- update and draw ------------------------------------------------------------------
    def _update(self, dt: float) -> None:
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
        surf = r.surface
        shown = self.display_positions()
        self.sb.draw(surf, r, positions=shown, fps=self.fps)
        if self.dragging is not None:
            i = int(self.dragging[4:])
            p = r.to_screen(shown[i])
            pg.draw.aaline(surf, (255, 255, 255), p.tolist(), self.cursor)
            x, y = self.cursor
            pg.draw.aacircle(surf, (255, 255, 255), (x, y), 4, 1)
        badges = []
        if self.paused:
            badges.append("PAUSED")
        if self.speed != 1.0:
            badges.append(f"{self.speed:g}x")
        if self.recording is not None:
            badges.append(f"REC {len(self.recording)}")
        if badges:
            hud.draw_footer(r, surf, self.scenario.name, "  ".join(badges), (255, 120, 117))
        elif self.frame_count < 240 and not self.show_help:
            hud.draw_footer(r, surf, self.scenario.name, "H: help")
        if self.show_help:
            hud.draw_help(r, surf, HELP, "DDMDAC sandbox")
        if self.toast is not None:
            msg, until = self.toast
            if self.frame_count < until:
                hud.draw_toast(r, surf, msg)
            else:
                self.toast = None
        if self.window and pg.display.get_init() and pg.display.get_surface() is not None:
            pg.display.flip()

    def close(self) -> None:
        """Finish a running recording and close the window."""
        if self.recording is not None:
            self.stop_recording()
        self.renderer.close()
