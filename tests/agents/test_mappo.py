"""MAPPO: the centralised value for any swarm size, GAE, value normalisation, the difference reward, the loop."""

import json

import numpy as np
import pytest
import torch

from agents.checkpoint import load_actor
from agents.config import TrainConfig
from agents.learned import LearnedPolicy
from agents.mappo import MAPPO, CentralValue, ValueNorm, gae
from agents.rewards import difference_rewards
from agents.rollout import Episode
from agents.train_mappo import train_mappo
from agents.vec_rollout import collect
from sandbox import CoverageEnv, load_scenario
from sandbox.cli import main
from sandbox.core.env import OBS_SIZE
from tests.helpers import ROOT, read_log
from tests.helpers import mappo_cfg as _cfg


@pytest.mark.parametrize("n", [2, 40])
def test_central_value_takes_any_swarm_size_and_ignores_dead_slots(n):
    torch.manual_seed(0)
    value = CentralValue(hidden=(16, 16))
    obs = torch.randn(3, n + 2, OBS_SIZE)
    alive = torch.ones(3, n + 2)
    alive[:, n:] = 0.0  # two dead slots
    v = value(obs, alive)
    assert v.shape == (3, n + 2) and torch.isfinite(v).all()
    junk = obs.clone()
    junk[:, n:] = 100.0  # what a dead slot holds does not matter
    assert torch.allclose(value(junk, alive)[:, :n], v[:, :n], atol=1e-5)
    perm = torch.randperm(n)
    shuffled = value(obs[:, perm], alive[:, perm])
    assert torch.allclose(shuffled, v[:, :n][:, perm], atol=1e-5)  # slot order does not matter


def test_gae_matches_a_hand_computation_and_stops_at_a_death():
    gamma, lam = 0.9, 0.8
    rew = np.array([[[1.0, 1.0]], [[2.0, 0.0]]], dtype=np.float32)  # (T=2, K=1, M=2)
    val = np.array([[[0.5, 0.5]], [[1.0, 0.0]]], dtype=np.float32)
    alive = np.array([[[1.0, 1.0]], [[1.0, 0.0]]], dtype=np.float32)  # slot 1 dies after step 0
    last_val, last_alive = np.array([[3.0, 0.0]], dtype=np.float32), np.array([[1.0, 0.0]], dtype=np.float32)
    adv, ret = gae(rew, val, alive, last_val, last_alive, gamma, lam)
    d1 = 2.0 + gamma * 3.0 - 1.0
    d0 = 1.0 + gamma * 1.0 - 0.5
    assert adv[1, 0, 0] == pytest.approx(d1) and adv[0, 0, 0] == pytest.approx(d0 + gamma * lam * d1)
    assert adv[0, 0, 1] == pytest.approx(1.0 - 0.5)  # no future after its death
    assert adv[1, 0, 1] == 0.0 and ret[1, 0, 1] == 0.0
    assert ret[0, 0, 0] == pytest.approx(adv[0, 0, 0] + 0.5)


def test_value_norm_tracks_the_moments_of_all_batches_and_inverts():
    norm = ValueNorm()
    rng = np.random.default_rng(0)
    a, b = rng.normal(5, 2, 300), rng.normal(-1, 4, 500)
    norm.update(torch.tensor(a, dtype=torch.float32))
    norm.update(torch.tensor(b, dtype=torch.float32))
    both = np.concatenate([a, b])
    assert float(norm.mean) == pytest.approx(both.mean(), abs=1e-3)
    assert float(norm.var) == pytest.approx(both.var(), rel=1e-3)
    x = torch.tensor([0.0, 3.0, -7.0])
    assert torch.allclose(norm.denormalize(norm.normalize(x)), x, atol=1e-4)


def _env_at(positions, comm=0.5, radius=0.12):
    s = load_scenario(ROOT / "scenarios" / "default.toml")
    s = s.with_changes(count=len(positions), comm_range=comm, coverage_radius=radius)
    env = CoverageEnv(s)
    env.reset(seed=0, options={"positions": positions})
    return env


def test_difference_reward_pays_spreading_out_and_nothing_outside_the_best_component():
    from agents.rewards import target_points

    # the default target is the 1 x 0.5 rectangle at the origin
    env = _env_at([(-0.3, 0.0), (-0.28, 0.0), (0.1, 0.0), (0.9, 0.9)])
    pts = target_points(env)
    d = difference_rewards(env, pts, np.ones(4))
    assert d[3] == 0.0  # far away, out of range, covers nothing
    assert d[2] > d[0] > 0 and d[2] > d[1] > 0  # the two overlapping UAVs each add only their own crescent
    # a bridge: removing the middle UAV splits the chain, so it is paid for the side it connects
    chain = _env_at([(-0.4, 0.0), (0.0, 0.0), (0.4, 0.0)], comm=0.45)
    d = difference_rewards(chain, target_points(chain), np.ones(3))
    assert d[1] > d[0] and d[1] > d[2]


def test_lockstep_rollout_pads_smaller_swarms_with_dead_slots():
    scen = [load_scenario(ROOT / "scenarios" / f"paper-exp1-n{n}.toml") for n in (4, 8)]
    rng = np.random.default_rng(0)
    algo = MAPPO((16, 16), dist="categorical")
    roll = collect([Episode(CoverageEnv(s), rng, 8, 0.0) for s in scen], algo.act, rng)
    assert roll.obs.shape == (150, 2, 8, OBS_SIZE) and roll.act.shape == (150, 2, 8)
    assert roll.alive[:, 0].sum(-1).tolist() == [4.0] * 150 and roll.alive[:, 1].sum(-1).tolist() == [8.0] * 150
    assert (roll.rew[:, 0, 4:] == 0).all() and (roll.act >= 0).all() and (roll.act < 5).all()


def test_tiny_mappo_run_writes_self_describing_checkpoints_that_fly(tmp_path):
    out = tmp_path / "run"
    train_mappo(_cfg(6, snapshots=(0, 4), eval_every=4, eval_episodes=1), out, progress=False)
    actor, meta = load_actor(out / "actor.pt")
    assert meta["algo"] == "mappo" and meta["demo_episodes"] == 0 and meta["teacher"] is None
    assert meta["episodes"] == 6 and meta["figures"]["episodes"] == 6 and "eval" in meta["figures"]
    assert load_actor(out / "actor_ep0.pt")[1]["episodes"] == 0 and load_actor(out / "actor_ep4.pt")[1]["episodes"] == 4
    assert [int(r["episode"]) for r in read_log(out / "log.csv")] == [1, 2, 3, 4, 5, 6]
    assert {int(r["episode"]) for r in read_log(out / "eval.csv")} == {4, 6}
    upd = read_log(out / "updates.csv")
    assert upd and all(np.isfinite(float(r["value_loss"])) and float(r["entropy"]) > 0 for r in upd)
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml"))
    obs, _ = env.reset(seed=0)
    acts = LearnedPolicy(actor).act(env, obs)
    assert set(acts) == set(env.agents) and all(np.isfinite(a).all() for a in acts.values())


def test_a_run_on_the_sparse_mix_trains_on_random_swarms_and_records_the_mix(tmp_path):
    out = tmp_path / "run"
    train_mappo(_cfg(4, random_targets=1.0, random_mix="sparse", reward="difference"), out, progress=False)
    meta = load_actor(out / "actor.pt")[1]
    assert meta["mix"]["random_mix"] == "sparse"
    rows = read_log(out / "log.csv")
    assert [r["scenario"] for r in rows] == ["random"] * 4 and len({r["agents"] for r in rows}) > 1


def test_a_snapshot_keeps_its_train_state_and_a_warm_start_from_it_flies_the_snapshot(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    train_mappo(_cfg(6, snapshots=(4,)), first, progress=False)
    snap = load_actor(first / "actor_ep4.pt")[0].state_dict()
    assert not all(torch.equal(snap[k], v) for k, v in load_actor(first / "actor.pt")[0].state_dict().items())
    cfg = _cfg(2, snapshots=(0,), warm_start=str(first / "train_state_ep4.pt"))
    train_mappo(cfg, second, progress=False)
    start, meta = load_actor(second / "actor_ep0.pt")[0].state_dict(), load_actor(second / "actor.pt")[1]
    assert all(torch.equal(start[k], snap[k]) for k in snap)  # the warm start begins at the snapshot
    assert meta["warm_start"]["episodes"] == 4


def test_mappo_resume_equals_an_uninterrupted_run(tmp_path):
    straight, split = tmp_path / "straight", tmp_path / "split"
    cfg = _cfg(6, checkpoint_every=100, reward="difference")
    train_mappo(cfg, straight, progress=False)
    assert train_mappo(cfg, split, progress=False, stop_after=2)["episodes"] == 2
    train_mappo(cfg, split, resume=True, progress=False)
    a, b = load_actor(straight / "actor.pt")[0].state_dict(), load_actor(split / "actor.pt")[0].state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    drop = lambda rows: [{k: v for k, v in r.items() if k != "seconds"} for r in rows]  # noqa: E731 - wall time
    assert drop(read_log(straight / "log.csv")) == drop(read_log(split / "log.csv"))


def test_a_symmetric_run_samples_around_and_learns_the_thrust_learned_sym_flies(tmp_path):
    from agents.symmetric import D4, SymmetricPolicy, symmetric_thrust, view_maps

    algo = MAPPO((16, 16), symmetric=True)
    obs = np.random.default_rng(0).normal(size=(3, 4, OBS_SIZE)).astype(np.float32)
    flown = SymmetricPolicy(LearnedPolicy(algo.actor)).flown_thrust(obs.reshape(-1, OBS_SIZE)).reshape(3, 4, 2)
    assert np.allclose(algo.mean_thrust(torch.from_numpy(obs)).detach().numpy(), flown, atol=1e-6)
    for m in D4:  # the policy itself turns with the view: a turned view's thrust is the thrust turned
        src, sign = view_maps(m)
        turned = torch.from_numpy((obs[..., src] * sign).astype(np.float32))
        assert np.allclose(algo.mean_thrust(turned).detach().numpy(), flown @ m.T, atol=1e-5)
    a, _, logp, _ = algo.act(obs, np.ones((3, 4), np.float32), np.random.default_rng(1))
    assert np.allclose(algo.log_prob_entropy(torch.from_numpy(obs), torch.from_numpy(a))[0].detach().numpy(), logp,
                       atol=1e-5)  # fmt: skip
    runs = {name: tmp_path / name for name in ("sym", "sym-again", "plain")}
    for name, out in runs.items():
        kw = dict(anchor="assets/scratch_actor.pt", anchor_coef=1.0, eval_every=2, eval_episodes=1)
        train_mappo(_cfg(2, symmetric=name != "plain", **kw), out, progress=False)
    weights = {name: load_actor(out / "actor.pt")[0].state_dict() for name, out in runs.items()}
    assert all(torch.equal(weights["sym"][k], weights["sym-again"][k]) for k in weights["sym"])  # reproducible
    assert not all(torch.equal(weights["sym"][k], weights["plain"][k]) for k in weights["sym"])
    meta = load_actor(runs["sym"] / "actor.pt")[1]
    assert meta["mix"]["symmetric"] is True and load_actor(runs["plain"] / "actor.pt")[1]["mix"]["symmetric"] is False
    actor = load_actor(runs["sym"] / "actor.pt")[0]
    assert not torch.allclose(symmetric_thrust(actor, torch.from_numpy(obs)), actor.thrust(torch.from_numpy(obs)))


def test_train_cli_selects_mappo_and_refuses_what_only_the_other_learner_has(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", "paper-exp1-n4", "--algo", "mappo", "--episodes", "2", "--envs", "2", "--hidden", "8"]
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    assert load_actor(out / "actor.pt")[1]["algo"] == "mappo"
    capsys.readouterr()
    for extra, needle in [
        (["--algo", "mappo", "--demo-episodes", "3"], "--demo-episodes: the imitation recipe is MADDPG's"),
        (["--algo", "mappo", "--clip", "0"], "--clip: must be in (0, 1]"),
        (["--algo", "maddpg", "--eval-every", "5"], "--eval-every: the periodic evaluation is MAPPO's"),
        (["--algo", "mappo", "--dist", "categorical", "--symmetric"], "--symmetric: averages the Gaussian policy's"),
    ]:
        rc = main(["train", "paper-exp1-n4", "--episodes", "2", "--out", str(tmp_path / "x"), *extra])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and needle in err and "\n" not in err, err
    assert not (tmp_path / "x").exists()


def test_bench_prints_both_learners_speeds(capsys):
    from agents.bench import bench_learners

    res = bench_learners(TrainConfig(scenarios=["paper-exp1-n4"], hidden=(8,), batch_size=32), 0.05, (1, 2))
    text = capsys.readouterr().out
    assert "MADDPG  updates" in text and "MAPPO   rollout" in text
    assert all(v > 0 for v in res.values()) and "mappo_rollout_steps_per_s_k2" in res


@pytest.mark.parametrize("dist", ["gaussian", "categorical"])
def test_sampled_actions_log_probs_agree_with_the_loss_and_fly_the_weights_given(dist):
    algo = MAPPO((16, 16), dist=dist)
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(3, 5, OBS_SIZE)).astype(np.float32)
    a, weights, logp, _ = algo.act(obs, np.ones((3, 5), dtype=np.float32), rng)
    new, ent = algo.log_prob_entropy(torch.from_numpy(obs), torch.from_numpy(a))
    assert np.allclose(new.detach().numpy(), logp, atol=1e-4)  # PPO's ratio is 1 before the first step
    assert weights.shape == (3, 5, 5) and np.allclose(weights.sum(-1), 1.0, atol=1e-5) and (weights >= 0).all()
    assert (ent > 0).all()
    if dist == "gaussian":  # the mean thrust is what the flown actor applies
        from agents.maddpg import mean_thrust, soft_to_thrust

        with torch.no_grad():
            m = mean_thrust(algo.actor(torch.from_numpy(obs))).numpy()
        flown = LearnedPolicy(algo.actor).weights(obs.reshape(-1, OBS_SIZE))
        assert np.allclose(soft_to_thrust(flown), m.reshape(-1, 2), atol=1e-5)


def test_wide_mix_spans_swarm_sizes_radii_and_comm_ranges_inside_the_world():
    import shapely

    from agents.targets import wide_scenario

    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml")
    rng = np.random.default_rng(0)
    mix = [wide_scenario(base, rng) for _ in range(60)]
    counts = [s.count for s in mix]
    assert min(counts) == 2 and max(counts) >= 20 and all(c <= 32 for c in counts)
    assert all(0.05 <= s.coverage_radius <= 0.15 and 2 * s.coverage_radius - 1e-3 <= s.comm_range <= 1.0 for s in mix)
    for s in mix:
        poly = s.target_polygon()
        assert poly.is_valid and shapely.Point(0, 0).buffer(0.96).contains(poly)


def test_the_bundled_scratch_actor_is_mappo_from_scratch_and_flies_as_the_mappo_policy():
    from agents.learned import SCRATCH_ACTOR
    from agents.policies import make_policy

    actor, meta = load_actor(SCRATCH_ACTOR)
    assert meta["algo"] == "mappo" and meta["demo_episodes"] == 0 and meta["teacher"] is None
    assert meta["episodes"] > 0 and meta["eval"]["scenarios"] and "mix" in meta
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
    obs, _ = env.reset(seed=0)
    policy = make_policy("mappo", env)
    assert policy.name == "mappo"
    acts = policy.act(env, obs)
    assert set(acts) == set(env.agents) and all(np.isfinite(a).all() for a in acts.values())


def test_batched_rollout_bench_counts_every_env_step():
    from agents.bench import batched_rollout_steps_per_s, random_discrete_act

    rng = np.random.default_rng(0)
    a, w, lp, v = random_discrete_act(np.zeros((3, 4, 80)), np.ones((3, 4)), rng)
    assert a.shape == (3, 4) and np.array_equal(w.argmax(-1), a) and np.array_equal(w.sum(-1), np.ones((3, 4)))
    assert not lp.any() and not v.any()
    assert batched_rollout_steps_per_s(2, "paper-exp1-n4", steps=5) > 0


def test_the_default_actor_is_its_own_bundled_file_and_the_menu_lists_each_actor_once():
    from agents.learned import BUNDLED
    from agents.policies import available_policies, bundled_twin, make_policy

    # README: the default (ZF6 soup) is a student of lloyd-fine in full swarms, so not the from-scratch file
    assert BUNDLED["learned"].read_bytes() != BUNDLED["mappo"].read_bytes()
    _, meta = load_actor(BUNDLED["learned"])
    assert meta["algo"] == "mappo" and meta["teacher"] == "lloyd-fine" and meta["demo_episodes"] == 0
    assert json.loads(meta["config"])["teacher_coef"] > 0 and len(meta["eval"]["scenarios"]) == 37
    _, meta = load_actor(BUNDLED["mappo"])
    assert meta["algo"] == "mappo" and meta["demo_episodes"] == 0 and meta["teacher"] is None
    _, meta = load_actor(BUNDLED["imitation"])
    assert meta["config"] and '"teacher": "lloyd-fine"' in meta["config"]
    menu = available_policies()
    assert menu[:4] == ["learned", "mappo", "maddpg", "imitation"] and {"lloyd", "lloyd-fine"} <= set(menu)
    assert all(bundled_twin(n) is None for n in ("learned", "mappo", "imitation", "maddpg"))
    _, meta = load_actor(BUNDLED["maddpg"])
    assert meta["algo"] == "maddpg" and meta["demo_episodes"] == 0 and meta["teacher"] is None
    assert '"reward": "difference"' in meta["config"] and len(meta["eval"]["scenarios"]) == 19
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
    assert make_policy("learned", env).label == "learned"
    assert make_policy("mappo", env).label == "mappo" and make_policy("imitation", env).label == "imitation"
    assert make_policy("learned", env, actor=str(BUNDLED["imitation"])).label == "learned"


def test_std_max_caps_the_exploration_spread_and_resumes_a_run_with_the_cap(tmp_path, capsys):
    capped = MAPPO((8,), std_max=0.1)
    assert np.allclose(capped.std().exp().detach().numpy(), 0.1)  # the learned 0.5 is clamped to the cap
    assert np.allclose(MAPPO((8,)).std().exp().detach().numpy(), 0.5)  # the default cap leaves it alone
    rng = np.random.default_rng(3)
    obs = rng.normal(size=(50, 4, OBS_SIZE)).astype(np.float32)
    a, *_ = capped.act(obs, np.ones((50, 4), dtype=np.float32), rng)
    with torch.no_grad():
        from agents.maddpg import mean_thrust

        mean = mean_thrust(capped.actor(torch.from_numpy(obs))).numpy()
    assert 0.08 < np.std(a - mean) < 0.12
    out = tmp_path / "run"
    train_mappo(_cfg(4, checkpoint_every=2), out, progress=False)
    train_mappo(_cfg(6, checkpoint_every=2, std_max=0.2), out, resume=True, progress=False)
    state = torch.load(out / "train_state.pt", weights_only=True)
    assert state["episode"] == 6 and '"std_max": 0.2' in state["config"]
    rc = main(["train", "paper-exp1-n4", "--algo", "mappo", "--std-max", "0", "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "--std-max: must be in [0.05, 1.65]" in err and "\n" not in err and not (tmp_path / "x").exists()


def test_warm_start_widens_a_v2_run_to_the_gap_view_and_flies_as_it_did(tmp_path, capsys):
    from agents.checkpoint import read_train_state, save
    from sandbox.core.observation import BASE_OBS_SIZE

    src = tmp_path / "src"
    train_mappo(_cfg(2, checkpoint_every=2), src, progress=False)
    state = torch.load(src / "train_state.pt", weights_only=True)
    learner = state["learner"]  # narrowed to the v2 observation: the run W was made with
    learner["actor"]["net.0.weight"] = learner["actor"]["net.0.weight"][:, :BASE_OBS_SIZE].clone()
    learner["value"]["encode.0.weight"] = learner["value"]["encode.0.weight"][:, :BASE_OBS_SIZE].clone()
    w = learner["value"]["net.0.weight"]
    learner["value"]["net.0.weight"] = torch.cat([w[:, :BASE_OBS_SIZE], w[:, OBS_SIZE:]], 1).clone()
    save(state, src / "narrow.pt")
    read_train_state(src / "narrow.pt", "mappo-shared-deepsets-value")
    out = tmp_path / "warm"
    train_mappo(_cfg(2, warm_start=str(src / "narrow.pt"), snapshots=(0,)), out, progress=False)
    first, meta = load_actor(out / "actor_ep0.pt")
    narrow = torch.nn.Linear(BASE_OBS_SIZE, 16)
    obs = torch.randn(7, OBS_SIZE)
    with torch.no_grad():
        narrow.weight.copy_(learner["actor"]["net.0.weight"]), narrow.bias.copy_(learner["actor"]["net.0.bias"])
        assert torch.allclose(first.net[0](obs), narrow(obs[:, :BASE_OBS_SIZE]), atol=1e-6)
    final_meta = load_actor(out / "actor.pt")[1]
    assert final_meta["warm_start"]["episodes"] == 2 and final_meta["warm_start"]["obs_size"] == BASE_OBS_SIZE
    assert final_meta["demo_episodes"] == 0 and final_meta["teacher"] is None
    rc = main(["train", "paper-exp1-n4", "--warm-start", str(src / "narrow.pt"), "--out", str(tmp_path / "x")])
    assert rc == 2 and "--warm-start: starts MAPPO (--algo mappo)" in capsys.readouterr().err
    rc = main(
        [
            "train",
            "paper-exp1-n4",
            "--algo",
            "mappo",
            "--warm-start",
            str(src / "log.csv"),
            "--out",
            str(tmp_path / "y"),
        ]
    )
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "log.csv: truncated or not a torch training state" in err and "\n" not in err


def test_the_rendezvous_pull_is_potential_shaping_toward_the_centroid_for_groups_short_of_the_fleet():
    from agents.rewards import PULL, rendezvous_potential
    from sandbox.core.catalog import load
    from sandbox.core.observation import OBS_SLICES

    def episode(reward):  # comm range 0.25 on a random spawn: several groups; the same seed, the same spawn
        return Episode(CoverageEnv(load("holdout-r008-n8-s")), np.random.default_rng(0), 8, 0.0, reward, gamma=0.9)

    diff, rend = episode("difference"), episode("rendezvous")
    go = np.tile([0.0, 0.0, 0.0, 1.0, 0.0], (8, 1))  # everyone east
    for _ in range(3):
        o_d, _ = diff.observe()
        r_d, n_d, _ = diff.step(go)
        o_r, _ = rend.observe()
        r_r, n_r, alive = rend.step(go)
        assert np.array_equal(o_d, o_r) and np.array_equal(n_d, n_r)
        want = 0.9 * rendezvous_potential(n_r) - rendezvous_potential(o_r)
        assert np.allclose(r_r - r_d, want * alive, atol=1e-5)
    share = n_r[:, OBS_SLICES["fleet_share"].start]
    dist = np.linalg.norm(n_r[:, OBS_SLICES["target_centroid"]], axis=1)
    assert (share < 1).any() and np.allclose(rendezvous_potential(n_r), -PULL * (1 - share) * dist)
    assert (
        rendezvous_potential(np.where(np.arange(n_r.shape[1]) == OBS_SLICES["fleet_share"].start, 1.0, n_r)).max() == 0
    )
    strong = Episode(
        CoverageEnv(load("holdout-r008-n8-s")), np.random.default_rng(0), 8, 0.0, "rendezvous", 0.0, 0.9, 30.0
    )
    for _ in range(3):  # --pull 30: three times the shaping of the default pull, the same spawn and flight
        o_s, _ = strong.observe()
        r_s, n_s, _ = strong.step(go)
    assert np.allclose(r_s - r_d, 3 * (r_r - r_d), atol=1e-4) and np.abs(r_r - r_d).max() > 0.01
    assert TrainConfig().pull == PULL  # the option's default is the documented pull
