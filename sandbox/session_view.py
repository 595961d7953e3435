"""What a :class:`~sandbox.session.Session` shows: frames drawn off-screen and coverage plots."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np


class SessionView:
    """Drawing and plotting for a Session (``env``, ``scenario``, ``history``, ``kills``, ``policy_name``)."""

    env: Any
    scenario: Any
    seed: int
    history: list[dict[str, float]]
    _renderers: dict[tuple[int, int], Any]

    def renderer(self, size: tuple[int, int] = (480, 480)) -> Any:
        """A cached off-screen :class:`Renderer` of this size."""
        key = (int(size[0]), int(size[1]))
        r = self._renderers.get(key)
        if r is None:
            from .viewer.render import Renderer

            r = self._renderers[key] = Renderer(self.scenario.bounds, size=key)
        return r

    def state(self) -> dict[str, Any]:
        """``env.state_arrays()``: what the renderer draws."""
        return self.env.state_arrays()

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
        """Coverage over time as a PNG, failure steps marked; written atomically."""
        from .plots import coverage_plot

        if kill_steps is None:
            marks = [(s, ", ".join(n)) for s, n in self.kills]
        else:
            marks = [(int(s), "") for s in kill_steps]
        title = title or f"{self.scenario.name} | {self.policy_name} | seed {self.seed}"
        return coverage_plot(path, self.history, marks, title)
