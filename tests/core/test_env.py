"""The env against PettingZoo's API test, determinism, kills and infos."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from sandbox import OBS_SIZE, CoverageEnv, load_scenario
from sandbox.core.observation import OBS_SLICES
from sandbox.core.world import STAY
from tests.helpers import SCENARIOS


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_parallel_api_on_every_scenario(path):
    env = CoverageEnv(load_scenario(path))
    parallel_api_test(env, num_cycles=200)


def _episode(seed, actions_seed=123, path=SCENARIOS[0], reward_path="fast"):
    env = CoverageEnv(load_scenario(path), reward_path=reward_path)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(actions_seed)
    all_obs, all_rew = [np.stack([obs[a] for a in env.possible_agents])], []
    while env.agents:
        acts = {a: int(rng.integers(5)) for a in env.agents}
        obs, rew, term, trunc, info = env.step(acts)
        all_obs.append(np.stack([obs[a] for a in env.possible_agents]))
        all_rew.append([rew[a] for a in env.possible_agents])
    return np.array(all_obs), np.array(all_rew)


def test_same_seed_same_episode():
    o1, r1 = _episode(seed=3)
    o2, r2 = _episode(seed=3)
    assert o1.shape == (151, 8, OBS_SIZE)
    assert r1.shape == (150, 8)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)


def test_different_seeds_differ():
    o1, _ = _episode(seed=3)
    o2, _ = _episode(seed=4)
    assert not np.array_equal(o1[0], o2[0])


def test_kill_removes_agent_and_neighbours_forget_it():
    env = CoverageEnv(load_scenario(SCENARIOS[0]))
    positions = [[0.0, 0.0], [0.2, 0.0]] + [[-0.9 + 0.1 * i, 0.9] for i in range(6)]
    path = [p for p in SCENARIOS if p.stem == "default"][0]
    env = CoverageEnv(load_scenario(path))
    obs, _ = env.reset(seed=0, options={"positions": positions})
    nb = OBS_SLICES["neighbours"]
    assert obs["uav_0"][nb][4] == 1.0  # uav_1 is its nearest neighbour
    env.kill("uav_1")
    assert "uav_1" not in env.agents
    obs, rew, term, trunc, info = env.step({a: STAY for a in env.agents})
    assert term["uav_1"] is True and rew["uav_1"] == 0.0
    assert obs["uav_0"][nb][4] == 0.0  # nobody reachable any more
    assert "uav_1" not in env.agents
    obs, rew, term, trunc, info = env.step({a: STAY for a in env.agents})
    assert "uav_1" not in obs


def test_infos_carry_coverage_components_collisions():
    path = [p for p in SCENARIOS if p.stem == "default"][0]
    env = CoverageEnv(load_scenario(path))
    positions = [[0.0, 0.0], [0.05, 0.0]] + [[-0.9 + 0.2 * i, 0.9] for i in range(6)]
    obs, infos = env.reset(seed=0, options={"positions": positions})
    assert infos["uav_0"]["collisions"] == 1
    assert infos["uav_0"]["component_size"] >= 2
    assert infos["uav_0"]["components"] == env.metrics()["components"]
    assert 0.0 < infos["uav_0"]["coverage"] <= 1.0
