"""The soft5+meet action set and the meet reward: the sixth step and the pull aim at the meeting point."""

import json

import numpy as np
import torch

from agents.checkpoint import actor_checkpoint, load_actor, safe_load, save
from agents.config import TrainConfig
from agents.learned import LearnedPolicy
from agents.maddpg import RALLY_TO, Actor, mean_thrust
from agents.mappo import MAPPO
from agents.rewards import rendezvous_potential
from agents.train_mappo import train_mappo
from sandbox.core.catalog import load
from sandbox.core.env import OBS_SIZE, CoverageEnv
from sandbox.core.observation import OBS_SLICES

MEET, CENTROID, SHARE = OBS_SLICES["meeting_point"], OBS_SLICES["target_centroid"], OBS_SLICES["fleet_share"].start


def test_the_sixth_weight_of_a_meet_actor_steps_toward_the_meeting_point_not_the_centroid():
    obs = torch.from_numpy(np.random.default_rng(0).normal(size=(6, OBS_SIZE)).astype(np.float32))
    sure = torch.zeros(6, 6)
    sure[:, 5] = 30.0
    to = obs[:, MEET].numpy()
    meet = MAPPO((8,), mode="soft5+meet")
    assert meet.actor.toward == MEET and RALLY_TO["soft5+rally"] == CENTROID
    got = mean_thrust(sure, obs, meet.actor.toward).numpy()
    assert np.allclose(got, to / np.abs(to).sum(1, keepdims=True), atol=1e-5)
    assert not np.allclose(got, mean_thrust(sure, obs, CENTROID).numpy(), atol=1e-3)


def test_a_meet_actor_keeps_its_mode_through_a_checkpoint(tmp_path):
    actor = Actor(hidden=(8,), actions=6, mode="soft5+meet")
    save(actor_checkpoint(actor, {}), tmp_path / "a.pt")
    back, _ = load_actor(tmp_path / "a.pt")
    assert back.mode == "soft5+meet" and back.toward == MEET
    assert safe_load(tmp_path / "a.pt")["action_mode"] == "soft5+meet"
    assert load_actor(tmp_path / "a.pt")[0].mode != Actor(hidden=(8,), actions=6).mode  # soft5+rally by count


def test_the_meet_pull_measures_the_distance_to_the_meeting_point():
    rows = np.zeros((3, OBS_SIZE), dtype=np.float32)
    rows[:, CENTROID] = [3.0, 4.0]  # 5 from the centroid
    rows[:, MEET] = [0.6, 0.8]  # 1 from the meeting point
    rows[:, SHARE] = [0.25, 0.5, 1.0]
    meet = rendezvous_potential(rows, 10.0, OBS_SLICES["meeting_point"])
    assert np.allclose(meet, [-7.5, -5.0, 0.0])
    assert np.allclose(rendezvous_potential(rows, 10.0), 5 * meet)


def _tiny_meet_run(tmp_path, scenario: str, episodes: int, actions: str):
    """A tiny MAPPO run on the meet reward; its final actor and meta."""
    cfg = TrainConfig.for_algo(
        "mappo", scenarios=[scenario], episodes=episodes, hidden=(16, 16), envs=2, epochs=1,
        minibatches=2, snapshots=(), actions=actions, reward="meet",
    )  # fmt: skip
    train_mappo(cfg, tmp_path / "run", progress=False)
    return load_actor(tmp_path / "run" / "actor.pt")


def test_a_tiny_meet_run_writes_an_actor_that_flies_toward_the_target(tmp_path):
    actor, meta = _tiny_meet_run(tmp_path, "holdout3-n20-r008-ring", 4, "soft5+meet")
    assert actor.mode == "soft5+meet" and json.loads(meta["config"])["reward"] == "meet"
    with torch.no_grad():  # all weight on the sixth output: the actor flies to the meeting point
        actor.net[-1].bias[:] = torch.tensor([0.0, 0.0, 0.0, 0.0, 0.0, 40.0])
        actor.net[-1].weight.zero_()
    env = CoverageEnv(load("holdout3-n20-r008-ring"))
    obs, _ = env.reset(seed=0)
    policy = LearnedPolicy(actor)
    for _ in range(3):
        act = policy.act(env, obs)
        for a, thrust in act.items():
            to = obs[a][MEET]
            assert np.allclose(thrust, to / np.abs(to).sum(), atol=1e-4)
        obs, *_ = env.step(act)


def test_a_meet_short_actor_withholds_the_sixth_action_from_whole_groups_only():
    obs = torch.from_numpy(np.random.default_rng(1).normal(size=(6, OBS_SIZE)).astype(np.float32))
    obs[:, SHARE] = torch.tensor([1.0, 0.5, 1.0, 0.25, 1.0, 0.75])
    logits = torch.from_numpy(np.random.default_rng(2).normal(size=(6, 6)).astype(np.float32))
    logits[:, 5] = 4.0  # a heavy sixth weight, so withholding it moves the thrust a lot
    short = Actor(hidden=(8,), actions=6, mode="soft5+meet-short")
    got = short.thrust(obs, logits).numpy()
    whole = (obs[:, SHARE] >= 1).numpy()
    assert np.allclose(got[whole], mean_thrust(logits[whole, :5]).numpy(), atol=1e-6)  # the five alone
    assert np.allclose(got[~whole], mean_thrust(logits[~whole], obs[~whole], MEET).numpy(), atol=1e-6)
    assert not np.allclose(got[whole], mean_thrust(logits[whole], obs[whole], MEET).numpy(), atol=1e-2)
    assert short.toward == MEET and not Actor(hidden=(8,), actions=6, mode="soft5+meet").short_only
    w = LearnedPolicy(short).weights(obs.numpy())  # what the inspector shows is what flies
    assert (w[whole, 5] == 0).all() and (w[~whole, 5] > 0).all() and np.allclose(w.sum(1), 1, atol=1e-6)


def test_mappo_scores_a_meet_short_action_with_the_mask_it_was_drawn_with():
    algo = MAPPO((16,), mode="soft5+meet-short")
    with torch.no_grad():
        algo.actor.net[-1].bias[5] = 3.0
    env = CoverageEnv(load("paper-exp1-n4"))
    obs, _ = env.reset(seed=0)
    rows = np.stack([obs[a] for a in env.agents])[None].astype(np.float32)
    rows[0, :2, SHARE] = 1.0  # two whole, two short
    rows[0, 2:, SHARE] = 0.5
    act, _, logp, _ = algo.act(rows, np.ones((1, 4), np.float32), np.random.default_rng(0))
    back, _ = algo.log_prob_entropy(torch.from_numpy(rows), torch.from_numpy(act))
    assert np.allclose(back.detach().numpy(), logp, atol=1e-5)
    back.sum().backward()  # whole rows send no gradient into the sixth output
    g = algo.actor.net[-1].bias.grad
    algo.actor.zero_grad()
    rows[0, 2:, SHARE] = 1.0
    algo.log_prob_entropy(torch.from_numpy(rows), torch.from_numpy(act))[0].sum().backward()
    assert g[5] != 0 and algo.actor.net[-1].bias.grad[5] == 0


def test_a_tiny_meet_short_run_writes_an_actor_of_its_mode(tmp_path):
    actor, _ = _tiny_meet_run(tmp_path, "paper-exp1-n4", 2, "soft5+meet-short")
    assert actor.mode == "soft5+meet-short" and actor.short_only


def test_the_meet_share_reward_is_the_difference_reward_over_the_swarms_limit_and_the_same_pull():
    from agents.rewards import limit_share
    from agents.rollout import Episode

    def episode(reward):  # 8 UAVs of r 0.08 on an S corridor, comm range 0.25: groups short of the fleet feel the pull
        return Episode(CoverageEnv(load("holdout-r008-n8-s")), np.random.default_rng(0), 8, 0.0, reward, gamma=0.9)

    diff, meet, share = episode("difference"), episode("meet"), episode("meet-share")
    limit = limit_share(share.env)
    area = share.env.target.area
    assert np.isclose(limit, 8 * np.pi * 0.08**2 / area) and limit < 0.25  # the S corridor's limit, 19.6%
    go = np.tile([0.0, 0.0, 1.0, 0.0, 0.0], (8, 1))  # everyone north
    for _ in range(3):
        for e in (diff, meet, share):
            e.observe()
        r_d, *_ = diff.step(go)
        r_m, *_ = meet.step(go)
        r_s, *_ = share.step(go)
        pull = r_m - r_d  # meet's shaping alone
        assert np.abs(pull).max() > 0.01 and np.abs(r_d).max() > 0.01
        assert np.allclose(r_s, r_d / limit + pull, atol=1e-4)
