"""The ``learned-rally`` policy: a learned actor with a hand-written opening (a rally at the target's centroid).

For the first :data:`RALLY_STEPS` steps of an episode, a UAV whose group is
short of the live fleet (its observation's ``fleet_share`` below 1) flies at
full thrust toward the target's centroid (its observation's
``target_centroid``) instead of where the actor would send it; every other
UAV, and every UAV once the opening is over, flies the actor. Both values are
in the UAV's own observation (Assumption 1: the target is known; the fleet
share is the live count a ground station broadcasts), so the rule is as
decentralised as the actor.

Why it exists: swarms that start in pieces on a thin target (the S corridor,
a thin frame, a comb) settle as separate groups on the arms nearest to them
and never meet; no learner run taught the actor to meet first
(docs/training.md, "Swarms that start in pieces"). The opening is that
missing skill written by hand, so that a lesson can show what it buys and the
learned actors can be compared with it. It is not learned and not part of any
actor file: ``learned-rally`` is never the default.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_SLICES

from .learned import LearnedPolicy

#: Steps of the opening (chosen from 20 and 40 on the scenarios in docs/training.md; 40 met more bars there).
RALLY_STEPS = 40
_SHARE = OBS_SLICES["fleet_share"].start
_TO_CENTROID = OBS_SLICES["target_centroid"]


def rally_thrust(obs: np.ndarray) -> np.ndarray | None:
    """The opening's thrust for one observation row: the unit vector toward the target's centroid when the
    UAV's group is short of the fleet and the centroid is not where it is, else None (the actor flies it)."""
    to = obs[_TO_CENTROID].astype(np.float64)
    dist = float(np.hypot(*to))
    if obs[_SHARE] >= 1.0 or dist < 1e-9:
        return None
    return (to / dist).astype(np.float32)


class RallyPolicy:
    """``inner`` (a learned actor) with the rally opening of :func:`rally_thrust` for the first ``steps``."""

    name = "learned-rally"

    def __init__(self, inner: LearnedPolicy, steps: int = RALLY_STEPS) -> None:
        self.inner, self.steps = inner, steps
        self.label = self.name

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        self.inner.reset(env, seed)

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        actions = self.inner.act(env, obs)
        if env.t >= self.steps:
            return actions
        for name in actions:
            if (thrust := rally_thrust(obs[name])) is not None:
                actions[name] = thrust
        return actions
