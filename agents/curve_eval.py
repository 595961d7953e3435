"""Deterministic evaluations during training: the points drawn on the learning curve.

Every ``eval_every`` episodes the current actor flies ``eval_episodes``
seeded episodes (seeds 0, 1, ...) of each training scenario with its softmax
(no noise), on the fast reward path; the mean final connected coverage and
its share of the coverage limit are logged per scenario.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.scenario import Scenario

from .evaluate import coverage_limit, run_episode
from .learned import LearnedPolicy
from .maddpg import Actor
from .symmetric import SymmetricPolicy

#: columns of ``eval.csv``
EVAL_FIELDS = ("episode", "scenario", "coverage", "of_limit", "collisions")


def evaluate_actor(
    actor: Actor, scenarios: dict[str, Scenario], episodes: int, episode: int, symmetric: bool = False
) -> list[dict[str, Any]]:
    """One row per scenario: the deterministic actor's mean figures over ``episodes`` seeded episodes (flown over
    the square's symmetries, :class:`agents.symmetric.SymmetricPolicy`, with ``symmetric``)."""
    policy = SymmetricPolicy(LearnedPolicy(actor)) if symmetric else LearnedPolicy(actor)
    was_training = actor.training
    actor.eval()
    rows = []
    try:
        for label, scenario in scenarios.items():
            env = CoverageEnv(scenario)
            res = [run_episode(env, policy, seed) for seed in range(episodes)]
            cov = float(np.mean([r["coverage"] for r in res]))
            limit = coverage_limit(scenario)
            rows.append(
                {
                    "episode": episode,
                    "scenario": label,
                    "coverage": round(cov, 5),
                    "of_limit": round(cov / limit if limit else 0.0, 5),
                    "collisions": round(float(np.mean([r["collisions"] for r in res])), 4),
                }
            )
    finally:
        actor.train(was_training)
    return rows
