"""``learned-sym``: an actor flown as the mean of its views under the square's eight symmetries (agents/symmetric.py)."""

import numpy as np
import pytest
import torch

from agents.learned import LearnedPolicy
from agents.links import kept_thrust
from agents.lloyd import step_model
from agents.maddpg import mean_thrust
from agents.policies import make_policy
from agents.symmetric import D4, SymmetricPolicy, view_maps
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_SIZE, OBS_SLICES, coverage_views

RNG = np.random.default_rng(0)


def turned(o, m):
    src, sign = view_maps(m)
    return o[..., src] * sign


def test_the_eight_views_form_the_square_symmetry_group():
    assert len({tuple(m.ravel()) for m in D4}) == 8
    o = RNG.normal(size=(5, OBS_SIZE))
    for a in D4:
        src, _ = view_maps(a)
        assert sorted(src) == list(range(OBS_SIZE))  # a signed permutation of the columns
        for b in D4:
            assert np.array_equal(turned(turned(o, b), a), turned(o, a @ b))  # T_a T_b = T_ab


def test_the_flown_thrust_turns_with_the_view():
    policy = SymmetricPolicy(LearnedPolicy.from_checkpoint(None))
    o = RNG.normal(size=(6, OBS_SIZE)).astype(np.float32)
    base = policy.flown_thrust(o)
    for m in D4:
        assert np.allclose(policy.flown_thrust(turned(o, m)), base @ m.T, atol=1e-6)
    with torch.no_grad():
        plain = policy.actor.thrust(torch.from_numpy(o)).numpy()
    assert not np.allclose(plain, base, atol=1e-3)  # the actor alone is not equivariant


def test_the_inspector_shows_the_flown_weights_whose_mean_thrust_is_the_thrust_flown():
    policy = SymmetricPolicy(LearnedPolicy.from_checkpoint(None))
    o = RNG.normal(size=(6, OBS_SIZE)).astype(np.float32)
    o[:, OBS_SLICES["fleet_share"]] = 0.5  # groups short of the fleet: the sixth step is on offer
    w = policy.weights(o)
    assert np.allclose(w.sum(1), 1.0) and w.shape == (6, policy.actor.actions)
    with torch.no_grad():
        flown = mean_thrust(torch.log(torch.from_numpy(w)), torch.from_numpy(o), policy.actor.toward).numpy()
    assert np.allclose(flown, policy.flown_thrust(o), atol=1e-5)
    assert not np.allclose(w, LearnedPolicy.weights(policy, o), atol=1e-3)  # not the actor's own weights


def _observe(target, spawn):
    s = load("default").with_changes(target=target, holes=(), spawn=spawn, count=len(spawn), comm_range=0.6)
    env = CoverageEnv(s)
    obs, _ = env.reset(seed=0)
    return np.stack([obs[f"uav_{k}"] for k in range(len(spawn))])


@pytest.mark.parametrize("k", range(1, 8))
def test_a_turned_world_is_seen_as_the_turned_view(k):
    m = D4[k]
    target = ((-0.6, -0.3), (0.7, -0.4), (0.5, 0.5), (-0.2, 0.6), (-0.5, 0.1))
    spawn = ((0.1, 0.0), (0.35, 0.1), (-0.2, 0.25), (0.0, -0.3))
    o = _observe(target, spawn)
    ot = _observe(tuple(tuple(m @ p) for p in target), tuple(tuple(m @ p) for p in spawn))
    # the views the env counts on a grid fixed to the world's axes (gaps, open ground, the cell) are checked below
    exact = [s for key, s in OBS_SLICES.items() if key not in ("gaps", "open_near", "cell_centroid", "cell_area")]
    cols = np.concatenate([np.arange(s.start, s.stop) for s in exact])
    assert np.allclose(turned(o, m)[:, cols], ot[:, cols], atol=1e-3)  # disks as polygons: own coverage to 3e-4
    assert not np.allclose(o[:, cols], ot[:, cols], atol=1e-3)  # the world did turn
    # the gap and open views of points that turn with the UAVs: their sectors are permuted as the view says
    pos, labels = np.array(spawn), np.array([0, 0, 0, 1])
    points = RNG.uniform(-1, 1, (400, 2))
    views = [coverage_views(p, labels, q, 0.12, 0.01) for p, q in ((pos, points), (pos @ m.T, points @ m.T))]
    full = np.zeros((2, 4, OBS_SIZE))
    for v, (gap, near) in zip(full, views):
        v[:, OBS_SLICES["gaps"]], v[:, OBS_SLICES["open_near"]] = gap, near
    assert full[0].any() and np.allclose(turned(full[0], m), full[1])
    assert np.allclose(turned(o, m)[:, OBS_SLICES["cell_centroid"]], ot[:, OBS_SLICES["cell_centroid"]], atol=0.1)


def test_learned_sym_flies_the_flown_thrust_through_the_small_swarm_hold():
    env = CoverageEnv(load("paper-exp1-n4"))
    policy = make_policy("learned-sym", env)
    obs, _ = env.reset(seed=1)
    policy.reset(env, seed=1)
    assert policy.name == "learned-sym" and isinstance(policy.inner, SymmetricPolicy)
    for _ in range(20):
        names = [f"uav_{g}" for g in env.live_index.tolist()]
        flown = policy.inner.flown_thrust(np.stack([obs[a] for a in names]))
        want = kept_thrust(env, flown, step_model(env.scenario.dt), compact=True)  # 4 UAVs: held within 3r
        acts = policy.act(env, obs)
        assert np.allclose(np.stack([acts[a] for a in names]), want, atol=1e-6)
        obs, *_ = env.step(acts)
