"""DDMDAC sandbox: a pymunk world, scenario files and the paper's coverage reward.

Importing the package is cheap: the names below load their modules (pymunk,
shapely, pettingzoo) on first use.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "ACTIONS": "sandbox.core.world",
    "STAY": "sandbox.core.world",
    "OBS_LAYOUT": "sandbox.core.env",
    "OBS_LAYOUT_ID": "sandbox.core.env",
    "OBS_SIZE": "sandbox.core.env",
    "CoverageEnv": "sandbox.pz_env",
    "parallel_env": "sandbox.pz_env",
    "env": "sandbox.pz_env",
    "Event": "sandbox.core.scenario",
    "Scenario": "sandbox.core.scenario",
    "ScenarioError": "sandbox.core.scenario",
    "load_scenario": "sandbox.core.scenario",
    "parse_scenario": "sandbox.core.scenario",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sandbox' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
