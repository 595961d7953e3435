"""``train --collision-discount`` (every training env flies Eq. 8 with the given gamma_r; nothing else changes) and
``train --collision-cost`` (a cost per collision pair off each UAV's training reward)."""

import json

import numpy as np
import pytest
import torch

import sandbox.core.env as env_module
from agents.rollout import Episode
from agents.train_mappo import train_mappo
from sandbox.core.catalog import load
from tests.helpers import mappo_cfg, refused_train


def _recording(monkeypatch):
    """Each CoverageEnv the training loop builds, its scenario's collision discount appended to a list."""
    seen = []

    class Recording(env_module.CoverageEnv):
        def __init__(self, scenario, *args, **kwargs):
            seen.append(scenario.collision_discount)
            super().__init__(scenario, *args, **kwargs)

    monkeypatch.setattr(env_module, "CoverageEnv", Recording)
    return seen


def test_every_training_env_flies_the_given_discount_and_the_run_records_it(tmp_path, monkeypatch):
    seen = _recording(monkeypatch)
    train_mappo(mappo_cfg(4, collision_discount=0.5), tmp_path / "a", progress=False)
    assert len(seen) >= 2 and set(seen) == {0.5}  # shipped and random targets alike
    meta = torch.load(tmp_path / "a" / "actor.pt", weights_only=True)["meta"]
    assert json.loads(meta["config"])["collision_discount"] == 0.5
    seen.clear()
    train_mappo(mappo_cfg(4), tmp_path / "b", progress=False)
    assert len(seen) >= 2 and set(seen) == {0.99}  # the scenarios' own: the paper's 0.99


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--algo", "mappo", "--collision-discount", "1.5"], "--collision-discount: must be in (0, 1]"),
        (["--algo", "maddpg", "--collision-discount", "0.9"], "--collision-discount: a training option of MAPPO's"),
        (["--algo", "mappo", "--collision-cost", "-1"], "--collision-cost: must be in [0, 100]"),
        (["--algo", "mappo", "--collision-cost", "nan"], "--collision-cost: must be in [0, 100]"),
        (["--algo", "maddpg", "--collision-cost", "1"], "--collision-cost: a training option of MAPPO's"),
    ],
)
def test_a_collision_option_out_of_range_or_for_maddpg_is_one_line(tmp_path, capsys, extra, needle):
    refused_train(tmp_path, capsys, extra, needle)


def _paired_steps(cost: float, reward: str) -> tuple[list, list]:
    """Five steps of one seeded episode of ``paper-exp1-n4`` with UAVs 0 and 1 moved onto one spot first:
    (training rewards per step, each UAV's collision pairs per step)."""
    env = env_module.CoverageEnv(load("paper-exp1-n4"))
    ep = Episode(env, np.random.default_rng(3), 4, 0.0, reward, collision_cost=cost)
    env.move_agent("uav_0", (0.0, 0.0))
    env.move_agent("uav_1", (0.01, 0.0))
    rewards, hits = [], []
    for _ in range(5):
        ep.observe()
        rew, _, _ = ep.step(np.tile(np.array([0, 0, 0, 0, 1], np.float32), (4, 1)))  # all stay
        rewards.append(rew.copy())
        hits.append(np.bincount(env.collision_pairs.ravel(), minlength=4))
    return rewards, hits


def test_collision_cost_subtracts_its_cost_per_pair_from_the_training_reward_and_nothing_else():
    for reward in ("eq9", "meet-cell"):
        free, hits = _paired_steps(0.0, reward)
        paid, hits2 = _paired_steps(2.5, reward)
        assert all((h[:2] >= 1).all() for h in hits)  # the two stacked UAVs collide in every step
        assert np.array_equal(np.stack(hits), np.stack(hits2))
        np.testing.assert_allclose(np.stack(paid), np.stack(free) - 2.5 * np.stack(hits), atol=1e-5)
