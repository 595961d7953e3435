"""The train command: a tiny run end to end, resume equal to no interruption, and every refusal in one line."""

import csv
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
import pytest
import torch

from agents.checkpoint import LOG_FIELDS, load_actor
from agents.config import TrainConfig
from agents.learned import LearnedPolicy
from agents.train import train
from sandbox import CoverageEnv, load_scenario
from sandbox.cli import main
from tests.helpers import ROOT, read_log

TINY = [
    "default",
    "--batch-size", "16",
    "--warmup", "100",
    "--buffer-size", "1000",
    "--update-every", "40",
    "--hidden", "16", "16",
    "--failure-prob", "0.5",
    "--no-progress",
]  # fmt: skip


def _cfg(episodes, **kw):
    base = dict(scenarios=["default"], episodes=episodes, batch_size=16, warmup=100, buffer_size=1000)
    base.update(update_every=40, hidden=(16, 16), failure_prob=0.5, random_targets=0.5, snapshots=())
    return TrainConfig(**{**base, **kw})


def _files(path):
    """Every file below ``path`` with its bytes: what must not change when a command is refused."""
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def _refused(capsys, argv, needle, folder):
    before = _files(folder)
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2, err
    assert len(err) == 1 and err[0].startswith("error: ") and needle in err[0], err
    assert _files(folder) == before
    return err[0]


def test_tiny_run_writes_a_loadable_checkpoint_log_and_curve(tmp_path):
    out = tmp_path / "run"
    train(_cfg(3), out, progress=False)
    actor, meta = load_actor(out / "actor.pt")
    assert meta["figures"]["episodes"] == 3 and actor.hidden == (16, 16)
    assert (out / "learning_curve.png").stat().st_size > 1000
    rows = read_log(out / "log.csv")
    assert [int(r["episode"]) for r in rows] == [1, 2, 3] and tuple(rows[0]) == LOG_FIELDS
    assert not [p for p in out.iterdir() if ".tmp" in p.name]
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
    obs, _ = env.reset(seed=0)
    acts = LearnedPolicy(actor).act(env, obs)
    assert set(acts) == set(env.agents) and all(np.isfinite(a).all() for a in acts.values())


def test_resume_equals_an_uninterrupted_run(tmp_path):
    straight, split = tmp_path / "straight", tmp_path / "split"
    cfg = _cfg(6, checkpoint_every=100)
    train(cfg, straight, progress=False)
    summary = train(cfg, split, progress=False, stop_after=3)
    assert summary["episodes"] == 3 and len(read_log(split / "log.csv")) == 3
    train(cfg, split, resume=True, progress=False)
    a, b = load_actor(straight / "actor.pt")[0].state_dict(), load_actor(split / "actor.pt")[0].state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    drop = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731 - wall time
    assert drop(read_log(straight / "log.csv")) == drop(read_log(split / "log.csv"))
    assert [int(r["episode"]) for r in read_log(split / "log.csv")] == [1, 2, 3, 4, 5, 6]
    sa = torch.load(straight / "train_state.pt", weights_only=True)
    sb = torch.load(split / "train_state.pt", weights_only=True)
    assert sa["total_steps"] == sb["total_steps"] and torch.equal(sa["buffer"]["obs"], sb["buffer"]["obs"])


def test_resume_cuts_back_to_the_state_and_removes_stale_temporary_files(tmp_path):
    out = tmp_path / "run"
    cfg = _cfg(4, checkpoint_every=100)
    train(cfg, out, progress=False, stop_after=2)
    # a SIGKILL between the state and the log leaves the log behind and a temporary file
    rows = read_log(out / "log.csv")
    with open(out / "log.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=LOG_FIELDS)
        w.writeheader()
        w.writerows(rows[:1])
    for name in (".train_state-abc123.tmp.pt", ".actor_ep2-x1.tmp.pt", ".train_state_ep2-y2.tmp.pt"):
        (out / name).write_bytes(b"partial")
    (out / ".notes-z3.tmp.txt").write_bytes(b"the user's own")
    train(cfg, out, resume=True, progress=False)
    assert [int(r["episode"]) for r in read_log(out / "log.csv")] == [1, 2, 3, 4]
    assert [p.name for p in out.iterdir() if ".tmp" in p.name] == [".notes-z3.tmp.txt"]


def test_checkpoints_at_every_tenth_of_the_run(tmp_path):
    out = tmp_path / "run"
    summary = train(_cfg(10, checkpoint_every=1000), out, progress=False, stop_after=1)
    assert summary["episodes"] == 1
    assert torch.load(out / "train_state.pt", weights_only=True)["episode"] == 1


def test_existing_run_is_refused_without_resume_or_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    train(_cfg(2), out, progress=False)
    msg = _refused(capsys, ["train", *TINY, "--episodes", "2", "--out", str(out)], "--out:", tmp_path)
    assert msg == (
        f"error: --out: {str(out)!r} already holds a run (train_state.pt, actor.pt, log.csv); "
        "pass --resume to continue it or --overwrite to replace it"
    )
    assert main(["train", *TINY, "--episodes", "2", "--out", str(out), "--overwrite"]) == 0
    capsys.readouterr()


BAD_ARGS = [
    (["--gamma", "inf"], "--gamma: must be in [0, 1], got inf"),
    (["--gamma", "1.5"], "--gamma: must be in [0, 1], got 1.5"),
    (["--tau", "0"], "--tau: must be in (0, 1], got 0.0"),
    (["--lr", "nan"], "--lr: must be a finite number above 0, got nan"),
    (["--lr", "-1"], "--lr: must be a finite number above 0, got -1.0"),
    (["--lr-final", "0"], "--lr-final: must be a finite number above 0, got 0.0"),
    (["--hidden", "0"], "--hidden: expected 1 to 8 layer widths in 1..4096, got [0]"),
    (["--hidden", "-5"], "--hidden: expected 1 to 8 layer widths in 1..4096, got [-5]"),
    (["--hidden", "20000", "20000"], "--hidden: expected 1 to 8 layer widths in 1..4096, got [20000, 20000]"),
    (["--buffer-size", "1000000000"], "--buffer-size: must be an integer in 1..10000000, got 1000000000"),
    (["--max-agents", "100000"], "--max-agents: must be an integer in 2..256, got 100000"),
    (["--demo-episodes", "-1"], "--demo-episodes: must be an integer in 0..1000000, got -1"),
    (["--warmup", "-1"], "--warmup: must be an integer in 0..10000000, got -1"),
    (["--bc-steps", "-3"], "--bc-steps: must be an integer in 0..1000000, got -3"),
    (["--dagger-rounds", "-1"], "--dagger-rounds: must be an integer in 0..1000000, got -1"),
    (["--dagger-episodes", "-1"], "--dagger-episodes: must be an integer in 0..1000000, got -1"),
    (["--seed", "-1"], "--seed: must be"),
    (["--episodes", "0"], "--episodes: must be an integer in 1..10000000, got 0"),
    (["--teacher", "nobody"], "--teacher: unknown policy 'nobody'"),
    (["--random-targets", "nan"], "--random-targets: must be in [0, 1], got nan"),
    (["--resume", "--overwrite"], "--overwrite: cannot be combined with --resume"),
]


@pytest.mark.parametrize("extra, message", BAD_ARGS, ids=[" ".join(a) for a, _ in BAD_ARGS])
def test_bad_training_arguments_are_one_line_and_touch_nothing(tmp_path, capsys, extra, message):
    (tmp_path / "keep.txt").write_text("x")
    out = tmp_path / "run"
    msg = _refused(capsys, ["train", *TINY, "--episodes", "2", "--out", str(out), *extra], message, tmp_path)
    assert msg == f"error: {message}" or message in msg
    assert not out.exists()


def test_out_that_is_a_file_or_unwritable_is_refused(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    _refused(capsys, ["train", *TINY, "--out", str(tmp_path / "file")], "is a file, not a folder", tmp_path)


def test_out_in_a_read_only_folder_is_refused(tmp_path, capsys, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p) == str(tmp_path) else real(p, mode))
    _refused(capsys, ["train", *TINY, "--out", str(tmp_path / "run")], "permission denied", tmp_path)


def test_a_non_finite_loss_stops_the_run_in_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", *TINY, "--episodes", "2", "--out", str(out), "--reward-scale", "1e30"]
    rc = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0].startswith("error: training diverged: the critic loss is inf in episode 1; nothing was saved")
    assert not (out / "train_state.pt").exists() and not (out / "actor.pt").exists()


def _tamper(st):
    return {
        "missing config": lambda: st.pop("config"),
        "bad json": lambda: st.update(config="{not json"),
        "config not an object": lambda: st.update(config="[1]"),
        "wrong learner": lambda: st.update(learner_kind="ppo"),
        "learner of another shape": lambda: st["learner"]["actor"].update({"net.0.weight": torch.zeros(2, 2)}),
        "nan learner": lambda: st["learner"]["critic"]["net.0.weight"].fill_(float("nan")),
        "bad numpy rng": lambda: st.update(numpy_rng='{"bit_generator": "nope"}'),
        "bad torch rng": lambda: st.update(torch_rng=torch.zeros(3)),
        "episode -5": lambda: st.update(episode=-5),
        "episode 1e9": lambda: st.update(episode=10**9),
        "episode text": lambda: st.update(episode="2"),
        "log wrong column": lambda: [r.pop("collisions") for r in st["log"]],
        "log renumbered": lambda: st["log"][1].update(episode=7),
        "log short": lambda: st["log"].pop(),
        "buffer short": lambda: st["buffer"].update(size=5),
        "version": lambda: st.update(format_version=1),
    }


TAMPER_NEEDLES = {
    "missing config": "config: missing",
    "bad json": "config: not valid JSON",
    "config not an object": "config: expected a JSON object",
    "wrong learner": "learner: 'ppo' is not this trainer's",
    "learner of another shape": "does not fit this run's learner",
    "nan learner": "learner: critic.net.0.weight: holds NaN",
    "bad numpy rng": "numpy_rng: not a numpy generator state",
    "bad torch rng": "torch_rng: not a torch CPU generator state",
    "episode -5": "episode: must be an integer in 0..10000000, got -5",
    "episode 1e9": "episode: must be an integer in 0..10000000, got 1000000000",
    "episode text": "episode: must be an integer in 0..10000000, got '2'",
    "log wrong column": "log: row 1 does not have the columns",
    "log renumbered": "log: row 2 is numbered episode 7",
    "log short": "log: expected 2 rows (one per episode), got 1",
    "buffer short": "does not fit this run's learner",
    "version": "format_version: 1 is not supported",
}


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("saved") / "run"
    train(_cfg(2), out, progress=False)
    return out


@pytest.mark.parametrize("case", sorted(TAMPER_NEEDLES))
def test_tampered_training_state_is_refused_on_resume(tmp_path, capsys, saved_run, case):
    out = tmp_path / "run"
    out.mkdir()
    for p in saved_run.iterdir():
        (out / p.name).write_bytes(p.read_bytes())
    st = torch.load(out / "train_state.pt", weights_only=True)
    _tamper(st)[case]()
    torch.save(st, out / "train_state.pt")
    msg = _refused(
        capsys, ["train", *TINY, "--episodes", "4", "--out", str(out), "--resume"], TAMPER_NEEDLES[case], out
    )
    assert msg.startswith(f"error: {out / 'train_state.pt'}: ")


@pytest.mark.parametrize("content", [b"\x00\xffgarbage\n1,2,3", b"a,b,c\n1,2,3\n"])
def test_foreign_log_is_refused_on_resume(tmp_path, capsys, saved_run, content):
    out = tmp_path / "run"
    out.mkdir()
    for p in saved_run.iterdir():
        (out / p.name).write_bytes(p.read_bytes())
    (out / "log.csv").write_bytes(content)
    _refused(
        capsys, ["train", *TINY, "--episodes", "4", "--out", str(out), "--resume"], "log.csv: not a training log", out
    )


def test_changed_network_size_is_refused_on_resume(tmp_path, capsys, saved_run):
    out = tmp_path / "run"
    out.mkdir()
    for p in saved_run.iterdir():
        (out / p.name).write_bytes(p.read_bytes())
    argv = ["train", *TINY, "--episodes", "4", "--out", str(out), "--resume", "--hidden", "8"]
    _refused(capsys, argv, "hidden: the saved run used [16, 16], this run asks for [8]", out)


def test_sigterm_saves_the_run_and_exits_143(tmp_path):
    out = tmp_path / "run"
    argv = [sys.executable, str(ROOT / "main.py"), "train", *TINY, "--episodes", "400", "--out", str(out)]
    proc = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not out.exists() and time.monotonic() < deadline:  # the folder appears just before the loop
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("interrupted by SIGTERM: saved episode "), lines
    done = int(lines[0].split("saved episode ")[1].split()[0])
    assert [int(r["episode"]) for r in read_log(out / "log.csv")] == list(range(1, done + 1))
    assert torch.load(out / "train_state.pt", weights_only=True)["episode"] == done
    assert not [p for p in out.iterdir() if ".tmp" in p.name]


def test_demonstrations_warm_start_the_actor(tmp_path):
    from agents.policies import make_policy
    from agents.rollout import policy_weights

    cfg = _cfg(1, batch_size=64, warmup=10_000, buffer_size=2000, random_targets=0.0, failure_prob=0.0)
    cfg = replace(cfg, hidden=(64, 64), demo_episodes=1, bc_steps=300, bc_alpha=2.5, lr=0.01, dagger_rounds=1)
    cfg = replace(cfg, dagger_episodes=1)
    out = tmp_path / "run"
    train(cfg, out, progress=False)
    actor, meta = load_actor(out / "actor_warmstart.pt")
    assert meta["teacher"] == "lloyd"
    # resuming restores the saved demonstrations and goes on with the BC term
    train(replace(cfg, episodes=2, warmup=100, update_every=20), out, resume=True, progress=False)
    assert load_actor(out / "actor.pt")[1]["figures"]["episodes"] == 2
    # the warm-started actor agrees with the teacher on most of the demonstrated states
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "default.toml"))
    teacher = make_policy("lloyd", env)
    obs, _ = env.reset(seed=123)
    teacher.reset(env)
    agree = total = 0
    for _ in range(40):
        names = list(env.agents)
        want = policy_weights(teacher.act(env, obs), names).argmax(1)
        got = LearnedPolicy(actor).weights(np.stack([obs[a] for a in names])).argmax(1)
        agree += int((want == got).sum())
        total += len(names)
        obs, *_ = env.step(teacher.act(env, obs))
    assert agree / total > 0.5


def test_maddpg_logs_its_critic_actor_and_swarm_per_episode_and_resume_keeps_them(tmp_path):
    from agents.diagnostics import MADDPG_FIELDS, discounted_mean

    assert discounted_mean([1.0, 1.0], 0.5) == pytest.approx((1.5 + 1.0) / 2)
    straight, split = tmp_path / "straight", tmp_path / "split"
    cfg = _cfg(4, checkpoint_every=100)
    train(cfg, straight, progress=False)
    rows = read_log(straight / "updates.csv")
    assert rows and tuple(rows[0]) == MADDPG_FIELDS and (straight / "diagnostics.png").stat().st_size > 1000
    for r in rows:
        assert float(r["critic_loss"]) >= 0 and 0 < float(r["entropy"]) <= np.log(5) + 1e-6
        assert float(r["critic_grad_norm"]) > 0 and float(r["actor_grad_norm"]) > 0
        assert np.isfinite(float(r["q_mean"])) and float(r["return_mean"]) >= 0
    train(cfg, split, progress=False, stop_after=2)
    train(cfg, split, resume=True, progress=False)
    assert read_log(split / "updates.csv") == rows


def test_maddpg_trains_on_the_difference_reward_when_asked(tmp_path):
    train(_cfg(3, scenarios=["paper-exp1-n4"], random_targets=0.0), tmp_path / "eq9", progress=False)
    train(_cfg(3, scenarios=["paper-exp1-n4"], random_targets=0.0, reward="difference"), tmp_path / "d", progress=False)
    a, _ = load_actor(tmp_path / "eq9" / "actor.pt")
    b, meta = load_actor(tmp_path / "d" / "actor.pt")
    assert '"reward": "difference"' in meta["config"]
    diff = [not torch.equal(x, y) for x, y in zip(a.state_dict().values(), b.state_dict().values())]
    assert any(diff)  # same seed, same episodes: only the critic's rewards differ
    assert all(float(r["mean_reward"]) > 0 for r in read_log(tmp_path / "d" / "log.csv"))  # the log stays Eq. 9's
