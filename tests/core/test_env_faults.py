"""Faults and events inside the env: the one comm graph, the one event moment, the env's generator."""

import numpy as np
import pytest

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.events import Event
from sandbox.core.faults import parse_fault_spec
from sandbox.core.observation import OBS_SLICES

LINE = [(-0.6 + 0.15 * i, 0.0) for i in range(8)]  # a chain: each UAV links only to its neighbours


def _scenario(faults=(), events=(), **changes):
    s = load("paper-exp1-n8")
    names = s.agent_names
    parsed = tuple(parse_fault_spec(f, names) if isinstance(f, str) else f for f in faults)
    return s.with_changes(faults=parsed, events=tuple(events), **changes)


def _episode(scenario, seed=3, steps=60, positions=None):
    env = CoverageEnv(scenario)
    env.reset(seed=seed, options={"positions": positions} if positions is not None else None)
    rng = np.random.default_rng(11)
    pos, metrics = [], []
    for _ in range(steps):
        if not env.agents:
            break
        env.step({a: int(rng.integers(5)) for a in env.agents})
        pos.append(env.world.positions().copy())
        metrics.append(env.metrics())
    return np.array(pos), metrics, env


def test_dropout_zero_and_stale_zero_are_no_fault_bit_for_bit():
    base_pos, base_m, _ = _episode(_scenario())
    for spec in ("link_dropout:p=0", "stale_obs:delay=0", "weak_thrust:factor=1"):
        pos, m, _ = _episode(_scenario([spec]))
        assert np.array_equal(pos, base_pos), spec
        assert m == base_m, spec


def test_dropout_one_leaves_every_uav_alone():
    _, m, env = _episode(_scenario(["link_dropout:p=1"]), steps=5)
    assert m[-1]["components"] == m[-1]["alive"] == 8
    own = max(info["own_coverage"] for info in env._infos.values())
    assert m[-1]["connected_coverage"] == pytest.approx(own)
    assert len(env.failed_links) > 0 and len(env.graph.edges) == 0


def test_link_cut_of_a_bridge_splits_the_chain_in_two():
    s = _scenario(["link_cut:pairs=uav_3-uav_4"], comm_range=0.2)
    env = CoverageEnv(s)
    env.reset(seed=0, options={"positions": LINE})
    g = env.graph
    assert g.count == 2
    assert g.labels.tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    assert env.failed_links.tolist() == [[3, 4]]
    # the observation follows: uav_3 sees only its own side
    near = env.observe_all()["uav_3"][OBS_SLICES["neighbours"]].reshape(8, 5)
    assert near[:, 4].sum() == 3


def test_jam_zone_cuts_exactly_the_links_with_an_end_inside():
    s = _scenario(["jam_zone:polygon=-0.01;-1/1;-1/1;1/-0.01;1"], comm_range=0.2)  # x > -0.01: uav_4..7
    env = CoverageEnv(s)
    env.reset(seed=0, options={"positions": LINE})
    inside = {4, 5, 6, 7}
    cut = {tuple(e) for e in env.failed_links.tolist()}
    assert cut == {(3, 4), (4, 5), (5, 6), (6, 7)}
    assert all(not ({a, b} & inside) for a, b in env.live_index[env.graph.edges].tolist())


def test_events_at_a_step_and_on_a_condition():
    events = (
        Event(step=2, kill_where="articulation_point", count=1),
        Event(when="alive <= 7", revive=("uav_0",)),
        Event(step=4, add=((0.5, 0.5),)),
    )
    s = _scenario(events=events, comm_range=0.2)
    env = CoverageEnv(s)
    env.reset(seed=0, options={"positions": LINE})
    for _ in range(2):
        env.step({a: 4 for a in env.agents})
    assert env.event_log[0][0] == 2 and env.event_log[0][1][0] in {f"uav_{i}" for i in range(1, 7)}
    assert "uav_0" in env.agents  # the condition held at once; uav_0 was alive: nothing to revive
    env.step({a: 4 for a in env.agents})
    env.step({a: 4 for a in env.agents})
    assert "uav_8" in env.agents and env.metrics()["alive"] == 8
    # the condition is checked on the state at each moment, before that moment's events: it first holds at 3
    assert [t for t, _ in env.fired] == [2, 3, 4]


def test_revive_brings_a_uav_back_where_it_fell():
    events = (Event(step=1, kill=("uav_2",)), Event(step=3, revive=("uav_2",)))
    env = CoverageEnv(_scenario(events=events))
    env.reset(seed=1)
    env.step({a: 4 for a in env.agents})
    wreck = env.world.positions()[2].copy()
    assert "uav_2" not in env.agents
    for _ in range(2):
        env.step({a: 4 for a in env.agents})
    assert "uav_2" in env.agents and np.allclose(env.world.positions()[2], wreck)


def test_kill_random_draws_the_same_victims_for_a_seed_whatever_the_actions():
    s = _scenario(events=(Event(step=5, kill_random=3),))
    victims = set()
    for actions_seed in (1, 2):
        env = CoverageEnv(s)
        env.reset(seed=42)
        rng = np.random.default_rng(actions_seed)
        for _ in range(5):
            env.step({a: int(rng.integers(5)) for a in env.agents})
        victims.add(env.event_log[0][1])
    assert len(victims) == 1 and len(next(iter(victims))) == 3


def test_thrust_faults_change_the_motion():
    still, _, _ = _episode(_scenario(["stuck_action:action=4"]), steps=10)
    assert np.allclose(still[-1], still[0], atol=1e-9)
    wind, _, _ = _episode(_scenario(["stuck_action:action=4", "wind:force=0.5;0"]), steps=10)
    live_x = wind[-1][:, 0] - wind[0][:, 0]
    assert (live_x > 0.05).all()


def test_faults_are_deterministic_across_runs():
    s = _scenario(["link_burst:p_fail=0.2,mean_outage=4", "position_noise:std=0.02"])
    a = _episode(s, seed=5)
    b = _episode(s, seed=5)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
