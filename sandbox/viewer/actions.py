"""What the app's keys, mouse and buttons do to the run (a mixin of :class:`~sandbox.viewer.app.App`).

Every change goes through the Session's API, so it is logged in the run:
acting at a past step forks it (the Session drops the old future).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..core.errors import UserError
from ..files import atomic_write
from . import classroom
from .media import GifRecording

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
MAX_RECORDING = 900
RECORD_SIZE = (480, 480)


class Actions:
    """Needs the App's ``sb``, ``pg``, ``renderer``, ``policies``, ``out_dir`` and its cursor and state fields."""

    sb: Any
    pg: Any
    renderer: Any
    policies: dict[str, Any]
    out_dir: Path

    # -- time -----------------------------------------------------------------
    @property
    def speed(self) -> float:
        return SPEEDS[self.speed_index]

    def toggle_pause(self) -> None:
        self.paused = not self.paused
        self._acc = 0.0
        self.say("paused: Right / Left step, Space resumes" if self.paused else "running", 90)

    def step_once(self) -> None:
        """One step forward: the recorded one if the branch goes on, else a new one (pauses first)."""
        self.paused = True
        self._step_request += 1

    def step_back(self) -> None:
        self.paused = True
        self.request_seek(max(0, self.sb.t + self._step_request - 1))
        self._step_request = 0

    def request_seek(self, t: int) -> None:
        """Go to step ``t`` of the recorded branch at the next update (the run pauses)."""
        self.paused = True
        self._step_request = 0
        self._seek_to = int(min(max(t, 0), self.sb.length))

    def set_speed(self, speed: float) -> None:
        self.speed_index = SPEEDS.index(speed)
        self.say(f"speed {self.speed:g}x", 60)

    def nudge_speed(self, k: int) -> None:
        self.set_speed(SPEEDS[min(max(self.speed_index + k, 0), len(SPEEDS) - 1)])

    # -- panels -------------------------------------------------------------------
    def toggle_help(self) -> None:
        self.show_help = not self.show_help

    def toggle_plot(self) -> None:
        self.show_plot = not self.show_plot

    def toggle_legend(self) -> None:
        self.show_legend = not self.show_legend

    # -- the swarm --------------------------------------------------------------------
    def kill_under_cursor(self) -> None:
        name = self.uav_under_cursor()
        if name is None:
            return
        if name == self.dragging:
            self.dragging = None
        self.sb.kill([name])
        self._sync_positions()
        self.say(f"killed {name}", 90)

    def add_at_cursor(self) -> None:
        x, y = self.cursor_world()
        xmin, ymin, xmax, ymax = self.scenario.bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return
        name = self.sb.add((x, y))
        self._sync_positions()
        self.say(f"added {name}", 90)

    def reset_run(self) -> None:
        self.dragging = self.pressed = None
        self.sb.reset()
        self._acc = 0.0
        self._sync_positions()
        self.say("reset", 60)

    def cycle_policy(self) -> None:
        names = list(self.policies)
        i = names.index(self.sb.policy_name) if self.sb.policy_name in names else -1
        for k in range(1, len(names) + 1):
            name = names[(i + k) % len(names)]
            try:
                self.sb.set_policy(self.policies[name])
            except UserError as exc:
                self.say(str(exc))
                continue
            self.say(f"policy {getattr(self.sb.policy, 'label', name)}", 90)
            return

    # -- new sessions -----------------------------------------------------------------
    def _policy_arg(self) -> Any:
        """What a new Session flies: the menu's builder of the current policy, else the policy object."""
        return self.policies.get(self.sb.policy_name, self.sb.policy)

    def replace_session(self, session: Any, compare: bool = False) -> None:
        """Fly ``session`` from now on (another scenario or other ranges); ``compare`` keeps the old run on
        the plot as the branch before the fork."""
        ghost = list(self.studio.branch.update(self.sb)) if compare else ()
        self.sb = session
        self.scenario = session.scenario
        self.dragging = self.pressed = self.selected = None
        self._seek_to = None
        self.renderer.set_bounds(session.scenario.bounds)
        self.studio.branch.reset(ghost)
        self._inspection = None
        self._sync_positions()

    def change_range(self, field: str, direction: int) -> None:
        """Comm range or coverage radius one step up or down, from the current step on (a fork)."""
        step = classroom.COMM_STEP if field == "comm_range" else classroom.RADIUS_STEP
        value = round(float(getattr(self.scenario, field)) + direction * step, 4)
        if value <= 0:
            return
        try:
            fresh = classroom.rebuilt(self.sb, self._policy_arg(), **{field: value})
        except (UserError, ValueError, KeyError) as exc:
            self.say(f"{field}: {exc}")
            return
        selected = self.selected
        self.replace_session(fresh, compare=True)
        self.selected = selected if selected in fresh.env.possible_agents else None  # the same swarm
        self.say(f"{'comm range' if field == 'comm_range' else 'coverage radius'} {value:g}", 90)

    def cycle_scenario(self, direction: int) -> None:
        from ..session import Session

        try:
            name = classroom.next_scenario(Path(str(self.scenario.source)).stem, direction)
            scenario = classroom.load_shipped(name)
            fresh = Session(scenario, policy=self._policy_arg(), seed=self.sb.seed, reward_path=self.sb.reward_path)
        except UserError as exc:
            self.say(str(exc))
            return
        self.replace_session(fresh)
        if self.window and self.pg.display.get_init():
            self.pg.display.set_caption(f"DDMDAC sandbox | {scenario.name}")
        self.say(f"scenario {scenario.name}", 120)

    # -- files ----------------------------------------------------------------------------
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

    def save_run(self) -> Path | None:
        """Save the run (scenario, seed, policy, actions, edits) as JSON in ``out_dir``."""
        try:
            path = self.sb.save(self._next_free("ddmdac-run", ".json"))
        except (OSError, UserError) as exc:
            self.say(f"saving the run failed: {exc}")
            return None
        self.say(f"saved {path} (play --load opens it)", 150)
        return path

    def toggle_recording(self) -> None:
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
