"""Bad input at the env's entry points is one clear ValueError naming the argument; UAVs stay inside."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv

NAN, INF = float("nan"), float("inf")


@pytest.fixture
def env() -> CoverageEnv:
    e = CoverageEnv(load("default"))
    e.reset(seed=0)
    return e


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda e: e.step({"uav_0": [NAN, 0.0]}), "action of uav_0 must be a finite thrust"),
        (lambda e: e.step({"uav_0": np.array([0.0, INF])}), "action of uav_0 must be a finite thrust"),
        (lambda e: e.step({"uav_0": 2.7}), "action of uav_0 must be a whole number 0..4, got 2.7"),
        (lambda e: e.step({"uav_0": NAN}), "action of uav_0 must be a whole number"),
        (lambda e: e.step({"uav_0": 5}), "action of uav_0 must be 0..4, got 5"),
        (lambda e: e.step({"uav_0": -1}), "action of uav_0 must be 0..4, got -1"),
        (lambda e: e.step({"uav_0": "north"}), "action of uav_0 must be an index 0..4 or a thrust"),
        (lambda e: e.step({0: 1}), "agent names must be strings such as 'uav_0', got 0"),
        (lambda e: e.step({None: 1}), "agent names must be strings such as 'uav_0', got None"),
        (lambda e: e.add_agent((NAN, 0.0)), "pos must be finite"),
        (lambda e: e.add_agent((0.0,)), "pos must be an \\(x, y\\) pair"),
        (lambda e: e.move_agent("uav_1", (0.0, -INF)), "pos must be finite"),
        (lambda e: e.reset(seed=-1), "seed must be None or a non-negative integer, got -1"),
        (lambda e: e.reset(seed=1.5), "seed must be None or a non-negative integer, got 1.5"),
        (lambda e: e.reset(seed="7"), "seed must be None or a non-negative integer, got '7'"),
        (lambda e: e.reset(options={"positions": [[0.0, NAN]] * 8}), "options\\['positions'\\] must be finite"),
        (
            lambda e: e.reset(options={"positions": [[0.0, 0.0]] * 3}),
            "options\\['positions'\\] must have shape \\(8, 2\\)",
        ),
        (lambda e: e.reset(options={"target_offset": (INF, 0.0)}), "options\\['target_offset'\\] must be finite"),
        (lambda e: e.reset(options={"target_offset": (0.8, 0.0)}), "options\\['target_offset'\\] .* outside the world"),
        (lambda e: e.reset(options={"target_angle": NAN}), "options\\['target_angle'\\] must be finite"),
    ],
)
def test_bad_input_is_one_clear_value_error(env, call, match):
    with pytest.raises(ValueError, match=match) as info:
        call(env)
    assert "\n" not in str(info.value)


def test_good_input_still_passes(env):
    env.step({"uav_0": 2.0, "uav_1": np.int64(3), "uav_2": [0.5, -0.5], "uav_3": np.array([3.0, 0.0])})
    env.step({"uav_0": 4, "uav_7": 1, "not_an_agent": 1})  # unknown names are ignored, as are the dead
    env.reset(seed=np.int64(3), options={"target_offset": (0.5, 0.0)})
    assert env.target.bounds == pytest.approx((0.0, -0.25, 1.0, 0.25))


def test_continuous_mode_refuses_non_finite_thrust():
    e = CoverageEnv(load("default"), continuous=True)
    e.reset(seed=0)
    with pytest.raises(ValueError, match="action of uav_3 must be a finite thrust"):
        e.step({"uav_3": np.array([NAN, 0.0], dtype=np.float32)})


def test_dragged_and_pushed_uavs_never_leave_the_bounds():
    e = CoverageEnv(load("default"))
    e.reset(seed=1)
    w = e.world
    xmin, ymin, xmax, ymax = w.bounds
    rng = np.random.default_rng(9)
    for t in range(600):
        if t % 40 == 0:
            w.grab(int(rng.choice([int(a[4:]) for a in e.agents])), (0.0, 0.0))
        if w.grabbed is not None:  # pulled hard towards points far outside the walls
            w.drag_to(tuple(rng.uniform(-50.0, 50.0, 2)))
        if t % 40 == 30:
            w.release()
        if t % 97 == 0:
            e.move_agent(e.agents[0], tuple(rng.uniform(-5.0, 5.0, 2)))
        e.step({a: int(rng.integers(5)) for a in e.agents})
        if not e.agents:
            e.reset()
            w = e.world
        pos = w.positions()
        assert (pos[:, 0] >= xmin).all() and (pos[:, 0] <= xmax).all(), t
        assert (pos[:, 1] >= ymin).all() and (pos[:, 1] <= ymax).all(), t


def test_a_step_of_thrust_vectors_gives_each_uav_the_thrust_of_its_action_alone():
    # the vectors of a step are clipped in one batch: each row must equal action_thrust of that action
    from sandbox.core.inputs import action_thrust, thrust_table

    rng = np.random.default_rng(3)
    alive = np.ones(40, dtype=bool)
    alive[[5, 17]] = False
    index_of = {f"uav_{i}": i for i in range(40)}
    for continuous in (False, True):
        vecs = rng.normal(0, 1.5, size=(40, 2))  # norms above and below 1, components beyond +-1
        actions = {f"uav_{i}": vecs[i].astype(np.float32 if i % 3 else np.float64) for i in range(40)}
        if not continuous:
            actions |= {"uav_1": 3, "uav_2": [0.2, 2.0]}  # an index and a list take the one-by-one path
        got = thrust_table(actions, index_of, index_of.get, alive, continuous)
        for name, act in actions.items():
            i = index_of[name]
            want = action_thrust(act, continuous, name) if alive[i] else np.zeros(2)
            assert np.array_equal(got[i], want), name
