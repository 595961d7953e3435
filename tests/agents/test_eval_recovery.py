"""``eval`` reports how the swarm recovers from the scenario's faults (``--kill``/``--fault``)."""

import json
import math

import main


def _eval(capsys, *extra):
    rc = main.main(["eval", "paper-exp1-n8", "--policy", "lloyd", "--episodes", "2", "--json", *extra])
    out = capsys.readouterr().out
    assert rc == 0, out
    return json.loads(out)


def test_recovery_figures_in_json(capsys):
    r = _eval(capsys, "--fault", "kill_where:step=60,rule=most_coverage,count=2")
    assert r["kills"] == ["60: kill 2 most coverage"]
    for key in ("dip_mean", "time_to_reconnect_mean", "time_to_recover_mean", "area_time_lost_mean"):
        assert key in r
    assert 0 < r["dip_mean"] < r["coverage_before_kill_mean"]
    assert r["area_time_lost_mean"] > 0 and 0 <= r["recovered_fraction"] <= 1


def test_no_fault_no_recovery_keys(capsys):
    r = _eval(capsys)
    assert "dip_mean" not in r and math.isfinite(r["coverage_mean"])


def test_a_swarm_cut_off_for_good_never_reconnects(capsys):
    r = _eval(capsys, "--fault", "link_dropout:p=1,start=50")
    assert r["time_to_reconnect_mean"] is None and r["dip_mean"] < 0.2
