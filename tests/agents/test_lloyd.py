"""The Lloyd baseline: physics model, spanning forest, coverage and connectivity."""

import numpy as np
import pytest
import shapely

from agents.evaluate import evaluate
from agents.lloyd import LloydPolicy, rest_pulse, spanning_forest
from sandbox import CoverageEnv
from sandbox.core.catalog import load
from sandbox.core.world import STAY


def _run(env, policy, seed, steps=None):
    obs, _ = env.reset(seed=seed)
    policy.reset(env, seed=seed)
    trace = []
    for _ in range(steps or env.scenario.max_steps):
        acts = policy.act(env, obs)
        assert set(acts) == set(env.agents)
        assert all(isinstance(a, int) and 0 <= a <= 4 for a in acts.values())
        obs, *_ = env.step(acts)
        trace.append(env.metrics())
    return trace


def test_rest_pulse_matches_the_physics():
    env = CoverageEnv(load("default"))
    env.reset(seed=0, options={"positions": [[-0.9 + 0.25 * i, -0.8] for i in range(8)]})
    start = env.state_arrays()["positions"][0].copy()
    env.step({"uav_0": 3})
    for _ in range(15):
        env.step({})
    moved = env.state_arrays()["positions"][0] - start
    assert moved[0] == pytest.approx(rest_pulse(0.1), abs=1e-3)
    assert abs(moved[1]) < 1e-9


def test_spanning_forest_orders_parents_first_and_uses_links():
    pos = np.array([[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [0.3, 0.3], [2.0, 2.0], [2.2, 2.0]])
    labels = np.array([0, 0, 0, 0, 1, 1])
    order, parent = spanning_forest(pos, 0.5, labels)
    assert sorted(order.tolist()) == list(range(6))
    seen = set()
    for i in order.tolist():
        if parent[i] >= 0:
            assert parent[i] in seen and labels[parent[i]] == labels[i]
            assert np.hypot(*(pos[i] - pos[parent[i]])) <= 0.5
        seen.add(i)
    assert (parent < 0).sum() == 2  # one root per component
    assert parent[1] == -1  # the first component's most central member is its root


def test_lloyd_beats_random_and_idle_on_default():
    kw = dict(episodes=2, seed=0, reward_path="fast")
    lloyd = evaluate("default", "lloyd", **kw)
    rand = evaluate("default", "random", **kw)
    idle = evaluate("default", "idle", **kw)
    assert lloyd["coverage_mean"] > 0.55  # limit 72.4%
    assert lloyd["coverage_mean"] > rand["coverage_mean"] + 0.3
    assert lloyd["coverage_mean"] > idle["coverage_mean"] + 0.3
    assert lloyd["connected_fraction_mean"] == 1.0


def test_lloyd_keeps_the_swarm_connected_once_connected():
    env = CoverageEnv(load("paper-exp3-r0.35"), reward_path="fast")
    trace = _run(env, LloydPolicy(), seed=1)
    frac = [m["largest_component"] / m["alive"] for m in trace]
    first = frac.index(1.0)
    assert first < 40
    assert all(f == 1.0 for f in frac[first:])
    assert trace[-1]["connected_coverage"] > 0.5


def test_lloyd_survivors_reconnect_after_kills():
    env = CoverageEnv(load("default"), reward_path="fast")
    policy = LloydPolicy()
    obs, _ = env.reset(seed=2)
    policy.reset(env)
    for t in range(150):
        if t == 75:
            env.kill("uav_2")
            env.kill("uav_5")
            obs = env.observe_all()
        acts = policy.act(env, obs)
        assert "uav_2" not in acts or t < 75
        obs, *_ = env.step(acts)
    m = env.metrics()
    assert m["alive"] == 6 and m["largest_component"] == 6
    assert m["connected_coverage"] > 0.45  # 6-UAV limit 54.3%


def test_single_uav_in_a_ring_avoids_the_lake():
    s = load("freeform-ring-lake").with_changes(count=1)
    env = CoverageEnv(s, reward_path="fast")
    trace = _run(env, LloydPolicy(), seed=0, steps=60)
    p = env.state_arrays()["positions"][0]
    assert env.target.contains(shapely.Point(p))  # the target's centroid is in the hole
    disk = np.pi * s.coverage_radius**2
    covered = trace[-1]["connected_coverage"] * env.target_area
    assert 0.85 * disk < covered <= disk * 1.001  # rest points lie on a lattice of pulse steps


def test_concave_l_shape_fills_both_arms():
    env = CoverageEnv(load("freeform-l-shape"), reward_path="fast")
    _run(env, LloydPolicy(), seed=3)
    pos = env.state_arrays()["positions"]
    assert (pos[:, 0] > 0.1).sum() >= 2  # the lower arm
    assert (pos[:, 1] > 0.1).sum() >= 2  # the upper arm
    assert env.metrics()["connected_coverage"] > 0.4


def test_dead_agents_get_no_action_and_continuous_mode():
    env = CoverageEnv(load("default"), continuous=True)
    obs, _ = env.reset(seed=0)
    policy = LloydPolicy()
    policy.reset(env)
    acts = policy.act(env, obs)
    assert all(np.asarray(a).shape == (2,) for a in acts.values())
    for a in env.possible_agents[1:]:
        env.kill(a)
    assert list(policy.act(env, env.observe_all())) == ["uav_0"]


def test_idle_when_at_the_goal():
    env = CoverageEnv(load("default").with_changes(count=1), reward_path="fast")
    obs, _ = env.reset(seed=0, options={"positions": [[0.0, 0.0]]})
    policy = LloydPolicy()
    policy.reset(env)
    assert policy.act(env, obs) == {"uav_0": STAY}


def test_lloyd_fine_uses_partial_thrust_and_covers_more():
    from agents.policies import make_policy
    from sandbox import CoverageEnv, load_scenario
    from tests.helpers import ROOT

    def final(name: str, seed: int) -> tuple[float, list]:
        env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
        pol = make_policy(name, env)
        obs, _ = env.reset(seed=seed)
        pol.reset(env, seed=seed)
        seen = []
        while env.agents:
            acts = pol.act(env, obs)
            seen.extend(acts.values())
            obs, *_ = env.step(acts)
        return env.metrics()["connected_coverage"], seen

    fine, acts = final("lloyd-fine", 0)
    plain, _ = final("lloyd", 0)
    norms = {round(float(np.hypot(*a)), 2) for a in acts}
    assert {0.25, 0.5} & norms  # fractional thrust was used
    assert fine >= plain - 0.005


#: A swarm met on gen-n16-square (16 UAVs plus 4 added on a grid): four cocircular points make GEOS's
#: Voronoi diagram hand back two self-intersecting cells.
COCIRCULAR = [
    (-0.340399710242743, -0.0014009468661769938),
    (0.0701821149943102, -0.4074445285784146),
    (-0.42957399832972926, 0.4505552881581065),
    (-0.32648528708084495, -0.46478914057535536),
    (0.36285840420603066, 0.36317886881998585),
    (-0.3808780387592088, -0.23135275529167698),
    (0.1891906290875873, -0.18245149983340234),
    (-0.4488925410481001, 0.17862271695273405),
    (0.07705013556881181, 0.40419578454234106),
    (0.36101928819112994, 0.09520602160785109),
    (0.42607366505675914, -0.19307754863470297),
    (-0.14921249363146466, -0.1584927867636312),
    (-0.15792208238772731, 0.1776948896611442),
    (-0.13334151417988366, 0.33282380894025126),
    (0.3324529941892741, -0.34003214143295907),
    (-0.19060267772275738, -0.43233890848461376),
    (0.0, 0.0),
    (0.20672469879500333, 0.0),
    (0.0, 0.20672469879500333),
    (0.20672469879500333, 0.2067246987950033),
]


def test_cocircular_points_still_partition_the_target():
    target = shapely.box(-0.5, -0.5, 0.5, 0.5)
    cells = LloydPolicy._cells(np.array(COCIRCULAR), target, (-1.0, -1.0, 1.0, 1.0))
    assert len(cells) == len(COCIRCULAR) and all(c.is_valid for c in cells)
    assert sum(c.area for c in cells) == pytest.approx(target.area, rel=1e-9)
    assert shapely.union_all(cells).symmetric_difference(target).area < 1e-9


def test_longest_link_is_the_minimum_spanning_trees_longest_edge():
    from agents.lloyd import longest_link

    pos = np.array([[0.0, 0.0], [0.2, 0.0], [0.7, 0.0], [0.2, 0.3]])  # tree links 0.2, 0.3 and 0.5
    assert longest_link(pos) == pytest.approx(0.5) and longest_link(pos[:1]) == 0.0
