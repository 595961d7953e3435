"""The PettingZoo-facing env: the core simulation plus drawing, and PettingZoo's constructors.

``parallel_env(scenario="default", **kwargs)`` and ``env(...)`` (the AEC form)
follow PettingZoo's module-level convention; ``CoverageEnv`` is the class.
"""

from __future__ import annotations

import os
from typing import Any

from .core import env as core_env
from .core.catalog import load
from .core.scenario import Scenario


class CoverageEnv(core_env.CoverageEnv):
    """:class:`sandbox.core.env.CoverageEnv` whose ``render()`` draws with the pygame viewer."""

    def make_renderer(self) -> Any:
        from .viewer.render import Renderer  # pygame is only imported when drawing

        return Renderer(self.scenario.bounds, size=(480, 480), window=self.render_mode == "human")


def parallel_env(scenario: str | os.PathLike[str] | Scenario = "default", **kwargs: Any) -> CoverageEnv:
    """A :class:`CoverageEnv` for a scenario path, shipped name or Scenario (PettingZoo's ``parallel_env()``)."""
    return CoverageEnv(load(scenario), **kwargs)


def env(scenario: str | os.PathLike[str] | Scenario = "default", **kwargs: Any) -> Any:
    """The AEC form of :func:`parallel_env`, through PettingZoo's conversion."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(scenario, **kwargs))
