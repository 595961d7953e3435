"""Scripted failure injection through the Session API: kill UAVs mid-run, watch the swarm re-form."""

import itertools

import numpy as np
import pytest

from sandbox import Event
from sandbox.core import graph
from sandbox.core.catalog import load
from tests.helpers import session


def test_api_kill_add_history_frame_plot(tmp_path):
    sb = session("default", policy="random", seed=2)
    sb.run(5)
    assert [m["step"] for m in sb.history] == list(range(6))
    assert sb.kill(["uav_1", "uav_2"]) == ["uav_1", "uav_2"]
    assert sb.kill("uav_1") == []  # already dead
    assert sb.metrics()["alive"] == 6
    with pytest.raises(KeyError):
        sb.kill("uav_42")
    name = sb.add((0.0, 0.0))
    assert name == "uav_8" and sb.metrics()["alive"] == 7
    sb.run(3)
    assert sb.kills == [(5, ("uav_1", "uav_2"))]
    assert sb.history[-1]["alive"] == 7 and sb.t == 8
    frame = sb.frame((240, 200))
    assert frame.shape == (200, 240, 3) and frame.dtype == np.uint8
    png = sb.plot(tmp_path / "cov.png")
    assert png.stat().st_size > 5000


def test_scenario_events_fire_on_schedule_and_are_logged():
    scenario = load("failure-drill").with_changes(events=(Event(3, ("uav_2", "uav_5")),))
    sb = session(scenario, policy="idle", seed=0)
    sb.run(2)
    assert sb.metrics()["alive"] == 8
    sb.step()  # the event fires at the end of the step that brings t to 3
    assert sb.metrics()["alive"] == 6
    assert sb.kills == [(3, ("uav_2", "uav_5"))]


def test_episode_runs_past_max_steps():
    sb = session(load("default").with_changes(max_steps=3), policy="idle")
    sb.run(6)
    assert sb.t == 6 and sb.metrics()["alive"] == 8


def _splitting_kill(sb, k=3):
    """The k live UAVs whose loss leaves the most components (then the least connected coverage)."""
    pos = sb.positions()
    live = [int(a[4:]) for a in sb.env.agents]
    best = None
    for combo in itertools.combinations(live, k):
        keep = [i for i in live if i not in combo]
        g = graph.comm_graph(pos[keep], sb.scenario.comm_range)
        if best is None or g.count > best[0]:
            best = (g.count, combo)
    return [f"uav_{i}" for i in best[1]]


def _drill(policy, seed, actor=None):
    sb = session("default", policy=policy, actor=actor, seed=seed)
    sb.run(60)
    before = sb.metrics()
    victims = _splitting_kill(sb)
    sb.kill(victims)
    hit = sb.metrics()
    sb.run(60)
    return before, hit, sb.metrics(), sb


@pytest.mark.parametrize("seed", [1, 2])
def test_lloyd_swarm_reconnects_and_recovers_coverage_after_losing_three(seed):
    before, hit, after, sb = _drill("lloyd", seed)
    assert before["components"] == 1 and before["alive"] == 8
    assert hit["alive"] == 5 and hit["components"] >= 2  # the kill split the network
    assert after["components"] == 1  # the survivors re-connected
    assert after["connected_coverage"] > hit["connected_coverage"] + 0.1
    # five disks could cover at most this share of the target; the survivors get close to it
    disks = 5 * np.pi * sb.scenario.coverage_radius**2 / sb.env.target_area
    assert after["connected_coverage"] > 0.85 * min(1.0, disks)
    assert after["total_coverage"] == pytest.approx(after["connected_coverage"])


def test_learned_swarm_reconnects_after_losing_three():
    before, hit, after, _ = _drill("learned", 1)
    assert hit["alive"] == 5
    assert after["components"] == 1
    assert after["connected_coverage"] > hit["connected_coverage"]


def test_killing_every_uav_leaves_a_drawable_state_and_one_can_be_added_back():
    sb = session("default", policy="random", seed=0)
    sb.run(2)
    sb.kill(list(sb.env.agents))
    sb.run(2)
    m = sb.metrics()
    assert m["alive"] == 0 and m["components"] == 0 and m["connected_coverage"] == 0.0
    assert sb.frame((160, 160)).shape == (160, 160, 3)
    sb.add((0.0, 0.0))
    sb.run(1)
    assert sb.metrics()["alive"] == 1 and sb.metrics()["total_coverage"] > 0


def test_a_session_flies_what_eval_flies_on_the_same_seed():
    """The app's and the lessons' flights are eval's episodes: the run log's JSON actions move no UAV elsewhere."""
    from agents.evaluate import run_episode
    from agents.policies import default_policy, make_policy
    from sandbox.cli.args import with_faults
    from sandbox.core.env import CoverageEnv
    from sandbox.session import Session

    scenario = with_faults(load("paper-exp1-n8").with_changes(max_steps=60), ["add:step=30,at=0;0/0.08;0.08"])
    name, seed = default_policy(), 3
    env = CoverageEnv(scenario, reward_path="exact")
    policy = make_policy(name, env, seed=seed)
    obs, _ = env.reset(seed=seed)
    policy.reset(env, seed=seed)
    positions, coverage = [env.world.positions().copy()], [env.metrics()["connected_coverage"]]
    for _ in range(scenario.max_steps):
        obs, *_ = env.step(policy.act(env, obs))
        positions.append(env.world.positions().copy())
        coverage.append(env.metrics()["connected_coverage"])
    sb = Session(scenario, policy=lambda e: make_policy(name, e, seed=seed), seed=seed)
    flown = [sb.env.world.positions().copy()]
    for _ in range(scenario.max_steps):
        sb.step()
        flown.append(sb.env.world.positions().copy())
    assert sb.metrics()["alive"] == 10
    assert all(np.array_equal(a, b) for a, b in zip(positions, flown, strict=True))
    assert np.array_equal(coverage, [m["connected_coverage"] for m in sb.history])
    fresh = CoverageEnv(scenario, reward_path="exact")
    assert run_episode(fresh, make_policy(name, fresh, seed=seed), seed)["coverage"] == coverage[-1]
