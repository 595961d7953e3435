"""``play --compare P1,P2``: several policies on the same scenario, seed and events, side by side in one window.

Each panel is a :class:`~sandbox.session.Session` drawn by its own off-screen
:class:`~sandbox.viewer.render.Renderer` and captioned with its policy and
connected coverage. The sessions step together at a fixed ``dt``; what the
user does happens to all of them: a right-click (or K) on a UAV in any panel
kills that UAV everywhere, A adds one at the cursor everywhere, so the
panels differ only by their policy.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .media import draw_captioned
from .scripted import Script, frame_events

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
HELP = (
    ("right-click, K", "kill the UAV under the cursor, in every panel"),
    ("A", "add a UAV at the cursor, in every panel"),
    ("Space", "pause / resume"),
    (".", "one step (pauses)"),
    ("+ / -", "simulation speed"),
    ("R", "reset every panel (same seed)"),
    ("Esc or Q", "quit"),
)


class CompareApp:
    """Sessions side by side; ``window=False`` draws off-screen, ``realtime=False`` advances 1/fps per frame."""

    def __init__(
        self,
        sessions: Sequence[Any],
        labels: Sequence[str],
        panel: tuple[int, int] = (560, 560),
        window: bool = True,
        realtime: bool = True,
        fps: int = 60,
    ) -> None:
        import pygame

        self.pg = pygame
        self.sessions, self.labels = list(sessions), list(labels)
        self.panel = panel
        size = (panel[0] * len(self.sessions), panel[1])
        if window:
            pygame.display.init()
            self.screen = pygame.display.set_mode(size)
            pygame.display.set_caption("DDMDAC sandbox | compare " + " vs ".join(self.labels))
        else:
            self.screen = pygame.Surface(size)
        self.window, self.realtime, self.fps_cap = window, realtime, fps
        self.clock = pygame.time.Clock()
        self.running, self.paused = True, False
        self.speed_index = SPEEDS.index(1.0)
        self.cursor = (0, 0)
        self._acc = 0.0
        self._step_request = 0
        self.frame_count = 0

    @property
    def dt(self) -> float:
        return float(self.sessions[0].scenario.dt)

    def run(self, frames: int | None = None, script: Script | None = None) -> int:
        """Until quit (or ``frames`` frames); ``script`` adds events per frame index. Returns the frames run."""
        pg = self.pg
        start = self.frame_count
        while self.running and (frames is None or self.frame_count - start < frames):
            k = self.frame_count - start
            events = frame_events(pg, script, k)
            self._handle_events(events)
            dt = self.clock.tick(self.fps_cap) / 1000.0 if self.realtime else 1.0 / (self.fps_cap or 60)
            self._update(dt)
            self._draw()
            self.frame_count += 1
        return self.frame_count - start

    def _panel_at(self, pos: Sequence[float]) -> tuple[int, tuple[float, float]] | None:
        """The panel under a window position and the world point there."""
        k = int(pos[0] // self.panel[0])
        if not 0 <= k < len(self.sessions):
            return None
        r = self.sessions[k].renderer(self.panel)
        return k, r.to_world((pos[0] - k * self.panel[0], pos[1]))

    def _handle_events(self, events: Sequence[Any]) -> None:
        pg = self.pg
        for ev in events:
            if ev.type == pg.QUIT:
                self.running = False
            elif ev.type in (pg.MOUSEMOTION, pg.MOUSEBUTTONDOWN):
                self.cursor = tuple(ev.pos)
                if ev.type == pg.MOUSEBUTTONDOWN and ev.button == 3:
                    self._kill_under_cursor()
            elif ev.type == pg.KEYDOWN:
                self._on_key(ev)

    def _on_key(self, ev: Any) -> None:
        pg = self.pg
        ch = getattr(ev, "unicode", "") or ""
        if ev.key in (pg.K_ESCAPE, pg.K_q):
            self.running = False
        elif ev.key == pg.K_SPACE:
            self.paused = not self.paused
        elif ch == "." or ev.key == pg.K_PERIOD:
            self.paused = True
            self._step_request += 1
        elif ch == "+" or ev.key in (pg.K_PLUS, pg.K_EQUALS, pg.K_KP_PLUS):
            self.speed_index = min(self.speed_index + 1, len(SPEEDS) - 1)
        elif ch == "-" or ev.key in (pg.K_MINUS, pg.K_KP_MINUS):
            self.speed_index = max(self.speed_index - 1, 0)
        elif ev.key == pg.K_r:
            for sb in self.sessions:
                sb.reset()
        elif ev.key == pg.K_k:
            self._kill_under_cursor()
        elif ev.key == pg.K_a:
            hit = self._panel_at(self.cursor)
            if hit is not None:
                for sb in self.sessions:
                    sb.add(hit[1])

    def _kill_under_cursor(self) -> None:
        hit = self._panel_at(self.cursor)
        if hit is None:
            return
        k, point = hit
        sb = self.sessions[k]
        name = sb.uav_at(point, max(1.8 * sb.scenario.body_radius, 12.0 / sb.renderer(self.panel).scale))
        if name is not None:
            for other in self.sessions:
                other.kill([name])

    def _update(self, dt: float) -> None:
        if self.paused:
            steps, self._step_request = self._step_request, 0
        else:
            self._acc += dt * SPEEDS[self.speed_index]
            steps = min(int(self._acc // self.dt), 4)  # too slow to keep up: drop time rather than spiral
            self._acc = 0.0 if steps == 4 else self._acc - steps * self.dt
        for _ in range(steps):
            for sb in self.sessions:
                sb.step()

    def _draw(self) -> None:
        for k, (sb, label) in enumerate(zip(self.sessions, self.labels, strict=True)):
            self.screen.blit(draw_captioned(sb, label, self.panel), (k * self.panel[0], 0))
        if self.window and self.pg.display.get_init() and self.pg.display.get_surface() is not None:
            self.pg.display.flip()
