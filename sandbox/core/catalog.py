"""The shipped scenarios: resolving a name such as ``paper-exp1-n8`` to its file."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import UserError
from .scenario import Scenario, load_scenario

SCENARIO_DIR = Path(__file__).resolve().parents[2] / "scenarios"
DEFAULT_SCENARIO = SCENARIO_DIR / "default.toml"


def shipped_names() -> list[str]:
    """Names of the scenario files in ``scenarios/``, sorted."""
    return sorted(q.stem for q in SCENARIO_DIR.glob("*.toml"))


def resolve_scenario(arg: str | os.PathLike[str] | None) -> Path:
    """A path, or a shipped scenario's name (``paper-exp1-n8``); None is the default scenario."""
    if arg is None:
        return DEFAULT_SCENARIO
    text = str(arg)
    p = Path(text)
    if p.exists() or p.suffix == ".toml" or "/" in text:
        return p
    named = SCENARIO_DIR / f"{text}.toml"
    if named.exists():
        return named
    raise UserError(f"{text}: no such scenario file or shipped scenario (shipped: {', '.join(shipped_names())})")


def load(arg: str | os.PathLike[str] | Scenario | None) -> Scenario:
    """A scenario from a path, a shipped name or a Scenario (returned as it is)."""
    if isinstance(arg, Scenario):
        return arg
    return load_scenario(resolve_scenario(arg))
