"""A moving target: velocity with bounces, waypoint loops, moving it by hand; files checked."""

import numpy as np
import pytest

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.motion import Motion
from sandbox.core.scenario import ScenarioError, parse_scenario
from tests.helpers import ROOT


def _env(motion):
    s = load("paper-exp1-n8").with_changes(motion=motion, placement="fixed", rotation="fixed")
    env = CoverageEnv(s)
    env.reset(seed=0)
    return env


def test_velocity_moves_the_target_and_bounces_inside_the_world():
    env = _env(Motion(velocity=(1.0, 0.0)))
    xs = []
    for _ in range(60):
        env.step({a: 4 for a in env.agents})
        xs.append(env.target.bounds)
    x0 = np.array([b[0] for b in xs])
    x1 = np.array([b[2] for b in xs])
    assert x0.min() >= -1 - 1e-9 and x1.max() <= 1 + 1e-9
    assert np.any(np.diff(x0) < 0) and np.any(np.diff(x0) > 0)  # it went right and came back
    # the observation's target centroid follows the moved target
    obs = env.observe_all()["uav_0"]
    pos = env.world.positions()[0]
    centroid = np.array(env.target.centroid.coords[0])
    assert np.allclose(obs[4:6], centroid - pos, atol=1e-5)


def test_waypoints_loop_at_the_given_speed():
    env = _env(Motion(waypoints=((0.5, 0.3), (-0.5, 0.3)), speed=0.5))
    start = np.array(env.target.centroid.coords[0])
    seen = []
    for _ in range(200):
        env.step({a: 4 for a in env.agents})
        seen.append(np.array(env.target.centroid.coords[0]))
    steps = np.hypot(*np.diff(np.array([start] + seen), axis=0).T)
    # 0.5 units/s x 0.1 s along the path; a step that turns at a waypoint moves less in a straight line
    assert np.median(steps) == pytest.approx(0.05) and steps.max() <= 0.05 + 1e-9
    assert min(np.hypot(*(p - (0.5, 0.3))) for p in seen) < 0.05  # within a step of each waypoint
    assert min(np.hypot(*(p - (-0.5, 0.3))) for p in seen) < 0.05


def test_coverage_follows_a_target_moved_by_hand():
    env = _env(None)
    before = env.metrics()["total_coverage"]
    env.move_target((0.0, 0.45))
    assert env.target.bounds[3] <= 1.0 and env.metrics()["total_coverage"] != before
    with pytest.raises(ValueError, match="offset"):
        env.move_target((5.0, 0.0))


def test_motion_in_a_file():
    text = (ROOT / "scenarios" / "default.toml").read_text()
    moving = text.replace("[target]", "[target]\nmotion = { velocity = [0.2, 0.1] }", 1)
    assert parse_scenario(moving, "m.toml").motion == Motion(velocity=(0.2, 0.1))
    bad = text.replace("[target]", "[target]\nmotion = { waypoints = [[0, 0], [9, 9]], speed = 1 }", 1)
    with pytest.raises(ScenarioError, match=r"m.toml: target.motion.waypoints\[1\]"):
        parse_scenario(bad, "m.toml")
    worse = text.replace("[target]", "[target]\nmotion = { velocity = [0.2, 0.1], speed = 3 }", 1)
    with pytest.raises(ScenarioError, match=r"m.toml: target.motion.speed"):
        parse_scenario(worse, "m.toml")
