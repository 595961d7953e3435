"""The soft5+rally action set: a sixth actor output on the step toward the target's centroid."""

import numpy as np
import torch

from agents.checkpoint import load_actor, safe_load
from agents.config import TrainConfig
from agents.learned import LearnedPolicy
from agents.maddpg import CENTROID, mean_thrust, soft_to_thrust
from agents.mappo import MAPPO, widen_actions
from agents.train_mappo import train_mappo
from sandbox.cli import main
from sandbox.core.catalog import load
from sandbox.core.env import OBS_SIZE, CoverageEnv


def _obs(n, seed=0):
    return torch.from_numpy(np.random.default_rng(seed).normal(size=(n, OBS_SIZE)).astype(np.float32))


def test_the_sixth_weight_steps_toward_the_centroid_and_five_weights_fly_as_before():
    obs = _obs(6)
    sure = torch.zeros(6, 6)
    sure[:, 5] = 30.0  # all weight on the sixth action
    to = obs[:, CENTROID].numpy()
    assert np.allclose(mean_thrust(sure, obs).numpy(), to / np.abs(to).sum(1, keepdims=True), atol=1e-5)
    five = torch.randn(6, 5)
    assert np.allclose(mean_thrust(five).numpy(), soft_to_thrust(torch.softmax(five, -1).numpy()), atol=1e-6)
    both = torch.cat([five, torch.full((6, 1), -1e9)], 1)  # a sixth action never taken changes nothing
    assert np.allclose(mean_thrust(both, obs).numpy(), mean_thrust(five).numpy(), atol=1e-6)


def test_a_five_action_learner_widened_to_six_keeps_its_logits_and_nearly_its_thrust():
    old = MAPPO((16, 16))
    wide = MAPPO((16, 16), mode="soft5+rally")
    wide.load_state(widen_actions(old.state(), 6), ("actor", "value", "norm", "std"))
    obs = _obs(50, 1)
    with torch.no_grad():
        a, b = old.actor(obs), wide.actor(obs)
        assert torch.equal(b[:, :5], a) and torch.allclose(b[:, 5], b[0, 5])  # a constant new logit
        moved = (mean_thrust(b, obs) - mean_thrust(a)).abs().max()
    assert 0 < float(moved) < 0.1


def test_a_tiny_soft5_rally_run_writes_an_actor_that_flies(tmp_path, capsys):
    cfg = TrainConfig.for_algo(
        "mappo", scenarios=["paper-exp1-n4"], episodes=4, hidden=(16, 16), envs=2, epochs=1, minibatches=2,
        snapshots=(), actions="soft5+rally",
    )  # fmt: skip
    train_mappo(cfg, tmp_path / "run", progress=False)
    actor, _ = load_actor(tmp_path / "run" / "actor.pt")
    assert actor.actions == 6 and safe_load(tmp_path / "run" / "actor.pt")["action_mode"] == "soft5+rally"
    env = CoverageEnv(load("paper-exp1-n4"))
    obs, _ = env.reset(seed=0)
    act = LearnedPolicy(actor).act(env, obs)
    assert set(act) == set(env.agents) and all(a.shape == (2,) and np.abs(a).sum() <= 1 + 1e-5 for a in act.values())
    rc = main(["train", "paper-exp1-n4", "--algo", "maddpg", "--actions", "soft5+rally", "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "--actions: soft5+rally is for --algo mappo with --dist gaussian" in err and "\n" not in err
