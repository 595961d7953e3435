"""What the env's numbers mean: Eq. 9 by hand, the observation's entries, kills, determinism, the API."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from pettingzoo.test import api_test, parallel_api_test

import sandbox
from sandbox.cli.args import with_kills
from sandbox.cli.bench import scaled_scenario
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import NEIGHBOURS, OBS_SIZE, OBS_SLICES
from sandbox.core.world import STAY

FAR = [[-0.9, 0.9], [0.9, 0.9], [-0.9, -0.9]]  # one UAV alone in each of three corners, far from the target


def eq9_by_hand(pos: np.ndarray, collided: set[tuple[int, int]], s) -> np.ndarray:
    """Eq. 9 from the definitions alone: BFS over Eq. 2's links, a shapely union of fine disks, 0.99 per collision."""
    n = len(pos)
    target = shapely.Polygon(s.target, s.holes)
    out = np.zeros(n)
    for i in range(n):
        group, todo = {i}, [i]
        while todo:  # Algorithm 1: everything reachable through links of length <= comm_range
            a = todo.pop()
            for b in range(n):
                if b not in group and math.dist(pos[a], pos[b]) <= s.comm_range:
                    group.add(b)
                    todo.append(b)
        disks = shapely.union_all([shapely.Point(pos[j]).buffer(s.coverage_radius, quad_segs=256) for j in group])
        hits = sum(1 for a, b in collided if i in (a, b) and a in group and b in group)
        out[i] = 100.0 * s.collision_discount**hits * target.intersection(disks).area / target.area
    return out


@pytest.mark.parametrize("path", ["exact", "fast"])
def test_rewards_are_eq9_on_a_hand_built_swarm(path):
    s = load("default")  # target 1 x 0.5 at the centre, r = 0.12, comm range 0.5, bodies 0.03
    # component A: two overlapping disks; component B: a colliding pair and a disk half outside the target
    swarm = [[-0.3, 0.0], [-0.2, 0.0], [0.32, 0.0], [0.37, 0.0], [0.5, 0.1]] + FAR
    env = CoverageEnv(s, reward_path=path)
    env.reset(seed=0, options={"positions": swarm})
    _, rew, *_ = env.step({a: STAY for a in env.agents})
    pos = env.state_arrays()["positions"]
    assert env.metrics()["components"] == 5 and env.metrics()["collisions"] == 1
    want = eq9_by_hand(pos, {(2, 3)}, s)
    got = np.array([rew[f"uav_{i}"] for i in range(8)])
    assert got[2] == pytest.approx(got[4] * 0.99)  # the colliding pair pays 1% of its component's reward
    assert want[4] > 0 and want[5:].tolist() == [0.0] * 3
    # exact: the 64-gon's area error (0.16% of the disks); fast: 0.5 percentage points of the target
    np.testing.assert_allclose(got, want, rtol=0.003 if path == "exact" else 0.0, atol=0.0 if path == "exact" else 0.5)


@pytest.mark.parametrize("n", [30, 150])
def test_fast_path_equals_exact_within_half_a_point_on_large_swarms(n):
    s = scaled_scenario(load("default"), n)
    runs = {}
    for path in ("fast", "exact"):
        env = CoverageEnv(s, reward_path=path)
        env.reset(seed=1)
        rng = np.random.default_rng(2)
        rewards = []
        for _ in range(8):
            _, rew, *_ = env.step({a: int(rng.integers(5)) for a in env.agents})
            rewards.append([rew[a] for a in sorted(rew)])
        runs[path] = (np.array(rewards), env.history)
    assert np.abs(runs["fast"][0] - runs["exact"][0]).max() < 0.5  # rewards are in percentage points
    for hf, he in zip(runs["fast"][1], runs["exact"][1], strict=True):
        assert abs(hf["connected_coverage"] - he["connected_coverage"]) < 0.005
        assert abs(hf["total_coverage"] - he["total_coverage"]) < 0.005
        assert hf["components"] == he["components"] and hf["collisions"] == he["collisions"]


def test_observation_entries_mean_what_the_layout_says():
    s = load("default")
    # uav_0 reaches uav_2 (0.1 away), uav_1 (0.4) and, through uav_1, uav_3 (0.85); the corners are cut off
    swarm = [[0.0, 0.0], [0.4, 0.0], [0.1, 0.0], [0.85, 0.0], [0.0, -0.9]] + FAR
    env = CoverageEnv(s)
    obs, _ = env.reset(seed=0, options={"positions": swarm})
    o = obs["uav_0"].astype(float)
    nb = o[OBS_SLICES["neighbours"]].reshape(NEIGHBOURS, 5)
    np.testing.assert_allclose(nb[:3, 0], [0.1, 0.4, 0.85], atol=1e-6)  # nearest first, reachable only
    assert nb[:3, 4].tolist() == [1.0, 1.0, 1.0] and not nb[3:].any()  # the mask, empty slots all zero
    np.testing.assert_allclose(o[OBS_SLICES["target_centroid"]], [0.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(o[OBS_SLICES["target_box"]], [-0.5, -0.25, 0.5, 0.25], atol=1e-7)
    o1 = obs["uav_1"].astype(float)
    np.testing.assert_allclose(o1[OBS_SLICES["target_centroid"]], [-0.4, 0.0], atol=1e-6)  # relative to the UAV
    np.testing.assert_allclose(o1[OBS_SLICES["target_box"]], [-0.9, -0.25, 0.1, 0.25], atol=1e-6)
    np.testing.assert_allclose(o1[OBS_SLICES["self_pos"]], [0.4, 0.0], atol=1e-7)  # world centre 0, half-extent 1
    assert o[OBS_SLICES["group_size"]][0] == pytest.approx(3 / NEIGHBOURS)
    assert o[OBS_SLICES["target_sensor"]][0] == 1.0  # its centre is over the target
    assert obs["uav_4"][OBS_SLICES["target_sensor"]][0] == 0.0 and not obs["uav_4"][OBS_SLICES["neighbours"]].any()
    assert obs["uav_0"].shape == (OBS_SIZE,)


def test_parallel_api_with_continuous_actions():
    parallel_api_test(CoverageEnv(load("default"), continuous=True), num_cycles=200)


def test_pettingzoo_constructors_on_the_default_scenario():
    parallel_api_test(sandbox.parallel_env(), num_cycles=100)
    api_test(sandbox.env(), num_cycles=100)


def _run(scenario, seed: int = 0, continuous: bool = False) -> tuple[np.ndarray, list, list]:
    env = CoverageEnv(scenario, continuous=continuous)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed + 10)
    positions, metrics = [], []
    while env.agents:
        if continuous:
            acts = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
        else:
            acts = {a: int(rng.integers(5)) for a in env.agents}
        env.step(acts)
        positions.append(env.state_arrays()["positions"])
        metrics.append(env.metrics())
    return np.array(positions), metrics, env.event_log


def test_kill_option_and_events_entry_give_the_same_episode(tmp_path):
    base = load("default")
    by_cli = with_kills(base, ["75:uav_2,uav_5"])
    toml = tmp_path / "events.toml"
    toml.write_text(_default_toml() + '\n[[events]]\nstep = 75\nkill = ["uav_2", "uav_5"]\n')
    by_file = sandbox.load_scenario(toml)
    a, b = _run(by_cli), _run(by_file)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1] and a[2] == b[2] == [(75, ("uav_2", "uav_5"))]
    assert a[1][74]["alive"] == 6 and a[1][73]["alive"] == 8


def _default_toml() -> str:
    from tests.helpers import ROOT

    return (ROOT / "scenarios" / "default.toml").read_text()


@pytest.mark.parametrize("continuous", [False, True])
def test_same_seed_same_whole_run(continuous):
    s = load("failure-drill")
    a, b = _run(s, 4, continuous), _run(s, 4, continuous)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1] and a[2] == b[2]
    assert not np.array_equal(a[0], _run(s, 5, continuous)[0])
