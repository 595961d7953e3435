"""``train --teacher-coef``: the teacher labels the states the MAPPO actor visits in full swarms, and the loss
pulls the actor's mean thrust toward the teacher's; ``--anchor-coef`` holds the rows it leaves to a frozen
actor's thrust."""

import json

import numpy as np
import pytest
import torch

from agents.lloyd import LloydPolicy
from agents.maddpg import Actor
from agents.rewards import limit_share
from agents.rollout import Episode
from agents.train_mappo import train_mappo
from agents.vec_rollout import collect
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.world import ACTION_VECTORS
from tests.helpers import mappo_cfg, read_log, refused_train


def _episode(radius: float, seed: int = 4) -> Episode:
    env = CoverageEnv(load("paper-exp1-n4").with_changes(coverage_radius=radius))
    return Episode(env, np.random.default_rng(seed), 6, 0.0, "meet-cell")


def test_the_teacher_labels_every_live_slot_of_a_full_swarm_with_its_own_thrust():
    ep = _episode(0.45)
    assert limit_share(ep.env) == 1.0
    ep.observe()
    thrust, mask = ep.teacher_thrust(LloydPolicy(fine=True))
    want = LloydPolicy(fine=True).act(ep.env, ep.env.observe_all())
    assert mask.tolist() == [1, 1, 1, 1, 0, 0]  # four live UAVs in six slots
    np.testing.assert_array_equal(thrust[:4], np.stack([want[f"uav_{i}"] for i in range(4)]))
    assert np.abs(thrust[:4]).sum() > 0 and not thrust[4:].any()
    # plain lloyd's action indices become their unit thrust vectors
    thrust, _ = ep.teacher_thrust(LloydPolicy())
    picks = LloydPolicy().act(ep.env, ep.env.observe_all())
    np.testing.assert_array_equal(thrust[:4], ACTION_VECTORS[[picks[f"uav_{i}"] for i in range(4)]])


def test_a_swarm_that_cannot_cover_its_target_is_not_labelled():
    ep = _episode(0.1)
    assert limit_share(ep.env) < 1.0
    ep.observe()
    thrust, mask = ep.teacher_thrust(LloydPolicy(fine=True))
    assert not mask.any() and not thrust.any()


def test_a_lower_teacher_limit_labels_the_swarms_whose_limit_reaches_it_and_no_others():
    ep = _episode(0.13)  # 4 disks of r 0.13: a limit of about 0.6 on the paper's target
    share = limit_share(ep.env)
    assert 0.3 < share < 1.0
    ep.observe()
    _, mask = ep.teacher_thrust(LloydPolicy(fine=True), share)
    assert mask.tolist() == [1, 1, 1, 1, 0, 0]
    _, mask = ep.teacher_thrust(LloydPolicy(fine=True), share + 0.01)
    assert not mask.any()


def test_a_teacher_limit_is_refused_outside_0_1_or_without_a_teacher(tmp_path, capsys):
    teach = ["--algo", "mappo", "--teacher", "lloyd-fine", "--teacher-coef", "1"]
    refused_train(tmp_path, capsys, [*teach, "--teacher-limit", "0"], "--teacher-limit: must be in (0, 1], got 0.0")
    refused_train(tmp_path, capsys, [*teach, "--teacher-limit", "1.5"], "--teacher-limit: must be in (0, 1]")
    refused_train(tmp_path, capsys, ["--algo", "mappo", "--teacher-limit", "0.8"], "--teacher-limit: says which swarms")


def test_collect_records_the_labels_of_the_full_swarms_states_only():
    eps = [_episode(0.45, 1), _episode(0.1, 2)]
    calls = []

    class Counting(LloydPolicy):
        def act(self, env, obs):
            calls.append(len(obs))
            return super().act(env, obs)

    def idle(obs, alive, rng):
        k, m = alive.shape
        return np.zeros((k, m, 2), np.float32), np.tile(np.eye(5, dtype=np.float32)[4], (k, m, 1)), alive * 0, alive * 0

    roll = collect(eps, idle, np.random.default_rng(0), Counting(fine=True))
    steps = eps[0].env.scenario.max_steps
    assert roll.teach.shape == (steps, 2, 6, 2) and roll.teach_mask.shape == (steps, 2, 6)
    assert roll.teach_mask[:, 0, :4].all() and not roll.teach_mask[:, 0, 4:].any()
    assert not roll.teach_mask[:, 1].any() and len(calls) == steps  # the teacher is asked of the full swarm only
    assert collect([_episode(0.45, 1)], idle, np.random.default_rng(0)).teach is None


def test_the_thrust_gap_is_the_mean_squared_gap_over_labelled_rows_and_a_step_closes_it():
    from agents.mappo import thrust_gap

    torch.manual_seed(0)
    actor = Actor(hidden=(16, 16))
    obs = torch.randn(3, 4, actor.obs_size)
    teach = torch.rand(3, 4, 2) - 0.5
    mask = torch.zeros(3, 4)
    assert thrust_gap(actor.thrust(obs), teach, mask).item() == 0.0
    mask[0, 1] = mask[2, 3] = 1.0
    mu = actor.thrust(obs).detach()
    want = (((mu[0, 1] - teach[0, 1]) ** 2).sum() + ((mu[2, 3] - teach[2, 3]) ** 2).sum()) / 2
    loss = thrust_gap(actor.thrust(obs), teach, mask)
    assert loss.item() == pytest.approx(want.item(), rel=1e-6)
    opt = torch.optim.SGD(actor.parameters(), lr=0.5)
    opt.zero_grad()
    loss.backward()
    opt.step()
    assert thrust_gap(actor.thrust(obs), teach, mask).item() < loss.item()


def _column(run, name):
    """One column of a run's ``updates.csv``, as floats."""
    return [float(row[name]) for row in read_log(run / "updates.csv")]


def test_a_taught_run_logs_the_term_and_its_actor_names_the_teacher(tmp_path):
    cfg = mappo_cfg(4, random_targets=1.0, random_mix="dense", teacher="lloyd-fine", teacher_coef=1.0)
    train_mappo(cfg, tmp_path / "t", progress=False)
    meta = torch.load(tmp_path / "t" / "actor.pt", weights_only=True)["meta"]
    assert meta["teacher"] == "lloyd-fine" and meta["demo_episodes"] == 0
    assert json.loads(meta["config"])["teacher_coef"] == 1.0
    assert all(v > 0 for v in _column(tmp_path / "t", "teacher_loss"))  # dense draws: full swarms, always labelled
    train_mappo(mappo_cfg(2), tmp_path / "u", progress=False)
    assert torch.load(tmp_path / "u" / "actor.pt", weights_only=True)["meta"]["teacher"] is None


def test_the_anchor_holds_exactly_the_rows_the_teacher_leaves(tmp_path):
    from agents.checkpoint import actor_checkpoint, save

    anchor = save(actor_checkpoint(Actor(hidden=(16, 16)), {}), tmp_path / "anchor.pt")
    both = dict(teacher="lloyd-fine", teacher_coef=1.0, anchor=str(anchor), anchor_coef=1.0, failure_prob=0.0)
    train_mappo(mappo_cfg(4, random_targets=1.0, random_mix="dense", **both), tmp_path / "dense", progress=False)
    assert all(v > 0 for v in _column(tmp_path / "dense", "teacher_loss"))
    assert _column(tmp_path / "dense", "anchor_loss") == [0.0] * 4  # every row a full swarm's: all labelled
    train_mappo(mappo_cfg(4, random_targets=1.0, random_mix="sparse", **both), tmp_path / "sparse", progress=False)
    assert _column(tmp_path / "sparse", "teacher_loss") == [0.0] * 4  # none can cover its target
    assert all(v > 0 for v in _column(tmp_path / "sparse", "anchor_loss"))
    meta = torch.load(tmp_path / "sparse" / "actor.pt", weights_only=True)["meta"]
    assert meta["anchor"] == str(anchor) and meta["teacher"] == "lloyd-fine"


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--algo", "mappo", "--teacher-coef", "-1"], "--teacher-coef: must be in [0, 100]"),
        (["--algo", "mappo", "--teacher-coef", "inf"], "--teacher-coef: must be in [0, 100]"),
        (["--algo", "maddpg", "--teacher-coef", "1"], "--teacher-coef: a training option of MAPPO's"),
        (["--algo", "mappo", "--teacher-coef", "1", "--teacher", "idle"], "--teacher: MAPPO's teacher is lloyd"),
        (["--algo", "mappo", "--anchor-coef", "1"], "--anchor-coef: needs --anchor ACTOR.pt"),
        (["--algo", "mappo", "--anchor", "assets/scratch_actor.pt"], "--anchor-coef: needs --anchor ACTOR.pt"),
        (["--algo", "mappo", "--anchor", "a.pt", "--anchor-coef", "-2"], "--anchor-coef: must be in [0, 100]"),
        (["--algo", "maddpg", "--anchor", "a.pt", "--anchor-coef", "1"], "--anchor-coef: a training option of MAPPO"),
        (["--algo", "mappo", "--anchor", "nowhere.pt", "--anchor-coef", "1"], "nowhere.pt: checkpoint file does not"),
    ],
)
def test_a_bad_teacher_option_is_one_line(tmp_path, capsys, extra, needle):
    refused_train(tmp_path, capsys, extra, needle)


def test_a_run_with_a_lower_teacher_limit_is_taught_where_the_swarm_cannot_cover_its_target(tmp_path):
    # paper-exp1-n4's four disks could cover 36% of its target: labelled under a limit of 0.3, not under 1
    plain = dict(random_targets=0.0, failure_prob=0.0, teacher="lloyd-fine", teacher_coef=1.0)
    train_mappo(mappo_cfg(4, teacher_limit=0.3, **plain), tmp_path / "low", progress=False)
    assert all(v > 0 for v in _column(tmp_path / "low", "teacher_loss"))
    meta = torch.load(tmp_path / "low" / "actor.pt", weights_only=True)["meta"]
    assert json.loads(meta["config"])["teacher_limit"] == 0.3
    train_mappo(mappo_cfg(4, **plain), tmp_path / "full", progress=False)
    assert _column(tmp_path / "full", "teacher_loss") == [0.0] * 4
