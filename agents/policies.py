"""Policies behind one interface, so the CLI, the viewer and eval can swap them.

A policy maps the env's current observations to one action per live agent.
``make_policy(name, env, actor=None)`` builds one by name.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.world import STAY

POLICIES = ("learned", "mappo", "lloyd", "lloyd-fine", "random", "idle")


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
    """Policy names, best first: the bundled actor (``learned``) ships with the package."""
    return list(POLICIES)


def default_policy() -> str:
    """``learned``: the bundled actor, a student of ``lloyd-fine`` fine-tuned with MADDPG."""
    return POLICIES[0]


def make_policy(name: str, env: CoverageEnv, actor: str | None = None, seed: int | None = None) -> Policy:
    """Build a policy by name; ``actor`` is a checkpoint path for ``learned`` (refused for the others)."""
    from sandbox.core.errors import UserError

    if name not in POLICIES:
        raise UserError(f"--policy: unknown policy {name!r} (choose from {', '.join(POLICIES)})")
    if actor is not None and name != "learned":  # "mappo" is one bundled file
        raise UserError(f"--actor: only used with --policy learned, not {name!r}")
    if name == "random":
        return RandomPolicy(seed)
    if name == "idle":
        return IdlePolicy()
    if name in ("lloyd", "lloyd-fine"):
        from .lloyd import LloydPolicy

        return LloydPolicy(fine=name == "lloyd-fine")
    from .learned import SCRATCH_ACTOR, LearnedPolicy

    if name == "mappo":
        policy = LearnedPolicy.from_checkpoint(SCRATCH_ACTOR)
        policy.name = "mappo"  # the bundled from-scratch MAPPO actor, named on the HUD and in eval tables
        return policy
    return LearnedPolicy.from_checkpoint(actor)
