"""docs/scripts/evalset.py and soup.py: the bars that decide which actor is bundled, and the weight mean."""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from agents.checkpoint import actor_checkpoint, load_actor, save
from agents.maddpg import Actor
from sandbox.core.observation import OBS_SIZE
from tests.helpers import ROOT


def _script(name):
    scripts = str(ROOT / "docs" / "scripts")
    if scripts not in sys.path:  # as when run from there: a script imports its neighbours (full_swarms: evalset)
        sys.path.insert(0, scripts)
    spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _flights(tmp_path, shares):
    """``shares``: {tag: {scenario: share of the limit}} written as ``eval --json`` results."""
    for tag, cells in shares.items():
        (tmp_path / tag).mkdir(parents=True)
        for name, share in cells.items():
            result = {"coverage_of_limit": share, "limit": 0.5}
            (tmp_path / tag / f"{name}.json").write_text(json.dumps(result))


def test_a_bar_is_90_percent_of_the_limit_and_at_least_lloyd_and_the_baselines_count_cells_at_90(tmp_path):
    evalset = _script("evalset")
    _flights(
        tmp_path,
        {
            "lloyd": {"a": 0.95, "b": 0.80, "c": 0.91, "d": 0.99839},
            # a: under lloyd; b: under 90%; c: both bars; d: level with lloyd but for the float rounding of a sum
            "new": {"a": 0.94, "b": 0.89, "c": 0.99, "d": 0.99839 - 2e-16},
            "lloyd-fine": {"a": 0.99, "b": 0.90, "c": 0.5, "d": 0.99839},
        },
    )
    table = evalset.table(tmp_path, [("new", "New"), ("lloyd", "lloyd"), ("lloyd-fine", "fine")]).splitlines()
    assert table[0] == "| scenario | limit | New | lloyd | fine |"
    assert table[2] == "| `a` | 50% | **94.0** | 95.0 | 99.0 |"
    assert table[3] == "| `b` | 50% | **89.0** | 80.0 | 90.0 |"
    assert table[4] == "| `c` | 50% | 99.0 | 91.0 | 50.0 |"
    assert table[5] == "| `d` | 50% | 99.8 | 99.8 | 99.8 |"
    assert table[-1] == "| bars met (mean) |  | 2 (95.5%) | 3 (91.5%) | 3 (84.7%) |"


def test_the_rule_counts_both_bars_on_the_paper_generalisation_and_first_held_out_scenarios_only(tmp_path):
    evalset = _script("evalset")
    lloyd = {"paper-x": 0.95, "gen-y": 0.80, "holdout-z": 0.98, "holdout2-w": 0.99}
    _flights(tmp_path, {"lloyd": lloyd, "new": {"paper-x": 0.96, "gen-y": 0.85, "holdout-z": 0.97, "holdout2-w": 0.5}})
    line = evalset.rule(tmp_path, ["new"])
    # paper-x: 2 bars; gen-y: over lloyd, under 90%: 1; holdout-z: at 90%, under lloyd: 1; holdout2 not counted
    assert line.startswith("new: 4 of 50 bars; paper 96.0% (1/1 at 90%; 1/1 >= lloyd)")
    assert "held out 2 50.0% (0/1 at 90%; 0/1 >= lloyd)" in line and line.endswith("mean of 3 92.67%")


def test_a_soup_is_the_weight_by_weight_mean_and_names_what_it_averaged(tmp_path):
    soup = _script("soup")
    paths = []
    for seed in (0, 1):
        torch.manual_seed(seed)
        path = tmp_path / f"a{seed}.pt"
        save(actor_checkpoint(Actor(OBS_SIZE, (8, 8)), {"episodes": 10 * (seed + 1), "figures": {"x": 1}}), path)
        paths.append(str(path))
    assert soup.main([str(tmp_path / "soup.pt"), "two seeds", *paths]) == 0
    mean, meta = load_actor(tmp_path / "soup.pt")
    a, b = (load_actor(p)[0].state_dict() for p in paths)
    assert all(torch.allclose(v, (a[k] + b[k]) / 2) for k, v in mean.state_dict().items())
    assert meta["average"] == {"of": paths, "note": "two seeds"} and "figures" not in meta
    save(actor_checkpoint(Actor(OBS_SIZE, (4, 8)), {}), tmp_path / "other.pt")
    assert soup.main([str(tmp_path / "bad.pt"), "x", paths[0], str(tmp_path / "other.pt")]) == 2
    assert not (tmp_path / "bad.pt").exists()


def test_fly_passes_the_seed_to_eval_writes_each_result_and_refuses_a_bad_seed(tmp_path, monkeypatch, capsys):
    import subprocess

    evalset = _script("evalset")
    calls = []

    def run(cmd, **_):
        calls.append(cmd)
        return subprocess.CompletedProcess(cmd, 0, stdout=json.dumps({"coverage_of_limit": 0.5}), stderr="")

    monkeypatch.setattr(evalset.subprocess, "run", run)
    assert evalset.main(["fly", "--seed", "20", str(tmp_path), "t", "lloyd", "a.toml", "b.toml"]) == 0
    assert [c[c.index("--seed") + 1] for c in calls] == ["20", "20"] and calls[0][3] == "a.toml"
    assert json.loads((tmp_path / "t" / "b.json").read_text()) == {"coverage_of_limit": 0.5}
    assert evalset.main(["fly", str(tmp_path), "u", "lloyd", "a.toml"]) == 0
    assert calls[-1][calls[-1].index("--seed") + 1] == "0"
    assert evalset.main(["fly", "--seed", "x1", str(tmp_path), "v", "lloyd", "a.toml"]) == 2
    assert "--seed: 'x1' is not a whole number" in capsys.readouterr().err and len(calls) == 3
    assert evalset.main(["fly", "--episodes", "100", "--seed", "5", str(tmp_path), "w", "lloyd", "a.toml"]) == 0
    assert calls[-1][calls[-1].index("--episodes") + 1] == "100" and calls[-1][calls[-1].index("--seed") + 1] == "5"
    assert evalset.main(["fly", "--episodes", "0", str(tmp_path), "x", "lloyd", "a.toml"]) == 2
    assert "--episodes: '0' is not a whole number of 1 or more" in capsys.readouterr().err and len(calls) == 4


def test_a_table_of_dir_plus_wide_takes_the_cells_the_wide_flight_holds_from_it(tmp_path):
    evalset = _script("evalset")
    _flights(tmp_path / "narrow", {"lloyd": {"a": 0.5, "b": 0.5}, "new": {"a": 0.80, "b": 0.95}})
    _flights(tmp_path / "wide", {"lloyd": {"a": 0.6}, "new": {"a": 0.92}})
    table = evalset.table(tmp_path / "narrow", [("new", "New"), ("lloyd", "lloyd")]).splitlines()
    assert (
        table[2] == "| `a` | 50% | **80.0** | 50.0 |" and table[-1] == "| bars met (mean) |  | 1 (87.5%) | 0 (50.0%) |"
    )
    both = Path(f"{tmp_path / 'narrow'}+{tmp_path / 'wide'}")
    table = evalset.table(both, [("new", "New"), ("lloyd", "lloyd")]).splitlines()
    assert table[2] == "| `a` | 50% | 92.0 | 60.0 |" and table[3] == "| `b` | 50% | 95.0 | 50.0 |"
    assert table[-1] == "| bars met (mean) |  | 2 (93.5%) | 0 (55.0%) |"


def test_ablate_finds_no_effect_of_a_block_the_actor_has_zero_weights_on_and_refuses_bad_arguments(capsys):
    from sandbox.core.observation import OBS_SLICES

    ablate = _script("ablate")
    bundled, _ = load_actor(ROOT / "assets" / "default_actor.pt")
    actor = Actor(OBS_SIZE, bundled.hidden, bundled.actions, bundled.mode)
    state = bundled.state_dict()
    w = state["net.0.weight"]
    w = torch.cat([w, w.new_zeros(w.shape[0], OBS_SIZE - w.shape[1])], dim=1)  # an earlier layout: zeros after it
    w[:, OBS_SLICES["open_near"]] = 0.0  # the bundled actor, blind to the open view
    w[:, OBS_SLICES["cover_ratio"]] = 0.0  # and to the cover ratio, as an actor of layout v6 is
    w[:, OBS_SLICES["cell_centroid"].start : OBS_SLICES["cell_area"].stop] = 0.0  # and to the cell view (v7)
    state["net.0.weight"] = w
    actor.load_state_dict(state)
    rows = ablate.observations(actor, "paper-exp1-n4", 0)
    assert rows.shape == (4 * 150, OBS_SIZE)
    found = {name: (share, change) for name, share, change in ablate.effects(actor, rows)}
    assert found["open_near"][0] > 0 and found["open_near"][1] == 0.0  # seen, and never acted on
    assert found["target_sensor"][0] > 0.5 and found["target_sensor"][1] > 0.01 and found["gaps"][1] > 0
    assert found["cover_ratio"][1] == 0.0  # zero weights on it too: never read
    assert found["cell_centroid"][0] > 0 and found["cell_centroid"][1] == found["cell_area"][1] == 0.0  # unread
    assert OBS_SLICES["cell_area"].stop == OBS_SIZE
    assert list(found)[-4:] == ["open_near", "cover_ratio", "cell_centroid", "cell_area"]
    assert ablate.main(["a.pt", "paper-exp1-n4", "x"]) == 2 and "ablate.py ACTOR" in capsys.readouterr().err


@pytest.mark.parametrize(
    "number, sizes",
    [
        (13, [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.15)]),
        (14, [(3, 0.08), (12, 0.15), (16, 0.08), (32, 0.15)]),
        (15, [(3, 0.15), (12, 0.06), (16, 0.15), (32, 0.15)]),
        (16, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
        (17, [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.15)]),
        (18, [(3, 0.08), (12, 0.06), (16, 0.15), (32, 0.15)]),
        (19, [(3, 0.15), (12, 0.08), (16, 0.06), (32, 0.15)]),
        (20, [(3, 0.15), (12, 0.06), (16, 0.15), (32, 0.08)]),
        (21, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
        (22, [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.08)]),
        (23, [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.06)]),
        (24, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)]),
        (25, [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.06)]),
        (26, [(3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)]),
        (27, [(3, 0.15), (12, 0.08), (16, 0.06), (32, 0.08)]),
        (28, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
        (29, [(3, 0.06), (12, 0.06), (16, 0.15), (32, 0.08)]),
        (30, [(3, 0.08), (12, 0.08), (16, 0.15), (32, 0.06)]),
        (31, [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.08)]),
        (32, [(3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)]),
    ],
)
def test_held_out_sets_13_to_32_are_their_six_drawn_shapes_at_four_sizes_and_no_shipped_target(
    tmp_path, capsys, number, sizes
):
    from sandbox.core.scenario import load_scenario
    from tests.helpers import SCENARIOS

    sweep = _script("sweep")
    assert sweep.main([f"write-held{number}", str(tmp_path)]) == 0
    assert "wrote 24 scenarios" in capsys.readouterr().out
    shipped = {load_scenario(p).target for p in SCENARIOS}
    seen = set()
    for path in sorted(tmp_path.glob("*.toml")):
        s = load_scenario(path)
        shape = path.stem.removeprefix("sw-").rsplit("-n", 1)[0]
        outer, holes, comm = sweep.DRAWN[number][shape]
        assert s.target == tuple(outer) and len(s.holes) == len(holes) and s.comm_range == comm
        assert (s.count, s.coverage_radius) in sizes and f"held-out set {number}'s {shape}" in s.description
        assert s.target not in shipped and s.target_polygon().is_valid and s.comm_range >= 2 * s.coverage_radius
        seen.add((shape, s.count))
    assert len(seen) == 24
    assert sweep.main(["write-held33", str(tmp_path)]) == 2


def test_full_swarms_tabulates_the_cells_of_limit_100_and_counts_coverage_on_shrunk_disks(tmp_path):
    full_swarms = _script("full_swarms")
    for st, cells in (("sweep13", ("a-n32-r0.15", "b-n12-r0.08")), ("sweep14", ("c-n16-r0.15",)), ("sweep", ())):
        for tag, shares in (("lloyd", (0.98, 0.9, 0.8)), ("new", (0.97, 0.99, 0.85)), ("ZV1000links", (0, 0, 0))):
            (tmp_path / st / "evals" / tag).mkdir(parents=True)
            for cell in cells:
                share = shares["abc".index(cell[0])]
                limit = 0.4 if "n12" in cell else 1.0  # b is not a full swarm: left out
                result = {"coverage_of_limit": share, "limit": limit, "collisions_mean": 3.0 if tag == "new" else 0.0}
                (tmp_path / st / "evals" / tag / f"{cell}.json").write_text(json.dumps(result))
    lines = full_swarms.table(tmp_path, ["new"]).splitlines()
    assert lines[2] == "| lloyd | 2 | 89.0% | 1 | 98.0 / 80.0 / - | 98.0% (1) | 0.00 |"
    assert lines[3] == "| new | 2 | 91.0% | 0 | 97.0 / 85.0 / - | 97.0% (1) | 3.00 |"  # a under lloyd, c under 90%
    from sandbox.core.scenario import load_scenario
    from sandbox.core.scenario_toml import scenario_to_toml

    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml").with_changes(max_steps=3)
    for radius, same in ((0.1, True), (0.3, False)):  # 8 disks of r 0.1 cover 63% of the target at most
        path = tmp_path / f"r{radius}.toml"
        path.write_text(scenario_to_toml(base.with_changes(coverage_radius=radius)))
        line = full_swarms.fill(str(path), "idle")
        true, shrunk = (float(part.split("% on")[0].rsplit(" ", 1)[-1]) for part in line.split(", "))
        assert (true == shrunk) == same and true >= shrunk


def test_full_swarms_curve_prints_the_mean_coverage_after_each_step_of_its_three_episodes(tmp_path):
    from sandbox.core.scenario import load_scenario
    from sandbox.core.scenario_toml import scenario_to_toml

    full_swarms = _script("full_swarms")
    path = tmp_path / "short.toml"
    path.write_text(
        scenario_to_toml(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml").with_changes(max_steps=12))
    )
    idle = full_swarms.curve(str(path), "idle").split(" | ")
    assert idle[0] == "idle" and len(idle) == 4  # steps 1, 5 and 10 of 12
    assert len(set(idle[1:])) == 1  # an idle swarm covers what it covered at the first step
    moving = full_swarms.curve(str(path), "lloyd").split(" | ")
    assert float(moving[3]) > float(moving[1])  # lloyd spreads over its first ten steps
    assert full_swarms.main(["curve", str(path), "idle"]) == 0


def test_full_swarms_handover_flies_the_second_policy_on_from_where_the_first_left_the_swarm(tmp_path):
    from sandbox.core.scenario import load_scenario
    from sandbox.core.scenario_toml import scenario_to_toml

    full_swarms = _script("full_swarms")
    path = tmp_path / "short.toml"
    path.write_text(
        scenario_to_toml(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml").with_changes(max_steps=12))
    )
    row = full_swarms.curve(str(path), "idle", then="lloyd").split(" | ")
    assert row[0] == "idle then lloyd" and len(row) == 6  # the handover, steps 1, 5 and 10 after it, the disks
    idle = full_swarms.curve(str(path), "idle").split(" | ")
    assert row[1] == idle[1]  # lloyd takes over the spawn that idle held for 12 steps
    assert float(row[4]) > float(row[1])  # and spreads it
    before, after = (float(v.rstrip("%")) for v in row[5].removeprefix("disks on the target ").split(" -> "))
    assert 0 <= before < after <= 100  # spawned off the target, spread onto it
    assert full_swarms.main(["handover", str(path), "idle", "lloyd"]) == 0


def test_best_linked_keeps_the_swarm_connected_and_finds_no_more_than_the_unlinked_search(tmp_path, capsys):
    from sandbox.core.graph import comm_graph

    fragments = _script("fragments")
    text = (ROOT / "scenarios" / "gen-n3-triangle.toml").read_text()
    path = tmp_path / "tight.toml"
    path.write_text(text.replace("comm_range = 0.4", "comm_range = 0.13"))  # linked disks must overlap
    free, spread = fragments.best(str(path), 3)
    linked, placed = fragments.best(str(path), 3, linked=True)
    assert comm_graph(placed, 0.13).count == 1 and comm_graph(spread, 0.13).count > 1
    assert 0.4 < linked < free <= 0.905  # the limit: three disks' area over the triangle's
    out = capsys.readouterr().out
    assert "best linked placement found covers" in out and "best placement found covers" in out


def test_steer_counts_no_thrust_for_an_idle_swarm_and_still_with_every_thrust_cut_flies_as_idle():
    from agents.evaluate import coverage_limit, run_episode
    from agents.policies import make_policy
    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    full_swarms = _script("full_swarms")
    assert full_swarms.steer("paper-exp1-n4", "idle").endswith("in 0 of 596 UAV-steps")  # 4 UAVs x 149 steps
    lloyd = full_swarms.steer("paper-exp1-n4", "lloyd")
    assert "in 0 of" not in lloyd and "cosine +" in lloyd  # it thrusts, toward its cells on the whole
    actor = str(ROOT / "assets" / "default_actor.pt")
    line = full_swarms.still("2", actor, "paper-exp1-n4").splitlines()[0]  # no thrust is 2 x full: all cut
    s = load("paper-exp1-n4")
    env = CoverageEnv(s, reward_path="exact")
    idle = np.mean([run_episode(env, make_policy("idle", env), k)["coverage"] for k in range(5)])
    assert line.endswith(f"{100 * idle / coverage_limit(s):.1f}% with thrusts under 2 made stay")
    assert float(line.split(": ")[1].split("%")[0]) > 90  # as flown it covers the target


def test_drift_turns_a_target_and_counts_where_the_swarm_ends(capsys):
    from sandbox.core.catalog import load

    drift = _script("drift")
    s = load("paper-exp1-n4").with_changes(max_steps=12)
    quarter = drift.turned(s, drift.TURNS["quarter"])
    assert np.isclose(quarter.target_polygon().area, s.target_polygon().area)
    x0, y0, x1, y1 = s.target_polygon().bounds
    assert np.allclose(quarter.target_polygon().bounds, (-y1, x0, -y0, x1))  # a quarter turn counter-clockwise
    far = np.array([[-5.0, 0.0], [5.0, 0.0], [0.0, 50.0]])
    counts = drift.counts_near(s, "lloyd", 2, far)
    assert counts.sum() == 4 and counts[2] == 0  # each live UAV nearest one point; none nearest the far one
    assert "share of the limit at steps 12" in drift.over_time(s, "lloyd", 1)
    assert drift.main(["over-time", "paper-exp1-n4", "idle", "1", "40", "kill_random:step=35,count=2"]) == 0
    assert "steps 30/40: 0.0 / 0.0%" in capsys.readouterr().out  # idle: nothing covered, alive or not
    assert drift.main(["ends-near", "paper-exp1-n4", "lloyd", "1", "0,0", "half"]) == 2


def test_polish_probe_climbs_from_where_learned_sym_settles(capsys):
    probe = _script("polish_probe")
    assert probe.main(["ascent", "1"]) == 0
    line = capsys.readouterr().out.strip()
    flown, climbed = (
        float(part.split()[-1].rstrip("%")) for part in line.split(": ")[1].split(" of the")[0].split(", ")
    )
    assert climbed > flown + 0.5, line  # 8 + 4 UAVs settle under a placement the gradient reaches
    assert probe.main(["ascent"]) == 2
