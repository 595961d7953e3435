"""The target editor behind ``python main.py edit``: draw a scenario's target with the mouse, then run it.

Edit mode: a left click on empty ground adds a vertex to the polygon being
drawn and Enter closes it; the first closed polygon is the outer boundary,
each later one a hole inside it. Dragging a vertex moves it, a right click
on a vertex deletes it, Shift+left-drag or a middle-drag translates the
whole target (kept inside the world's bounds). Ctrl+S checks the edited
scenario exactly as ``check`` does (it is written to TOML and parsed back
with :func:`~sandbox.core.scenario.parse_scenario`) and saves that text to
the output file atomically; a problem is one on-screen message and the file
stays as it was.

Tab switches to run mode: a :class:`~sandbox.session.Session` on the edited
scenario in an :class:`~sandbox.viewer.app.App`. The editor keeps its own
loop and hands the App one frame at a time (``App.run(frames=1,
script=...)`` with the events the editor took off the queue), so it sees
Tab and Esc first: both come back to the editor, the window's close button
quits. The App's own keys work as in ``play``.

The CLI passes the policies in (name -> function of the env); the viewer
never imports ``agents``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..core.errors import UserError
from ..core.scenario import Scenario, parse_scenario
from ..core.scenario_fields import ScenarioError
from ..core.scenario_toml import scenario_to_toml
from ..files import atomic_write_bytes
from .editor_sketch import Point, Ref, Sketch
from .scripted import Script, frame_events

#: The help overlay: (keys, what they do).
EDIT_HELP: tuple[tuple[str, str], ...] = (
    ("left-click", "add a vertex to the polygon being drawn"),
    ("Enter", "close it: the first is the boundary, later ones holes"),
    ("Backspace", "remove the last vertex drawn"),
    ("drag a vertex", "move it"),
    ("right-click", "delete the vertex under the cursor"),
    ("Delete", "remove the hole under the cursor"),
    ("Shift+drag", "move the whole target (or middle-drag)"),
    ("Ctrl+S", "check and save to the output file"),
    ("Tab", "run the edited scenario / back to the editor"),
    ("H or ?", "this help"),
    ("Esc", "drop the polygon being drawn, else quit"),
)
#: How close (pixels) the cursor must be to a vertex to grab or delete it.
PICK_PX = 9.0
#: Frames a message stays up: notes, and problems (longer, they need reading).
NOTE_FRAMES, PROBLEM_FRAMES = 150, 600


class Editor:
    """Edits ``scenario``'s target and saves it to ``out``; Tab runs it with ``policies`` (the first one).

    ``keep_target=False`` starts from an empty field (the scenario gives the
    world, the swarm and the episode). ``window``, ``realtime`` and ``fps``
    mean what they mean for :class:`~sandbox.viewer.app.App`.
    """

    def __init__(
        self,
        scenario: Scenario,
        out: str | os.PathLike[str],
        policies: Mapping[str, Callable[[Any], Any]],
        *,
        keep_target: bool = True,
        seed: int = 0,
        size: tuple[int, int] = (800, 800),
        window: bool = True,
        realtime: bool = True,
        fps: int = 60,
        out_dir: str | os.PathLike[str] = ".",
    ) -> None:
        from .render import Renderer, pygame

        if not policies:
            raise ValueError("policies: give at least one (name -> function of the env)")
        self.pg = pygame
        self.base = scenario
        self.out = Path(out)
        self.policies = dict(policies)
        self.seed = seed
        self.window = window
        self.realtime = realtime
        self.fps_cap = fps
        self.out_dir = Path(out_dir)
        self.title = f"DDMDAC target editor | {scenario.name} -> {self.out}"
        self.renderer = Renderer(scenario.bounds, size=size, window=window, title=self.title)
        xmin, ymin, xmax, ymax = scenario.bounds
        digits = max(0, 4 - math.floor(math.log10(max(xmax - xmin, ymax - ymin))))  # well under a pixel
        self.sketch = Sketch(scenario.target if keep_target else (), scenario.holes, digits=digits)
        self.clock = pygame.time.Clock()
        self.running = True
        self.mode = "edit"
        self.app: Any = None  # the App of run mode, while it is on
        self.show_help = False
        self.help = EDIT_HELP  # what the overlay lists
        self.dirty = False  # edited since the last save
        self.quit_armed = False  # Esc once with unsaved edits: a second Esc quits
        self.cursor: tuple[float, float] = (size[0] / 2, size[1] / 2)
        self.dragging: Ref | None = None
        self.moving: tuple[Point, list[list[Point]]] | None = None  # translation: start point, rings then
        self.message: tuple[str, bool, int] | None = None  # text, is a problem, last frame
        self.frame_count = 0
        self.saved: Scenario | None = None  # the scenario last written to ``out``

    # -- small helpers ------------------------------------------------------------------------
    def surface(self) -> Any:
        """The surface edit mode draws on: the window's, or the renderer's off-screen one."""
        pg = self.pg
        if self.window and pg.display.get_init() and pg.display.get_surface() is not None:
            return pg.display.get_surface()
        return self.renderer.surface

    def say(self, text: str, problem: bool = False) -> None:
        """Show one message (the newest replaces the last); problems stay up longer and in red."""
        self.message = (text, problem, self.frame_count + (PROBLEM_FRAMES if problem else NOTE_FRAMES))

    def cursor_world(self) -> Point:
        return self.renderer.to_world(self.cursor)

    def _clamped(self, p: Point) -> Point:
        xmin, ymin, xmax, ymax = self.base.bounds
        return (min(max(p[0], xmin), xmax), min(max(p[1], ymin), ymax))

    def hovered(self) -> Ref | None:
        """The vertex under the cursor, if any."""
        return self.sketch.pick(self.cursor_world(), PICK_PX / self.renderer.scale)

    def _changed(self) -> None:
        self.dirty = True
        self.quit_armed = False

    # -- the loop ---------------------------------------------------------------------------
    def run(self, frames: int | None = None, script: Script | None = None) -> int:
        """Run until quit (or ``frames`` frames, in either mode); ``script`` adds events per frame index.

        Returns the number of frames run.
        """
        pg = self.pg
        start = self.frame_count
        while self.running and (frames is None or self.frame_count - start < frames):
            k = self.frame_count - start
            events = frame_events(pg, script, k)
            if self.mode == "run":
                self._run_frame(events)
            else:
                self._handle_events(events)
                if self.realtime:
                    self.clock.tick(self.fps_cap)
                if self.mode == "edit":
                    self._draw()
            self.frame_count += 1
        return self.frame_count - start

    def _run_frame(self, events: Sequence[Any]) -> None:
        """One frame of run mode: Tab/Esc back to the editor, the window's close quits, the rest to the App."""
        pg = self.pg
        rest = []
        for ev in events:
            if ev.type == pg.QUIT:
                self.running = False
            elif ev.type == pg.KEYDOWN and ev.key in (pg.K_TAB, pg.K_ESCAPE):
                self.leave_run_mode()
                return
            else:
                rest.append(ev)
        if not self.running:
            self.leave_run_mode()
            return
        self.app.run(frames=1, script={0: rest})
        if not self.app.running:  # the App's own quit keys (Q) also come back here
            self.leave_run_mode()

    # -- run mode -------------------------------------------------------------------------------
    def enter_run_mode(self) -> bool:
        """Check the edited scenario and start run mode on it; False (and a message) if it is not valid."""
        from ..session import Session
        from .app import App

        try:
            scenario, _ = self.edited()
        except UserError as exc:
            self.say(f"cannot run: {_problem(exc)}", problem=True)
            return False
        first = next(iter(self.policies.values()))
        session = Session(scenario, policy=first, seed=self.seed, reward_path="exact")
        self.app = App(
            session,
            policies=self.policies,
            size=self.renderer.size,
            window=self.window,
            realtime=self.realtime,
            fps=self.fps_cap,
            out_dir=self.out_dir,
        )
        self.app.say("run mode: Tab or Esc returns to the editor", 240)
        self.mode = "run"
        self.dragging = self.moving = None
        return True

    def leave_run_mode(self) -> None:
        """Back to the editor (the App's recording, if any, is written first); the window stays open."""
        app, self.app = self.app, None
        self.mode = "edit"
        if app is not None and getattr(app, "recording", None) is not None:
            app.stop_recording()
        pg = self.pg
        if self.window and pg.display.get_init() and pg.display.get_surface() is not None:
            self.renderer.resize(pg.display.get_surface().get_size())  # the App may have resized the window
            pg.display.set_caption(self.title)

    # -- the edited scenario ------------------------------------------------------------------
    def edited(self) -> tuple[Scenario, str]:
        """The edited scenario, checked as ``check`` checks a file, and its TOML text; UserError if invalid."""
        if self.sketch.draft:
            raise UserError("finish the polygon being drawn first (Enter), or drop it (Esc)")
        if not self.sketch.rings:
            raise UserError("there is no target yet: click its corners on the field, then press Enter")
        draft = dataclasses.replace(
            self.base, target=self.sketch.outer(), holes=self.sketch.holes(), source=str(self.out)
        )
        text = scenario_to_toml(draft)
        return parse_scenario(text, str(self.out)), text

    def save(self) -> Path | None:
        """Ctrl+S: check the edited scenario and write it to ``out`` atomically; None (and a message) if not."""
        try:
            scenario, text = self.edited()
        except UserError as exc:
            self.say(f"not saved: {_problem(exc)}", problem=True)
            return None
        try:
            atomic_write_bytes(self.out, text.encode("utf-8"))
        except OSError as exc:
            self.say(f"not saved: cannot write {self.out}: {exc.strerror or exc}", problem=True)
            return None
        self.saved = scenario
        self.dirty = self.quit_armed = False
        n = len(scenario.holes)
        self.say(f"saved {self.out}: boundary of {len(scenario.target)} vertices, {n} hole{'s' * (n != 1)}")
        return self.out

    # -- events -------------------------------------------------------------------------------
    def _handle_events(self, events: Sequence[Any]) -> None:
        pg = self.pg
        for ev in events:
            if self.mode != "edit":  # Tab switched to run mode: the App gets the next frame's events
                break
            if ev.type == pg.QUIT:
                self.running = False
            elif ev.type == pg.VIDEORESIZE:
                self.renderer.resize((ev.w, ev.h))
            elif ev.type == pg.MOUSEMOTION:
                self.cursor = tuple(ev.pos)
                self._follow_cursor()
            elif ev.type == pg.MOUSEBUTTONDOWN:
                self.cursor = tuple(ev.pos)
                self._press(ev.button)
            elif ev.type == pg.MOUSEBUTTONUP:
                self.cursor = tuple(ev.pos)
                self._follow_cursor()
                self.dragging = self.moving = None
            elif ev.type == pg.KEYDOWN:
                self._on_key(ev)

    def _press(self, button: int) -> None:
        pg = self.pg
        shift = bool(pg.key.get_mods() & pg.KMOD_SHIFT)
        if button == 2 or (button == 1 and shift):
            if self.sketch.rings:
                self.moving = (self.cursor_world(), self.sketch.copy_rings())
            else:
                self.say("there is no target to move yet", problem=True)
        elif button == 1:
            ref = self.hovered()
            if ref is not None:
                self.dragging = ref
                return
            p = self.cursor_world()
            if self._clamped(p) != p:
                self.say("that point is outside the world's bounds", problem=True)
                return
            self.sketch.add(p)
            self._changed()
        elif button == 3:
            ref = self.hovered()
            if ref is None:
                return
            try:
                self.say(self.sketch.delete(ref))
            except UserError as exc:
                self.say(str(exc), problem=True)
                return
            self._changed()

    def _follow_cursor(self) -> None:
        """Move the grabbed vertex, or the whole target, to where the cursor is now."""
        if self.dragging is not None:
            self.sketch.move(self.dragging, self._clamped(self.cursor_world()))
            self._changed()
        elif self.moving is not None:
            (x0, y0), rings = self.moving
            x, y = self.cursor_world()
            self.sketch.translate_from(rings, (x - x0, y - y0), self.base.bounds)
            self._changed()

    def _on_key(self, ev: Any) -> None:
        pg = self.pg
        key, ch = ev.key, getattr(ev, "unicode", "") or ""
        mod = getattr(ev, "mod", 0) | pg.key.get_mods()
        if key == pg.K_s and mod & (pg.KMOD_CTRL | pg.KMOD_META):
            self.save()
        elif key in (pg.K_RETURN, pg.K_KP_ENTER):
            self._close_draft()
        elif key == pg.K_TAB:
            self.enter_run_mode()
        elif key == pg.K_BACKSPACE:
            if self.sketch.draft:
                self.sketch.draft.pop()
                self._changed()
        elif key == pg.K_DELETE:
            self._delete_hole()
        elif ch in ("h", "H", "?") or key == pg.K_h:
            self.show_help = not self.show_help
        elif key == pg.K_ESCAPE:
            self._escape()

    def _close_draft(self) -> None:
        try:
            self.say(self.sketch.close())
        except UserError as exc:
            self.say(str(exc), problem=True)
            return
        self._changed()

    def _delete_hole(self) -> None:
        i = self.sketch.hole_at(self.cursor_world())
        if i is None:
            self.say("Delete removes a hole: put the cursor inside one", problem=True)
            return
        del self.sketch.rings[i]
        self.sketch.touch()
        self._changed()
        self.say(f"removed hole {i}")

    def _escape(self) -> None:
        if self.show_help:
            self.show_help = False
        elif self.sketch.draft:
            self.sketch.draft.clear()
            self.sketch.touch()
            self.say("dropped the polygon being drawn")
        elif self.dirty and not self.quit_armed:
            self.quit_armed = True
            self.say("unsaved edits: Esc again quits without saving, Ctrl+S saves", problem=True)
        else:
            self.running = False

    # -- drawing ----------------------------------------------------------------------------------
    def _draw(self) -> None:
        from .editor_draw import draw_editor

        surf = self.surface()
        if surf.get_size() != self.renderer.size:
            self.renderer.resize(surf.get_size())
        draw_editor(self, surf)
        pg = self.pg
        if self.window and pg.display.get_init() and pg.display.get_surface() is not None:
            pg.display.flip()

    def close(self) -> None:
        """Leave run mode if it is on, and close the window."""
        if self.app is not None:
            self.leave_run_mode()
        self.renderer.close()


def _problem(exc: UserError) -> str:
    """A scenario problem without the file name in front (the file is the one being edited)."""
    if isinstance(exc, ScenarioError):
        return f"{exc.key}: {exc.problem}" if exc.key else exc.problem
    return str(exc)


__all__ = ["EDIT_HELP", "Editor"]
