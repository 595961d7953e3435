"""Policies behind one interface, so the CLI, the viewer and eval can swap them.

A policy maps the env's current observations to one action per live agent.
``make_policy(name, env, actor=None)`` builds one by name.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.world import STAY

#: The bundled actor that ``learned`` flies when no checkpoint is given.
DEFAULT_ACTOR = Path(__file__).resolve().parent.parent / "assets" / "default_actor.pt"

POLICIES = ("learned", "lloyd", "lloyd-fine", "random", "idle")


class Policy(Protocol):
    name: str

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None: ...

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]: ...


class RandomPolicy:
    """Uniform random actions from a seeded generator of its own."""

    name = "random"

    def __init__(self, seed: int | None = None) -> None:
        self._rng = np.random.default_rng(seed)

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        if seed is not None:
            self._rng = np.random.default_rng(seed + 7919)

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        if env.continuous:
            return {a: self._rng.uniform(-1, 1, size=2).astype(np.float32) for a in env.agents}
        return {a: int(self._rng.integers(5)) for a in env.agents}


class IdlePolicy:
    """Every UAV stays where it is: the do-nothing baseline."""

    name = "idle"

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        pass

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        if env.continuous:
            return {a: np.zeros(2, dtype=np.float32) for a in env.agents}
        return {a: STAY for a in env.agents}


def available_policies() -> list[str]:
    """Policy names that can be built in this checkout, best first (``learned`` needs the bundled actor)."""
    names = ["learned"] if DEFAULT_ACTOR.is_file() else []
    return names + ["lloyd", "lloyd-fine", "random", "idle"]


def default_policy() -> str:
    """``learned`` with the bundled actor if it exists, else ``lloyd``."""
    return available_policies()[0]


def make_policy(name: str, env: CoverageEnv, actor: str | None = None, seed: int | None = None) -> Policy:
    """Build a policy by name; ``actor`` is a checkpoint path for ``learned``."""
    from sandbox.core.errors import UserError

    if name == "random":
        return RandomPolicy(seed)
    if name == "idle":
        return IdlePolicy()
    if name in ("lloyd", "lloyd-fine"):
        from .lloyd import LloydPolicy

        return LloydPolicy(fine=name == "lloyd-fine")
    if name == "learned":
        from .maddpg import LearnedPolicy

        return LearnedPolicy.from_checkpoint(actor, env)
    raise UserError(f"--policy: unknown policy {name!r} (choose from {', '.join(POLICIES)})")
