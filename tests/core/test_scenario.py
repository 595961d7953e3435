"""Scenario files: every kind of bad input gets one clear line.

Bad documents are built from a valid one (the default scenario) with one
thing changed, written out as TOML (tests/core/scenario_docs.py).
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import pytest
import shapely
from shapely.validation import explain_validity

from sandbox import Scenario, ScenarioError, load_scenario, parse_scenario
from sandbox.core.scenario import scenario_from_dict
from tests.core.scenario_docs import BASE, changed, error_for, to_toml
from tests.helpers import ROOT, SCENARIOS


def test_base_document_and_emitter_are_valid():
    s = parse_scenario(to_toml(BASE), "base.toml")
    assert s.count == 3 and s.coverage_radius == 0.12 and s.events[0].kill == ("uav_1",)
    assert s.target_polygon().area == pytest.approx(0.5)
    assert scenario_from_dict(copy.deepcopy(BASE)) == s


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_shipped_scenarios_are_valid(path):
    s = load_scenario(path)
    assert s.source == str(path)
    assert s.count >= 1 and s.target_polygon().is_valid
    assert s.summary().startswith(s.name)


def _set(table: str | None, key: str, value: Any) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        (doc if table is None else doc[table])[key] = value

    return edit


def _drop(table: str | None, key: str) -> Callable[[dict[str, Any]], None]:
    def edit(doc: dict[str, Any]) -> None:
        del (doc if table is None else doc[table])[key]

    return edit


BOWTIE = [[0.0, 0.0], [0.4, 0.4], [0.4, 0.0], [0.0, 0.4]]

BAD_CASES: list[tuple[str, Callable[[dict[str, Any]], None], str, str]] = [
    # unknown keys
    ("unknown top-level key", _set(None, "colour", "red"), "colour", "unknown key (allowed here: agents, description"),
    ("unknown key in a table", _set("agents", "speed", 2.0), "agents.speed", "unknown key (allowed here: body_radius"),
    ("unknown key in an event", lambda d: d["events"][0].update(boom=3), "events[0].boom", "unknown key"),
    # wrong types
    ("count as a string", _set("agents", "count", "8"), "agents.count", "must be an integer, got string"),
    ("count as a float", _set("agents", "count", 8.0), "agents.count", "must be an integer, got float"),
    ("count as a boolean", _set("agents", "count", True), "agents.count", "must be an integer, got boolean"),
    (
        "radius as a string",
        _set("agents", "coverage_radius", "big"),
        "agents.coverage_radius",
        "must be a number, got string",
    ),
    ("bounds as a number", _set("world", "bounds", 3), "world.bounds", "must be an array, got integer"),
    ("bounds too short", _set("world", "bounds", [0, 0, 1]), "world.bounds", "must have 4 numbers, got 3"),
    ("bounds nested wrong", _set("world", "bounds", [0, [0], 1, 1]), "world.bounds[1]", "must be a number, got array"),
    ("name as a number", _set(None, "name", 5), "name", "must be a string, got integer"),
    ("world as a number", _set(None, "world", 3), "world", "must be a table, got integer"),
    ("events as a table", _set(None, "events", {"step": 1, "kill": []}), "events", "must be an array, got table"),
    ("event as a number", _set(None, "events", [3]), "events[0]", "must be a table, got integer"),
    (
        "kill as a string",
        lambda d: d["events"][0].update(kill="uav_1"),
        "events[0].kill",
        "must be an array, got string",
    ),
    (
        "kill entry a number",
        lambda d: d["events"][0].update(kill=[1]),
        "events[0].kill[0]",
        "must be a string, got integer",
    ),
    (
        "polygon point a number",
        _set("target", "polygon", [1, 2, 3]),
        "target.polygon[0]",
        "must be an array, got integer",
    ),
    (
        "polygon coordinate a string",
        _set("target", "polygon", [["a", 0], [1, 0], [0, 1]]),
        "target.polygon[0][0]",
        "must be a number",
    ),
    ("hole as a table", _set("target", "holes", {"a": 1}), "target.holes", "must be an array, got table"),
    (
        "placement unknown",
        _set("target", "placement", "sometimes"),
        "target.placement",
        "must be one of 'fixed', 'random'",
    ),
    ("spawn unknown word", _set("agents", "spawn", "grid"), "agents.spawn", "must be one of 'random'"),
    ("spawn a number", _set("agents", "spawn", 5), "agents.spawn", "must be an array, got integer"),
    ("spawn point of 3", _set("agents", "spawn", [[0, 0, 0]] * 3), "agents.spawn[0]", "must have 2 numbers, got 3"),
    # missing required keys
    ("missing name", _drop(None, "name"), "name", "required key is missing"),
    ("missing world", _drop(None, "world"), "world", "required key is missing"),
    ("missing count", _drop("agents", "count"), "agents.count", "required key is missing"),
    ("missing comm range", _drop("agents", "comm_range"), "agents.comm_range", "required key is missing"),
    ("missing polygon", _drop("target", "polygon"), "target.polygon", "required key is missing"),
    ("event without an action", lambda d: d["events"][0].pop("kill"), "events[0]", "does nothing"),
    # polygons
    (
        "zero-area polygon",
        _set("target", "polygon", [[0, 0], [1e-5, 0], [0, 1e-5]]),
        "target.polygon",
        "polygon has zero area",
    ),
    (
        "two-point polygon",
        _set("target", "polygon", [[0, 0], [1, 0]]),
        "target.polygon",
        "needs at least 3 points, got 2",
    ),
    (
        "hole outside the target",
        _set("target", "holes", [[[0.8, 0.8], [0.9, 0.8], [0.9, 0.9]]]),
        "target.holes[0]",
        "hole is not strictly inside target.polygon",
    ),
    (
        "target outside bounds",
        _set("target", "polygon", [[0.5, 0], [1.5, 0], [1.5, 0.5], [0.5, 0.5]]),
        "target.polygon",
        "extends outside world.bounds [-1.0, -1.0, 1.0, 1.0]",
    ),
    (
        "random target too big",
        lambda d: d["target"].update(polygon=[[-1.5, 0], [1.5, 0], [0, 0.5]], placement="random"),
        "target.polygon",
        "larger than world.bounds",
    ),
    (
        "polygon coordinate huge",
        _set("target", "polygon", [[1e308, 0], [0, 0], [0, 1]]),
        "target.polygon[0]",
        "coordinates must lie within",
    ),
    # counts and numbers out of range
    ("no agents", _set("agents", "count", 0), "agents.count", "must be at least 1, got 0"),
    ("negative agents", _set("agents", "count", -4), "agents.count", "must be at least 1, got -4"),
    ("too many agents", _set("agents", "count", 10**12), "agents.count", "at most 5000 supported"),
    ("zero max steps", _set("episode", "max_steps", 0), "episode.max_steps", "must be at least 1, got 0"),
    ("zero coverage radius", _set("agents", "coverage_radius", 0.0), "agents.coverage_radius", "must be > 0, got 0.0"),
    ("negative comm range", _set("agents", "comm_range", -0.5), "agents.comm_range", "must be > 0, got -0.5"),
    ("zero body radius", _set("agents", "body_radius", 0), "agents.body_radius", "must be > 0, got 0.0"),
    ("NaN radius", _set("agents", "coverage_radius", math.nan), "agents.coverage_radius", "must be finite, got nan"),
    ("infinite range", _set("agents", "comm_range", math.inf), "agents.comm_range", "must be finite, got inf"),
    ("NaN bound", _set("world", "bounds", [math.nan, -1, 1, 1]), "world.bounds[0]", "must be finite, got nan"),
    (
        "huge bounds",
        _set("world", "bounds", [-1e300, -1e300, 1e300, 1e300]),
        "world.bounds",
        "coordinates must lie within",
    ),
    ("reversed bounds", _set("world", "bounds", [1, -1, -1, 1]), "world.bounds", "need xmin < xmax"),
    ("zero dt", _set("world", "dt", 0.0), "world.dt", "must be in [0.0001, 1] seconds, got 0"),
    ("tiny dt", _set("world", "dt", 1e-18), "world.dt", "must be in [0.0001, 1] seconds, got 1e-18"),
    ("huge dt", _set("world", "dt", 1e308), "world.dt", "must be in [0.0001, 1] seconds"),
    (
        "max steps beyond the file limit",
        _set("episode", "max_steps", 2**63 - 1),
        "episode.max_steps",
        "at most 1000000 steps supported, got 9223372036854775807",
    ),
    (
        "bodies too big for the world",
        lambda d: d["agents"].update(count=8, body_radius=0.9),
        "agents.body_radius",
        "8 bodies of radius 0.9 cover 509% of the world; at most 30% leaves them room to move",
    ),
    (
        "crowded swarm",
        lambda d: d["agents"].update(count=5000, body_radius=0.0299),
        "agents.body_radius",
        "5000 bodies of radius 0.0299 cover 351% of the world",
    ),
    (
        "huge coverage radius",
        _set("agents", "coverage_radius", 1e308),
        "agents.coverage_radius",
        "larger than the world's diagonal",
    ),
    ("tiny coverage radius", _set("agents", "coverage_radius", 1e-5), "agents.coverage_radius", "raster cells"),
    (
        "tiny body radius",
        _set("agents", "body_radius", 1e-300),
        "agents.body_radius",
        "too small for a world of this size",
    ),
    ("huge body radius", _set("agents", "body_radius", 1.5), "agents.body_radius", "does not fit inside the bounds"),
    ("discount above 1", _set("reward", "collision_discount", 1.5), "reward.collision_discount", "must be in (0, 1]"),
    # events and spawn
    (
        "event names unknown agent",
        lambda d: d["events"][0].update(kill=["uav_9"]),
        "events[0].kill",
        "unknown agent 'uav_9' (agents are uav_0 .. uav_2)",
    ),
    ("event names junk", lambda d: d["events"][0].update(kill=["bob"]), "events[0].kill", "unknown agent 'bob'"),
    ("negative event step", lambda d: d["events"][0].update(step=-1), "events[0].step", "must be >= 0, got -1"),
    (
        "event after the last step",
        lambda d: d["events"][0].update(step=150),
        "events[0].step",
        "step 150 is after the episode's last step (episode.max_steps is 150, so events may fire at steps 0..149)",
    ),
    (
        "spawn list too short",
        _set("agents", "spawn", [[0, 0], [0.5, 0.5]]),
        "agents.spawn",
        "has 2 positions but agents.count is 3",
    ),
    (
        "spawn outside bounds",
        _set("agents", "spawn", [[0, 0], [0.5, 0.5], [3, 0]]),
        "agents.spawn[2]",
        "is outside world.bounds",
    ),
]


@pytest.mark.parametrize("what,edit,key,problem", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_scenario_gives_one_clear_line(what, edit, key, problem):
    msg = error_for(changed(edit))
    assert msg.startswith(f"bad.toml: {key}: "), msg
    assert problem in msg, msg


def test_self_intersecting_polygon_says_where():
    doc = changed(_set("target", "polygon", BOWTIE))
    msg = error_for(doc)
    where = explain_validity(shapely.Polygon(BOWTIE))
    assert where.startswith("Self-intersection")
    assert msg == f"bad.toml: target.polygon: invalid polygon: {where}"
    # collinear points: invalid too, with GEOS's reason
    msg = error_for(changed(_set("target", "polygon", [[0, 0], [0.5, 0], [0.9, 0]])))
    assert msg.startswith("bad.toml: target.polygon: invalid polygon: Self-intersection")


def test_overlapping_holes_make_the_target_invalid():
    sq = lambda x: [[x, -0.1], [x + 0.2, -0.1], [x + 0.2, 0.1], [x, 0.1]]  # noqa: E731
    msg = error_for(changed(_set("target", "holes", [sq(-0.2), sq(-0.1)])))
    assert msg.startswith("bad.toml: target.holes: holes make the target invalid (")


def test_a_key_with_a_line_break_is_named_escaped_on_one_line():
    for key, shown in (("a\nb", "a\\nb"), ("x\u2028y", "x\\u2028y"), ("tab\there", "tab\\there")):
        msg = error_for(changed(lambda d, k=key: d.__setitem__(k, 1)))
        assert len(msg.splitlines()) == 1 and f"bad.toml: {shown}: unknown key" in msg
    msg = error_for(changed(lambda d: d["agents"].__setitem__("n\r", 1)))
    assert msg.startswith("bad.toml: agents.n\\r: unknown key") and len(msg.splitlines()) == 1


def test_file_level_errors(tmp_path):
    p = tmp_path / "x.toml"
    p.write_bytes(b"name = \xff\xfe")
    with pytest.raises(ScenarioError, match=r"x\.toml: not UTF-8 text \(byte 7\)"):
        load_scenario(p)
    p.write_text("name = [unclosed")
    with pytest.raises(ScenarioError, match=r"x\.toml: invalid TOML \("):
        load_scenario(p)
    with pytest.raises(ScenarioError, match=r"missing\.toml: cannot read file"):
        load_scenario(tmp_path / "missing.toml")


def test_with_changes_revalidates():
    s = parse_scenario(to_toml(BASE))
    assert isinstance(s.with_changes(count=5), Scenario)
    assert s.with_changes(count=5).count == 5
    with pytest.raises(ScenarioError, match="agents.count: must be at least 1"):
        s.with_changes(count=0)
    with pytest.raises(ScenarioError, match="unknown agent 'uav_1'"):
        s.with_changes(count=1)  # the event kills uav_1


# -- the command line -----------------------------------------------------------------


def _main(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(ROOT / "main.py"), *args], capture_output=True, text=True, cwd=ROOT, timeout=120
    )


def test_check_command_ok_and_bad(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(to_toml(changed(_set("agents", "count", 0))))
    ok = _main("check", "scenarios/default.toml", "paper-exp1-n8")
    assert ok.returncode == 0, ok.stderr
    lines = ok.stdout.splitlines()
    assert len(lines) == 2 and all(line.startswith("ok   ") for line in lines)
    assert "8 UAVs" in lines[0]
    res = _main("check", str(bad))
    assert res.returncode != 0
    assert res.stdout.splitlines() == [f"FAIL {bad}: agents.count: must be at least 1, got 0"]
    assert "Traceback" not in res.stdout + res.stderr
    res = _main("check", "no-such-scenario")
    assert res.returncode != 0 and len((res.stdout + res.stderr).strip().splitlines()) == 1
    assert "Traceback" not in res.stdout + res.stderr


def test_run_command_prints_coverage():
    res = _main("run", "default", "--policy", "random", "--steps", "5")
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].startswith("Default: 8 UAVs")
    assert "connected coverage" in lines[-1] and lines[-1].startswith("step    5")
    pct = float(lines[-1].split("connected coverage")[1].split("%")[0])
    assert 0.0 <= pct <= 100.0


def test_random_rotation_at_a_fixed_place_must_stay_inside_bounds(tmp_path):
    from sandbox.core.scenario import ScenarioError, parse_scenario

    doc = """
name = "t"
[world]
bounds = [-1.0, -1.0, 1.0, 1.0]
[agents]
count = 2
coverage_radius = 0.1
comm_range = 0.5
[target]
polygon = [[-0.9, 0.8], [0.9, 0.8], [0.9, 0.95], [-0.9, 0.95]]
placement = "fixed"
rotation = "{rot}"
"""
    parse_scenario(doc.replace("{rot}", "fixed"), "ok.toml")
    with pytest.raises(ScenarioError, match="target.rotation"):
        parse_scenario(doc.replace("{rot}", "random"), "bad.toml")
