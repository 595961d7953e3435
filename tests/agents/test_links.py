"""``learned-links``, ``learned-compact`` and ``learned-compact-small``: an actor's thrust kept within its spanning-tree
links (agents/links.py)."""

import numpy as np
import pytest

from agents.links import HOLD, SLACK, SMALL, LinkKeptPolicy, keep_links
from agents.lloyd import longest_link, predicted, spanning_forest, step_model
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.graph import comm_graph, components

MODEL = step_model(0.1)


def whole(nxt, rest, safe):
    """Whether UAVs linked where both their next positions and their rest points lie within ``safe`` form one group."""
    d = np.maximum(*(np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1)) for p in (nxt, rest)))
    i, j = np.nonzero(np.triu(d <= safe, 1))
    return components(len(nxt), np.stack([i, j], axis=1))[1] == 1


def test_kept_thrust_keeps_each_group_whole_and_leaves_groups_that_hold_alone():
    rng = np.random.default_rng(3)
    rc = 0.5
    safe = rc * (1 - SLACK)
    checked = {"free": 0, "kept": 0}
    for _ in range(200):
        pos = np.cumsum(rng.uniform(-0.35, 0.35, (6, 2)), axis=0)  # a loose chain, some links near the range
        vel = rng.uniform(-0.1, 0.1, (6, 2))
        labels = comm_graph(pos, rc).labels
        order, parent = spanning_forest(pos, rc, labels)
        thrust = rng.uniform(-1, 1, (6, 2))
        kept = keep_links(pos, vel, labels, thrust, rc, MODEL)
        nxt, rest = predicted(pos, vel, kept, MODEL)
        own_n, own_r = predicted(pos, vel, thrust, MODEL)
        before = pos + MODEL[4] * vel  # the rest points before the step
        for k in np.unique(labels):
            m = labels == k
            if whole(own_n[m], own_r[m], safe):
                assert np.array_equal(kept[m], thrust[m])  # the group holds as asked: flown as asked
                checked["free"] += 1
                continue
            tree = [(i, parent[i]) for i in np.flatnonzero(m) if parent[i] >= 0]
            if all(np.hypot(*(before[i] - before[j])) <= safe for i, j in tree):  # its tree held at rest ...
                assert whole(nxt[m], rest[m], safe)  # ... the group holds after the step
                checked["kept"] += 1
    assert checked["free"] >= 5 and checked["kept"] >= 5  # both cases arise in these draws


class Scatter:
    """Every UAV at full thrust away from the swarm's centroid: a swarm that falls apart on its own."""

    name = "scatter"

    def reset(self, env, seed=None):
        pass

    def act(self, env, obs):
        st = env.state_arrays()
        pos = st["positions"][st["live_index"]]
        away = pos - pos.mean(axis=0)
        away /= np.maximum(np.hypot(*away.T), 1e-9)[:, None]
        return {f"uav_{g}": away[k].astype(np.float32) for k, g in enumerate(st["live_index"].tolist())}


def test_a_swarm_that_scatters_on_its_own_stays_one_component_with_its_links_kept():
    def components(policy):
        grid = tuple((0.15 * (k % 4) - 0.2, 0.15 * (k // 4)) for k in range(8))  # 8 UAVs 0.15 apart
        env = CoverageEnv(load("default").with_changes(spawn=grid))
        obs, _ = env.reset(seed=0)
        policy.reset(env, seed=0)
        assert env.metrics()["components"] == 1
        out = []
        for _ in range(60):
            obs, *_ = env.step(policy.act(env, obs))
            out.append(env.metrics()["components"])
        return np.array(out)

    assert components(Scatter()).max() > 1  # left alone it splits
    assert (components(LinkKeptPolicy(Scatter())) == 1).all()  # kept, it stays one group every step


def test_a_uav_touching_another_flies_as_the_actor_asks():
    pos = np.array([[0.0, 0.0], [0.45, 0.0], [0.5, 0.05]])  # 1 and 2 touch; 1 is near the range of 0
    vel = np.zeros((3, 2))
    labels = np.zeros(3, dtype=np.int64)
    thrust = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])  # 0 and 1 fly apart: the link would break
    kept = keep_links(pos, vel, labels, thrust, 0.5, MODEL)
    assert not np.array_equal(kept, thrust)  # free UAVs: held
    touching = np.array([False, True, True])
    assert np.array_equal(keep_links(pos, vel, labels, thrust, 0.5, MODEL, touching)[1], thrust[1])


def _longest_links(policy, steps=60, n=8, kill_at=None):
    """The longest spanning-tree link of ``n`` UAVs on ``default`` (r 0.12, range 0.5), each step, under ``policy``;
    ``kill_at``: the step before which the last UAV is killed."""
    grid = tuple((0.15 * (k % 4) - 0.2, 0.15 * (k // 4)) for k in range(n))
    env = CoverageEnv(load("default").with_changes(count=n, spawn=grid))
    obs, _ = env.reset(seed=0)
    policy.reset(env, seed=0)
    out = []
    for t in range(steps):
        if t == kill_at:
            env.kill(f"uav_{n - 1}")
            obs = env.observe_all()
        obs, *_ = env.step(policy.act(env, obs))
        out.append(longest_link(env.world.positions()[env.live_index]))
    return np.array(out)


def test_compact_links_hold_a_scattering_swarm_within_3r_where_kept_links_let_it_stretch_to_the_range():
    assert HOLD * 2 * 0.12 == pytest.approx(0.36)
    stretched = _longest_links(LinkKeptPolicy(Scatter()))
    compact = _longest_links(LinkKeptPolicy(Scatter(), "learned-compact"))
    assert stretched[-20:].min() > 0.45  # the range less its slack is 0.495
    assert compact.max() <= 0.36 + 0.005 and compact[-20:].min() > 0.33  # held at 3r, and spread up to it
    assert LinkKeptPolicy(Scatter(), "learned-compact").name == "learned-compact"


def test_a_compact_group_spaced_under_its_hold_flies_as_asked():
    pos = np.array([[0.0, 0.0], [0.2, 0.0], [0.1, 0.17]])  # 0.2 apart: under a hold of 0.36
    vel = np.zeros((3, 2))
    thrust = np.array([[0.3, 0.1], [-0.2, 0.2], [0.1, -0.3]])  # drawing together
    labels = np.zeros(3, dtype=np.int64)
    assert np.array_equal(keep_links(pos, vel, labels, thrust, 0.5, MODEL, hold=0.36), thrust)
    apart = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # flying apart: held at 0.36, not at the range
    assert np.array_equal(keep_links(pos, vel, labels, apart, 0.5, MODEL), apart)
    assert not np.array_equal(keep_links(pos, vel, labels, apart, 0.5, MODEL, hold=0.36), apart)


def test_compact_small_holds_a_swarm_of_up_to_SMALL_and_lets_a_larger_one_stretch():
    def flown(name, n, kill_at=None):
        return _longest_links(LinkKeptPolicy(Scatter(), name), steps=40, n=n, kill_at=kill_at)

    assert SMALL == 8
    small, large = flown("learned-compact-small", 8), flown("learned-compact-small", 9)
    assert np.array_equal(small, flown("learned-compact", 8))  # up to SMALL: the 3r hold, step for step
    assert np.array_equal(large, flown("learned-links", 9))  # above it: the comm range alone, step for step
    assert small.max() <= 0.36 + 0.005 and large[-10:].min() > 0.45
    cut = flown("learned-compact-small", 9, kill_at=20)  # counted every step: cut to 8, the swarm is held
    assert np.array_equal(cut[:20], large[:20]) and cut[19] > 0.45
    assert cut[-5:].max() <= 0.36 + 0.005


def test_an_unknown_link_policy_is_refused():
    with pytest.raises(ValueError, match="'learned-tight' is not one of learned-links, learned-compact"):
        LinkKeptPolicy(Scatter(), "learned-tight")
