"""``main.py drill``: seeded trials side by side, the same figures on any engine, one line for bad input."""

import importlib.util
import json

import pytest

import main

BASE = ["drill", "paper-exp1-n8", "--trials", "3", "--within", "40", "--json", "--quiet"]


def _drill(capsys, *extra):
    rc = main.main([*BASE, *extra])
    out = capsys.readouterr().out
    assert rc == 0, out
    return json.loads(out)


def test_json_has_every_policy_and_metric(capsys):
    r = _drill(capsys, "--policy", "lloyd,idle", "--fault", "kill_where:step=60,rule=articulation_point,count=1")
    assert r["scenario"] and r["trials"] == 3 and r["seed"] == 0
    assert set(r["policies"]) == {"lloyd", "idle"}
    for p in r["policies"].values():
        assert set(p["metrics"]) == {
            "coverage_before", "dip", "time_to_reconnect", "time_to_recover", "area_time_lost", "final_coverage",
        }  # fmt: skip
        for stats in p["metrics"].values():
            assert set(stats) == {"median", "p10", "p90", "mean"}
    lloyd, idle = r["policies"]["lloyd"], r["policies"]["idle"]
    assert lloyd["metrics"]["coverage_before"]["median"] > idle["metrics"]["coverage_before"]["median"]


def test_same_seed_same_json_whatever_the_workers(capsys):
    extra = ["--policy", "lloyd", "--fault", "kill_random:step=40,count=2", "--fault", "link_dropout:p=0.1,start=40"]
    one = _drill(capsys, *extra, "--workers", "1")
    two = _drill(capsys, *extra, "--workers", "2")
    assert one == two


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray is optional (make ray); not installed here")
def test_the_ray_engine_gives_the_local_figures(capsys):
    extra = ["--policy", "lloyd", "--fault", "kill_random:step=40,count=2"]
    local = _drill(capsys, *extra, "--workers", "2")
    ray = _drill(capsys, *extra, "--engine", "ray", "--workers", "2")
    assert ray == local


def test_out_writes_csv_summary_and_plots(tmp_path, capsys):
    out = tmp_path / "campaign"
    rc = main.main([*BASE[:-2], "--quiet", "--policy", "lloyd", "--kill", "60:uav_1,uav_2", "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "success rate" in text and "trials/s" in text
    rows = (out / "trials.csv").read_text().splitlines()
    assert rows[0].startswith("policy,seed,success") and len(rows) == 4
    assert json.loads((out / "summary.json").read_text())["policies"]["lloyd"]["trials"] == 3
    assert (out / "recovery-times.png").stat().st_size > 5000
    assert (out / "trial-lloyd-seed0.png").stat().st_size > 5000


@pytest.mark.parametrize(
    "extra, field",
    [
        (["--trials", "0"], "--trials"),
        (["--workers", "0"], "--workers"),
        (["--fault", "gremlins:p=1"], "kind"),
        (["--fault", "link_dropout:p=1.5"], "p"),
        (["--fault", "stale_obs:delay=-1"], "delay"),
        (["--fault", "kill_random:step=10,count=99"], "kill_random"),
        (["--fault", "link_cut:pairs=uav_0-uav_99"], "unknown agent"),
        (["--fault", "jam_zone:polygon=0;0/1;1/1;0/0;1"], "polygon"),
        (["--fault", "kill_where:when=coverage>>3,rule=highest_degree"], "METRIC OP NUMBER"),
        (["--policy", "genius", "--kill", "5:uav_1"], "--policy"),
        (["--bench", "--kill", "5:uav_1"], "--bench"),
        (["--kill", "5:uav_1", "--recover-to", "2"], "--recover-to"),
        ([], "no fault to drill"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(extra, field, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main.main(["drill", "paper-exp1-n8", "--out", str(tmp_path / "o"), *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and err.startswith("error: ") and field in err
    assert list(tmp_path.iterdir()) == []


def test_a_background_fault_process_does_not_hide_the_event(capsys):
    r = _drill(capsys, "--policy", "lloyd", "--fault", "link_dropout:p=0.1", "--fault", "kill_random:step=40,count=2")
    before = r["policies"]["lloyd"]["metrics"]["coverage_before"]
    assert before["p10"] > 0.4  # measured at the kill (step 40), not at the dropout's start (step 0)


def test_bench_runs_both_engines_and_compares_their_summaries(capsys):
    r = _drill(capsys, "--policy", "lloyd", "--fault", "kill_random:step=40,count=1", "--workers", "2", "--bench")
    assert r["trials"] == 3 and r["workers"] == 2 and r["engine"] == "local"
    assert r["same_summary"] is True
    assert r["one_process_s"] > 0 and r["engine_s"] > 0
    assert r["speedup"] == pytest.approx(r["one_process_s"] / r["engine_s"])
    assert r["engine_trials_per_s"] == pytest.approx(3 / r["engine_s"])
