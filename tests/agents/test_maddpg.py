"""MADDPG pieces, the train command and checkpoint safety."""

import csv
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest
import torch

from agents.maddpg import (
    ACTION_COUNT,
    DEFAULT_ACTOR,
    MADDPG,
    Actor,
    Batch,
    Critic,
    LearnedPolicy,
    ReplayBuffer,
    actor_checkpoint,
    atomic_torch_save,
    load_actor,
    soft_to_thrust,
)
from agents.train import TrainConfig, random_target, train
from sandbox import OBS_SIZE, CoverageEnv, load_scenario
from sandbox.core.errors import UserError
from tests.helpers import ROOT

DEFAULT = ROOT / "scenarios" / "default.toml"


def test_soft_to_thrust_reads_the_five_actions():
    eye = np.eye(5)
    np.testing.assert_array_equal(soft_to_thrust(eye), [[0, 1], [-1, 0], [0, -1], [1, 0], [0, 0]])


def test_critic_masks_dead_agents():
    torch.manual_seed(0)
    critic = Critic(max_agents=4)
    obs = torch.randn(3, 4, OBS_SIZE)
    act = torch.softmax(torch.randn(3, 4, ACTION_COUNT), -1)
    alive = torch.tensor([[1, 1, 1, 0]] * 3, dtype=torch.float32)
    q1 = critic(obs, act, alive, act)
    obs2, act2 = obs.clone(), act.clone()
    obs2[:, 3] = torch.randn(3, OBS_SIZE) * 100  # whatever a dead slot holds must not matter
    act2[:, 3] = 0.3
    q2 = critic(obs2, act2, alive, act2)
    torch.testing.assert_close(q1[:, :3], q2[:, :3])
    assert q1.shape == (3, 4)


def test_replay_buffer_wraps_and_samples_batches():
    buf = ReplayBuffer(capacity=5, max_agents=2)
    for i in range(7):
        o = np.full((2, OBS_SIZE), i, dtype=np.float32)
        buf.add(o, np.zeros((2, 5)), np.array([i, -i]), o + 1, np.ones(2), np.ones(2), np.zeros(2))
    assert len(buf) == 5
    assert sorted(buf.rew[:, 0].tolist()) == [2, 3, 4, 5, 6]
    b = buf.sample(16, np.random.default_rng(0))
    assert isinstance(b, Batch) and b.obs.shape == (16, 2, OBS_SIZE)
    torch.testing.assert_close(b.next_obs, b.obs + 1)


def test_update_moves_critic_towards_rewards():
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    algo = MADDPG(max_agents=2, lr=0.01, gamma=0.0, reward_scale=1.0)
    buf = ReplayBuffer(256, 2)
    for _ in range(256):
        o = rng.normal(size=(2, OBS_SIZE)).astype(np.float32)
        buf.add(o, np.full((2, 5), 0.2), np.array([1.0, 1.0]), o, np.ones(2), np.ones(2), np.zeros(2))
    losses = [algo.update(buf.sample(128, rng))["critic_loss"] for _ in range(150)]
    assert losses[-1] < 0.1 * losses[0]


def test_random_targets_are_valid_polygons():
    import shapely

    rng = np.random.default_rng(1)
    for _ in range(300):
        ring, holes = random_target(rng)
        poly = shapely.Polygon(ring, holes)
        assert poly.is_valid and 0.18 < poly.area < 1.05  # 0.3-1.0 before a hole is cut


def _tiny(out, episodes, resume=False):
    cfg = TrainConfig(
        scenarios=[str(DEFAULT)],
        episodes=episodes,
        batch_size=32,
        warmup=200,
        buffer_size=2000,
        update_every=50,
        checkpoint_every=2,
        random_targets=0.5,
        failure_prob=0.5,
        snapshots=(),
    )
    return train(cfg, out, resume=resume, progress=False)


def test_tiny_training_run_writes_loadable_checkpoint_and_resumes(tmp_path):
    _tiny(tmp_path, episodes=3)
    actor, meta = load_actor(tmp_path / "actor.pt")
    assert meta["figures"]["episodes"] == 3
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000
    rows = list(csv.DictReader(open(tmp_path / "log.csv")))
    assert [int(r["episode"]) for r in rows] == [1, 2, 3]
    assert {"mean_reward", "final_coverage", "collisions", "components"} <= set(rows[0])
    before = {k: v.clone() for k, v in actor.state_dict().items()}
    _tiny(tmp_path, episodes=5, resume=True)
    rows = list(csv.DictReader(open(tmp_path / "log.csv")))
    assert [int(r["episode"]) for r in rows] == [1, 2, 3, 4, 5]
    state = torch.load(tmp_path / "train_state.pt", weights_only=True)
    assert state["episode"] == 5
    actor2, meta2 = load_actor(tmp_path / "actor.pt")
    assert meta2["figures"]["episodes"] == 5
    assert any(not torch.equal(before[k], v) for k, v in actor2.state_dict().items())
    # the loaded actor drives an env of another size
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
    obs, _ = env.reset(seed=0)
    acts = LearnedPolicy(actor2).act(env, obs)
    assert set(acts) == set(env.agents) and all(a.shape == (2,) for a in acts.values())


class _Evil:
    def __reduce__(self):
        return (os.system, ("echo pwned > /dev/null",))


def test_pickled_code_is_refused(tmp_path):
    path = tmp_path / "evil.pt"
    torch.save({"format": "ddmdac-actor", "payload": _Evil()}, path)
    with pytest.raises(UserError, match="refused"):
        load_actor(path)
    plain = tmp_path / "evil.pkl"
    plain.write_bytes(pickle.dumps(_Evil()))
    with pytest.raises(UserError):
        load_actor(plain)


def test_truncated_and_foreign_and_mismatched_checkpoints(tmp_path):
    good = tmp_path / "good.pt"
    atomic_torch_save(actor_checkpoint(Actor(), {}), good)
    load_actor(good)
    data = good.read_bytes()
    (tmp_path / "trunc.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(UserError, match="truncated"):
        load_actor(tmp_path / "trunc.pt")
    torch.save({"weights": torch.zeros(3)}, tmp_path / "foreign.pt")
    with pytest.raises(UserError, match="format: not a DDMDAC actor"):
        load_actor(tmp_path / "foreign.pt")
    with pytest.raises(UserError, match="obs_layout"):
        load_actor(good, obs_layout="some-other-layout")
    ck = actor_checkpoint(Actor(), {})
    ck["state_dict"]["net.0.weight"] = torch.zeros(3, 3)
    torch.save(ck, tmp_path / "badshape.pt")
    with pytest.raises(UserError, match="state_dict"):
        load_actor(tmp_path / "badshape.pt")


def test_cli_reports_bad_checkpoint_in_one_line(tmp_path):
    bad = tmp_path / "junk.pt"
    bad.write_bytes(b"not a checkpoint at all")
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "main.py"),
            "run",
            "default",
            "--policy",
            "learned",
            "--actor",
            str(bad),
            "--steps",
            "2",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "junk.pt" in lines[0] and "Traceback" not in proc.stderr


def test_cli_rejects_bad_training_arguments(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "main.py"), "train", "default", "--episodes", "0", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stderr.strip() == "error: --episodes: must be at least 1, got 0"


@pytest.mark.skipif(not DEFAULT_ACTOR.exists(), reason="no bundled actor yet")
def test_bundled_actor_beats_random_on_default():
    from agents.policies import make_policy

    def run(name):
        covs = []
        for seed in range(3):
            env = CoverageEnv(load_scenario(DEFAULT))
            pol = make_policy(name, env, seed=seed)
            obs, _ = env.reset(seed=seed)
            pol.reset(env, seed=seed)
            while env.agents:
                obs, *_ = env.step(pol.act(env, obs))
            covs.append(env.metrics()["connected_coverage"])
        return np.mean(covs)

    assert run("learned") > run("random") + 0.15


def test_thrust_to_weights_inverts_soft_to_thrust():
    from agents.train import thrust_to_weights

    t = np.array([[0.5, 0.0], [-0.25, 0.0], [0.0, 1.0], [0.0, 0.0], [0.3, -0.4]])
    w = thrust_to_weights(t)
    np.testing.assert_allclose(w.sum(1), 1.0)
    assert (w >= 0).all()
    np.testing.assert_allclose(soft_to_thrust(w), t, atol=1e-6)


def test_demonstrations_warm_start_the_actor(tmp_path):
    cfg = TrainConfig(
        scenarios=[str(DEFAULT)],
        episodes=1,
        batch_size=64,
        warmup=10_000,
        buffer_size=2000,
        random_targets=0.0,
        failure_prob=0.0,
        snapshots=(),
        demo_episodes=1,
        teacher="lloyd",
        bc_steps=300,
        bc_alpha=2.5,
        lr=0.01,
        dagger_rounds=1,
        dagger_episodes=1,
    )
    train(cfg, tmp_path, progress=False)
    actor, meta = load_actor(tmp_path / "actor_warmstart.pt")
    assert meta["teacher"] == "lloyd"
    # resuming collects the (unsaved) demonstrations again and goes on with the BC term
    from dataclasses import replace

    train(replace(cfg, episodes=2, warmup=100, update_every=20), tmp_path, resume=True, progress=False)
    assert load_actor(tmp_path / "actor.pt")[1]["figures"]["episodes"] == 2
    # the warm-started actor agrees with the teacher on most of the demonstrated states
    from agents.policies import make_policy
    from agents.train import teacher_weights

    env = CoverageEnv(load_scenario(DEFAULT))
    teacher = make_policy("lloyd", env)
    obs, _ = env.reset(seed=123)
    teacher.reset(env)
    agree = total = 0
    for _ in range(40):
        names = list(env.agents)
        want = teacher_weights(teacher.act(env, obs), names).argmax(1)
        got = LearnedPolicy(actor).weights(np.stack([obs[a] for a in names])).argmax(1)
        agree += int((want == got).sum())
        total += len(names)
        obs, *_ = env.step(teacher.act(env, obs))
    assert agree / total > 0.5
