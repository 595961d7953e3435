"""The scenario documents the scenario tests build: a valid base one, one-field edits, written as TOML."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import pytest

from sandbox import ScenarioError, parse_scenario
from sandbox.core.scenario_toml import toml_value

BASE: dict[str, Any] = {
    "name": "test",
    "description": "a valid scenario",
    "world": {"bounds": [-1.0, -1.0, 1.0, 1.0], "dt": 0.1},
    "agents": {"count": 3, "coverage_radius": 0.12, "comm_range": 0.5, "body_radius": 0.03, "spawn": "random"},
    "target": {"polygon": [[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]], "holes": [], "placement": "fixed"},
    "reward": {"collision_discount": 0.99},
    "episode": {"max_steps": 150},
    "events": [{"step": 5, "kill": ["uav_1"]}],
}


def toml_key(k: str) -> str:
    """A bare key where TOML allows one, else a quoted one."""
    return k if k and all(c.isalnum() or c in "_-" for c in k) else toml_value(k)


def to_toml(doc: dict[str, Any]) -> str:
    """A whole document: top-level keys with inline tables."""
    return "\n".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in doc.items()) + "\n"


def changed(edit: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    doc = copy.deepcopy(BASE)
    edit(doc)
    return doc


def error_for(doc: dict[str, Any], source: str = "bad.toml") -> str:
    """The one-line message parse_scenario gives for ``doc`` (fails if it parses)."""
    with pytest.raises(ScenarioError) as info:
        parse_scenario(to_toml(doc), source)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(f"{source}: ")
    return msg
