"""Policies behind one interface, so the CLI, the viewer and eval can swap them.

A policy maps the env's current observations to one action per live agent.
``make_policy(name, env, actor=None)`` builds one by name.
"""

from __future__ import annotations

import functools
import importlib
from typing import Any, Protocol

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.world import STAY

#: the policies that fly a learned actor through a rule (the default actor unless ``--actor`` names one)
_RULED = (
    "learned-rally",
    "learned-links",
    "learned-compact",
    "learned-compact-small",
    "learned-sym",
    "learned-polish",
    "learned-hold",
    "learned-fill",
    "learned-relocate",
)
#: the policies that finish learned-sym's placement: name -> (module of agents, class)
FINISHERS = {
    "learned-polish": ("polish", "PolishedPolicy"),
    "learned-hold": ("polish", "HeldPolicy"),
    "learned-fill": ("polish", "FilledPolicy"),
    "learned-relocate": ("relocate", "RelocatedPolicy"),
}
POLICIES = ("learned", "mappo", "maddpg", "imitation", *_RULED, "lloyd", "lloyd-fine", "random", "idle")
#: The policies that fly a checkpoint given as ``--actor`` (the default actor without one).
ACTOR_POLICIES = ("learned", *_RULED)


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
    """Policy names for menus (the app's P), best first: every bundled actor once (``learned``, the
    default, first; a bundled file that is the default's copy is left out), then the baselines."""
    from .learned import BUNDLED

    default = _bytes(BUNDLED["learned"])
    return [n for n in POLICIES if n == "learned" or n not in BUNDLED or _bytes(BUNDLED[n]) != default]


@functools.cache
def _bytes(path: Any) -> bytes | None:
    """A bundled file's bytes, read once per process (menus and ``learned``'s label compare them)."""
    return path.read_bytes() if path.is_file() else None


def actor_for(name: str, actor: str | None) -> str | None:
    """``actor`` for a policy that flies a checkpoint, None for the others (the bundled files and the rules)."""
    return actor if name in ACTOR_POLICIES else None


def check_actor(names: list[str], actor: str | None) -> None:
    """Refuse ``--actor`` when none of the policies ``names`` flies a checkpoint."""
    from sandbox.core.errors import UserError

    if actor is not None and not set(names) & set(ACTOR_POLICIES):
        shown = ", ".join(repr(n) for n in names)
        raise UserError(f"--actor: only used with --policy {' or '.join(ACTOR_POLICIES)}, not {shown}")


def default_policy() -> str:
    """``learned-relocate``: the default bundled actor (assets/default_actor.pt) flown as the mean of its views
    under the square's eight symmetries (agents/symmetric.py), its comm links kept and held within 3r too while
    the swarm has at most 8 live UAVs (agents/links.py), and, once the swarm is one component at rest or its
    best coverage has stalled (then from where it was best, or from where it is when a jump would pay), every
    UAV moved up the gradient of the covered area, a disk that covers nothing of its own sent to the nearest
    gap (agents/polish.py), and the disk that covers least of its own jumped to where it adds most
    (agents/relocate.py); chosen by the rule registered in docs/training.md ("Keeping the links at flight
    time", "The 3r hold for small swarms only", "A westward drift", "Finishing the placement by gradient
    ascent", "Holding a patrolling swarm at its best placement", "Sending idle disks to the nearest gap" and
    "Jumping a disk out of a local maximum")."""
    return "learned-relocate"


def bundled_twin(name: str) -> str | None:
    """The other policy name whose bundled file is the same actor as ``name``'s (``learned`` -> ``mappo``
    when the default is the from-scratch actor), or None."""
    from .learned import BUNDLED

    if name not in BUNDLED or (mine := _bytes(BUNDLED[name])) is None:
        return None
    return next((n for n, p in BUNDLED.items() if n != name and _bytes(p) == mine), None)


def make_policy(name: str, env: CoverageEnv, actor: str | None = None, seed: int | None = None) -> Policy:
    """Build a policy by name; ``actor`` is a checkpoint path for ``learned`` (refused for the others)."""
    from sandbox.core.errors import UserError

    if name not in POLICIES:
        raise UserError(f"--policy: unknown policy {name!r} (choose from {', '.join(POLICIES)})")
    check_actor([name], actor)
    if name == "random":
        return RandomPolicy(seed)
    if name == "idle":
        return IdlePolicy()
    if name in ("lloyd", "lloyd-fine"):
        from .lloyd import LloydPolicy

        return LloydPolicy(fine=name == "lloyd-fine")
    from .learned import BUNDLED, LearnedPolicy

    if name == "learned-rally":  # a learned actor (the default unless ``actor``) with the scripted opening
        from .rally import RallyPolicy

        return RallyPolicy(LearnedPolicy.from_checkpoint(actor))
    if name in ("learned-links", "learned-compact", "learned-compact-small", "learned-sym"):  # a learned actor
        from .links import LinkKeptPolicy  # (the default unless ``actor``) that keeps its comm links (compact:
        from .symmetric import SymmetricPolicy  # each within 3r too; sym: averaged over the square's symmetries)

        inner = LearnedPolicy.from_checkpoint(actor)
        return LinkKeptPolicy(SymmetricPolicy(inner) if name == "learned-sym" else inner, name)
    if name in FINISHERS:  # learned-sym, then gradient ascent on its coverage once it settles (hold: or
        module, cls = FINISHERS[name]  # stalls; fill: idle disks sent to the gaps; relocate: jumps out of a
        finisher = getattr(importlib.import_module(f"agents.{module}"), cls)  # local maximum)
        return finisher(make_policy("learned-sym", env, actor))

    if name != "learned":  # a bundled actor, named on the HUD and in eval tables
        policy = LearnedPolicy.from_checkpoint(BUNDLED[name])
        policy.name = policy.label = name
        return policy
    policy = LearnedPolicy.from_checkpoint(actor)
    if actor is None and (twin := bundled_twin("learned")) is not None:
        policy.label = f"learned ({twin})"  # the HUD says which bundled actor the default is
    return policy
