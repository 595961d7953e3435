"""The soft5+meet action set and the meet reward: the sixth step and the pull aim at the meeting point."""

import json

import numpy as np
import torch

from agents.checkpoint import actor_checkpoint, load_actor, safe_load, save
from agents.config import TrainConfig
from agents.learned import LearnedPolicy
from agents.maddpg import RALLY_TO, Actor
from agents.mappo import MAPPO, mean_thrust
from agents.rewards import PULL_TO, rendezvous_potential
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
    meet = rendezvous_potential(rows, 10.0, PULL_TO["meet"])
    assert np.allclose(meet, [-7.5, -5.0, 0.0])
    assert np.allclose(rendezvous_potential(rows, 10.0), 5 * meet)


def test_a_tiny_meet_run_writes_an_actor_that_flies_toward_the_target(tmp_path):
    cfg = TrainConfig.for_algo(
        "mappo", scenarios=["holdout3-n20-r008-ring"], episodes=4, hidden=(16, 16), envs=2, epochs=1,
        minibatches=2, snapshots=(), actions="soft5+meet", reward="meet",
    )  # fmt: skip
    train_mappo(cfg, tmp_path / "run", progress=False)
    actor, meta = load_actor(tmp_path / "run" / "actor.pt")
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
