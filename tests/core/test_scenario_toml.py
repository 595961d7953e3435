"""Writing scenarios back to TOML: parse_scenario(scenario_to_toml(s)) == s, field for field."""

from __future__ import annotations

import dataclasses
import tomllib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sandbox.core.catalog import load
from sandbox.core.events import Event
from sandbox.core.faults import Fault
from sandbox.core.motion import Motion
from sandbox.core.scenario import parse_scenario
from sandbox.core.scenario_toml import scenario_to_toml, toml_value
from tests.helpers import SCENARIOS


def roundtrip(s):
    return parse_scenario(scenario_to_toml(s), "roundtrip.toml")


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_every_shipped_scenario_round_trips(path):
    s = load(path)
    back = roundtrip(s)
    assert back == s
    for f in dataclasses.fields(s):  # compare=False fields aside, every field is the same value
        if f.compare:
            assert getattr(back, f.name) == getattr(s, f.name), f.name


def test_every_field_is_written_even_at_its_default():
    data = tomllib.loads(scenario_to_toml(load("default")))
    assert set(data) == {"name", "description", "world", "agents", "target", "reward", "episode"}
    assert set(data["world"]) == {"bounds", "dt"}
    assert set(data["agents"]) == {"count", "coverage_radius", "comm_range", "body_radius", "spawn"}
    assert set(data["target"]) == {"polygon", "holes", "placement", "rotation"}


def full_scenario():
    """A scenario using every optional part of the schema: spawn points, holes, motion, events, faults."""
    base = load("default")
    events = (
        Event(step=3, kill=("uav_1", "uav_2")),
        Event(step=4, kill_random=2),
        Event(when="connected_coverage >= 0.6", kill_where="articulation_point", count=2),
        Event(step=9, revive=("uav_1",)),
        Event(step=10, add=((0.1, 0.2), (-0.3, 0.4))),
    )
    faults = (
        Fault("link_dropout", {"p": 0.1}, start=5, end=50),
        Fault("link_burst", {"p_fail": 0.05, "mean_outage": 10.0}),
        Fault("link_distance", {"p_at_range": 0.5}, agents=("uav_0", "uav_3")),
        Fault("jam_zone", {"polygon": ((0.0, 0.0), (0.5, 0.0), (0.5, 0.5))}),
        Fault("link_cut", {"pairs": (("uav_0", "uav_1"), ("uav_2", "uav_3"))}, start=2),
        Fault("position_noise", {"std": 0.01}),
        Fault("blind", {}, agents=("uav_4",)),
        Fault("stale_obs", {"delay": 3}),
        Fault("weak_thrust", {"factor": 0.5}),
        Fault("stuck_action", {"action": 2}, end=7),
        Fault("wind", {"force": (0.2, -0.1), "polygon": ((-1.0, -1.0), (0.0, -1.0), (0.0, 0.0))}),
        Fault("wind", {"force": (0.0, 0.3)}),
    )
    return base.with_changes(
        name='quotes " and \\ back\tslash\nnewline, unicode é 北',
        description="",
        bounds=(-1.5, -1.0, 2.0, 1.25),
        dt=0.05,
        body_radius=0.025,
        spawn=tuple((-1.0 + 0.1 * i, 0.9 - 1e-7 * i) for i in range(base.count)),
        target=((-0.5, -0.25), (0.5, -0.25), (0.5, 0.25), (-0.5, 0.25)),
        holes=(((-0.1, -0.1), (0.1, -0.1), (0.0, 0.1)), ((0.2, 0.0), (0.3, 0.0), (0.3, 0.1), (0.2, 0.1))),
        rotation="fixed",
        placement="fixed",
        motion=Motion(waypoints=((0.0, 0.0), (0.3, 0.2), (0.1 + 1e-12, -0.4)), speed=0.15),
        collision_discount=1.0,
        max_steps=400,
        events=events,
        faults=faults,
    )


def test_every_optional_part_round_trips():
    s = full_scenario()
    back = roundtrip(s)
    assert back == s
    assert back.events == s.events and back.faults == s.faults and back.motion == s.motion
    assert back.name == s.name and back.spawn == s.spawn


def test_velocity_motion_and_random_placement_round_trip():
    s = load("paper-exp1-n4").with_changes(motion=Motion(velocity=(0.2, -0.05)), placement="fixed")
    assert roundtrip(s) == s
    r = load("default").with_changes(placement="random", rotation="random", target=((0, 0), (0.3, 0), (0, 0.3)))
    assert roundtrip(r) == r


def test_a_changed_field_is_not_equal_after_the_round_trip():
    # the comparison the round-trip tests rely on does see a difference
    s = load("default")
    text = scenario_to_toml(s).replace("max_steps = 150", "max_steps = 151")
    assert parse_scenario(text, "x.toml") != s


def test_values():
    assert toml_value(True) == "true"
    assert toml_value(3) == "3"
    assert toml_value(1e-5) == "1e-05"
    assert toml_value(float("inf")) == "inf"
    assert toml_value([1.0, [2, "a"]]) == '[1.0, [2, "a"]]'
    assert toml_value({"a b": 1, "c": []}) == '{ "a b" = 1, c = [] }'
    assert toml_value("\x00\x7f") == '"\\u0000\\u007F"'
    with pytest.raises(TypeError):
        toml_value(object())


coords = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(
    name=st.text(max_size=30),
    x=coords,
    y=coords,
    w=st.floats(min_value=0.05, max_value=0.9),
    dt=st.floats(min_value=1e-4, max_value=1.0),
)
def test_random_floats_and_strings_round_trip_exactly(name, x, y, w, dt):
    x0, y0 = max(-1.0, min(x, 1.0 - w)), max(-1.0, min(y, 1.0 - w))
    ring = ((x0, y0), (x0 + w, y0), (x0 + w / 3, y0 + w))
    s = load("default").with_changes(name=name, target=ring, dt=dt)
    assert roundtrip(s) == s
