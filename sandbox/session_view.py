"""What a :class:`~sandbox.session.Session` shows: frames drawn off-screen, plots, recovery figures."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np


class SessionView:
    """Drawing, plotting and recovery figures for a Session (``env``, ``scenario``, ``history``, ``kills``, ...)."""

    env: Any
    scenario: Any
    seed: int
    history: list[dict[str, float]]
    _renderers: dict[tuple[int, int], Any]
    kills: list[tuple[int, tuple[str, ...]]]
    policy_name: str
    t: int
    _edits_at: set[int]

    metrics: Any  # Session.metrics

    def recovery(self, fraction: float = 0.9) -> dict[str, Any] | None:
        """How the swarm recovered from the first fault so far (:func:`sandbox.core.recovery.recovery`), or None.

        The fault is the first failure or injected fault of the run, scheduled or made here."""
        from .core.recovery import coverage_limit, recovery

        moments = [(t, True) for t, _ in self.env.fired] + [(t, False) for t in self._edits_at]
        if not moments:  # a fault process running from its start is the background events happen in
            moments = [(f.start, True) for f in self.scenario.faults if f.start <= self.t]
        if not moments:
            return None
        step, scheduled = min(moments)
        before = self.env.history[step]["connected_coverage"]
        # history[t] is the state first reached at t: after scheduled events at t, before edits made there
        start = step if scheduled else step + 1
        if start > self.t:
            return None
        cov = [m["connected_coverage"] for m in self.history]
        comp = [m["components"] for m in self.history]
        limit = coverage_limit(self.metrics()["alive"], self.scenario.coverage_radius, self.env.target_area)
        r = recovery(cov, comp, start, before, limit, fraction)
        for key in ("time_to_reconnect", "time_to_recover"):
            if r[key] is not None:
                r[key] += start - step
        return {"fault_step": step, **r}

    def renderer(self, size: tuple[int, int] = (480, 480)) -> Any:
        """A cached off-screen :class:`Renderer` of this size."""
        key = (int(size[0]), int(size[1]))
        r = self._renderers.get(key)
        if r is None:
            from .viewer.render import Renderer

            r = self._renderers[key] = Renderer(self.scenario.bounds, size=key)
        return r

    def state(self) -> dict[str, Any]:
        """What the renderer draws: ``env.state_arrays()`` plus the faults active now (failed links,
        jam and wind zones), so frames and GIFs show them as the app does."""
        from .viewer.overlays import studio_state

        return studio_state(self.env)

    def draw(self, surface: Any, renderer: Any, positions: np.ndarray | None = None, fps: float | None = None) -> None:
        """Draw the current state onto a pygame Surface."""
        renderer.draw(
            surface, self.state(), positions=positions, policy=self.policy_name, fps=fps, title=self.scenario.name
        )

    def frame(self, size: tuple[int, int] = (480, 480)) -> np.ndarray:
        """The current state drawn off-screen, as an ``(H, W, 3)`` uint8 array."""
        from .viewer.render import surface_to_array

        r = self.renderer(size)
        self.draw(r.surface, r)
        return surface_to_array(r.surface)

    def plot(
        self, path: str | os.PathLike[str], kill_steps: Iterable[int] | None = None, title: str | None = None
    ) -> Path:
        """Coverage over time as a PNG, failure steps marked; written atomically.

        After a fault it also draws lambda_2 (the comm graph's algebraic connectivity) and the
        point where coverage recovered (:meth:`Session.recovery`)."""
        from .plots import coverage_plot, recovery_plot

        if kill_steps is None:
            marks = [(s, ", ".join(n)) for s, n in self.kills]
        else:
            marks = [(int(s), "") for s in kill_steps]
        title = title or f"{self.scenario.name} | {self.policy_name} | seed {self.seed}"
        rec = self.recovery()
        if rec is None:
            return coverage_plot(path, self.history, marks, title)
        faults = [(t, d) for t, d in self.env.fired if not d.split(": ", 1)[-1].startswith("kill")]
        faults += [(f.start, f.kind) for f in self.scenario.faults if f.start <= self.t]
        took = rec["time_to_recover"]
        return recovery_plot(
            path,
            [m["connected_coverage"] for m in self.history],
            [m["lambda2"] for m in self.history],
            [(s, f"kill {label}") for s, label in marks] + faults,
            recovered_at=rec["fault_step"] + took if took is not None else None,
            title=title,
        )
