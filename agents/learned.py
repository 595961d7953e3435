"""The ``learned`` policy: a trained shared actor flown deterministically (its softmax, no noise)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from sandbox.core.env import CoverageEnv
from sandbox.core.errors import UserError
from sandbox.core.world import ACTIONS

from .checkpoint import load_actor
from .maddpg import SIXTH_STEP, Actor

ASSETS = Path(__file__).resolve().parent.parent / "assets"
#: The bundled actor trained from scratch with MAPPO (no demonstrations, no teacher); the ``mappo`` policy.
SCRATCH_ACTOR = ASSETS / "scratch_actor.pt"
#: The bundled behaviour-cloning and DAgger student of ``lloyd-fine``, fine-tuned with MADDPG and a BC
#: term (docs/training.md); the ``imitation`` policy.
IMITATION_ACTOR = ASSETS / "imitation_actor.pt"
#: The bundled actor trained from scratch with MADDPG (the paper's learner) on the difference reward; the
#: ``maddpg`` policy.
MADDPG_ACTOR = ASSETS / "maddpg_actor.pt"
#: What ``learned`` flies when no checkpoint is given: the actor that does best on the held-out sets by
#: the rule registered in docs/training.md (README, "Which actor is learned"): today ZI 1500, the
#: from-scratch MAPPO actor continued with ``lloyd-fine``'s labels in swarms that could cover the whole target.
DEFAULT_ACTOR = ASSETS / "default_actor.pt"
#: Policy name -> the bundled actor file it flies.
BUNDLED = {"learned": DEFAULT_ACTOR, "mappo": SCRATCH_ACTOR, "maddpg": MADDPG_ACTOR, "imitation": IMITATION_ACTOR}


class LearnedPolicy:
    """Executes a trained shared actor: deterministic softmax weights -> thrust."""

    name = "learned"

    def __init__(self, actor: Actor, meta: dict[str, Any] | None = None, source: str = "") -> None:
        self.actor, self.meta, self.source = actor, meta or {}, source
        self.label = self.name  # what the HUD shows; make_policy adds which bundled actor ``learned`` is

    @classmethod
    def from_checkpoint(cls, path: str | Path | None) -> LearnedPolicy:
        """Load ``path``, or the bundled actor when None."""
        path = DEFAULT_ACTOR if path is None else Path(path)
        if not path.is_file():
            raise UserError(f"{path}: actor checkpoint not found")
        actor, meta = load_actor(path)
        # a net this small runs fastest on one thread: more only add synchronisation (the app at
        # 100 UAVs spent 21 ms a step in two-thread forwards on a busy 2-core machine)
        torch.set_num_threads(1)
        return cls(actor, meta, str(path))

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        pass

    @torch.no_grad()
    def weights(self, obs: np.ndarray) -> np.ndarray:
        """The weights the actor flies over its actions (five, or six with a sixth step) for each row of ``obs``."""
        return self.actor.flown_weights(torch.from_numpy(np.asarray(obs, dtype=np.float32))).numpy()

    def action_labels(self) -> tuple[str, ...]:
        """The names of the actions :meth:`weights` weighs, in its column order."""
        return ACTIONS + ((SIXTH_STEP[self.actor.mode],) if self.actor.actions > len(ACTIONS) else ())

    @torch.no_grad()
    def withheld(self, obs: np.ndarray) -> np.ndarray:
        """Per row of ``obs`` and action, whether the actor may not take it there (in ``soft5+meet-short``
        the sixth step, for a UAV whose group is the whole live fleet)."""
        return torch.isinf(self.actor.flown_logits(torch.from_numpy(np.asarray(obs, dtype=np.float32)))).numpy()

    @torch.no_grad()
    def flown_thrust(self, obs: np.ndarray) -> np.ndarray:
        """(n, 2) the thrust flown for each row of ``obs`` (a six-action actor's sixth step reads it)."""
        return self.actor.thrust(torch.from_numpy(np.asarray(obs, dtype=np.float32))).numpy()

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        names = [a for a in env.agents if a in obs]
        if not names:
            return {}
        thrust = self.flown_thrust(np.stack([obs[a] for a in names]))
        return {a: thrust[k] for k, a in enumerate(names)}
