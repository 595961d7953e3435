"""The eval command and evaluate(): figures, JSON output, kills and clear errors."""

import json
import subprocess
import sys

import pytest

from agents.evaluate import coverage_limit, evaluate
from sandbox.cli import main
from sandbox.cli.args import with_kills
from sandbox.core.catalog import load
from sandbox.core.errors import UserError
from tests.helpers import ROOT

KEYS = {
    "coverage_mean",
    "coverage_std",
    "total_coverage_mean",
    "connected_fraction_mean",
    "collisions_mean",
    "episodes",
    "policy",
}


def run_eval(argv):
    return main(["eval", *argv])


def test_limit_matches_the_issue_figures():
    assert [round(100 * coverage_limit(load(f"paper-exp1-n{n}")), 1) for n in (4, 6, 8)] == [36.2, 54.3, 72.4]
    assert coverage_limit(load("default"), 6) == pytest.approx(coverage_limit(load("paper-exp1-n6")))


def test_eval_json_has_the_keys_and_sane_values(capsys):
    assert run_eval(["default", "--policy", "lloyd", "--episodes", "2", "--json", "--fast"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # exactly one JSON object
    assert KEYS <= set(data)
    assert data["episodes"] == 2 and data["policy"] == "lloyd"
    for k in ("coverage_mean", "total_coverage_mean", "connected_fraction_mean", "limit"):
        assert 0.0 <= data[k] <= 1.0
    assert data["coverage_mean"] <= data["total_coverage_mean"] + 1e-9
    assert data["coverage_mean"] > 0.5 and data["connected_fraction_mean"] == 1.0
    assert data["coverage_std"] >= 0 and data["collisions_mean"] >= 0
    assert data["limit"] == pytest.approx(0.7238, abs=1e-4)


def test_eval_json_with_kill(capsys):
    run_eval(
        [
            "default",
            "--policy",
            "idle",
            "--episodes",
            "1",
            "--json",
            "--fast",
            "--kill",
            "3:uav_0,1",
            "--kill",
            "5:uav_7",
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert 0.0 <= data["coverage_before_kill_mean"] <= 1.0
    assert data["final_limit"] == pytest.approx(coverage_limit(load("default"), 5))


def test_human_table(capsys):
    run_eval(["default", "--policy", "random", "--episodes", "1", "--fast"])
    out = capsys.readouterr().out
    assert "connected coverage" in out and "of limit" in out and "72.4%" in out


def test_kill_between_steps_and_before_kill_figure():
    base = evaluate("default", "lloyd", episodes=1, seed=4, reward_path="fast")
    r = evaluate(with_kills(load("default"), ["100:uav_0,uav_3"]), "lloyd", episodes=1, seed=4, reward_path="fast")
    # before step 100 the run is the same as without the kill, and lloyd has converged by then
    assert r["coverage_before_kill_mean"] == pytest.approx(base["coverage_mean"], abs=0.03)
    assert r["connected_fraction_mean"] == 1.0
    assert r["coverage_mean"] < base["coverage_mean"]


def test_scenario_events_count_as_failures():
    r = evaluate("failure-drill", "idle", episodes=1, reward_path="fast")
    assert "coverage_before_kill_mean" in r
    assert r["final_limit"] == pytest.approx(coverage_limit(load("failure-drill"), 6))


def test_evaluate_is_deterministic_for_a_seed():
    a = evaluate("default", "random", episodes=2, seed=5, reward_path="fast")
    b = evaluate("default", "random", episodes=2, seed=5, reward_path="fast")
    c = evaluate("default", "random", episodes=2, seed=6, reward_path="fast")
    assert a == b
    assert a["coverage_mean"] != c["coverage_mean"] or a["total_coverage_mean"] != c["total_coverage_mean"]
    la = evaluate("paper-exp1-n4", "lloyd", episodes=1, seed=5, reward_path="fast")
    lb = evaluate("paper-exp1-n4", "lloyd", episodes=1, seed=5, reward_path="fast")
    assert la == lb


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--episodes", "0"], "--episodes: must be an integer in 1..10000, got 0"),
        (["--episodes", "100000"], "--episodes: must be an integer in 1..10000, got 100000"),
        (["--seed", "-1"], "--seed: must be"),
        (["--kill", "75"], "--kill: expected STEP:NAME[,NAME...] such as 75:uav_2,uav_5, got '75'"),
        (["--kill", "x:uav_1"], "--kill: expected STEP:NAME[,NAME...]"),
        (["--kill", "75:uav_9"], "--kill: unknown agent 'uav_9' in '75:uav_9' (agents are uav_0 .. uav_7)"),
        (["--kill", "150:uav_1"], "--kill: step must be in 0..149 (the episode length), got 150 in '150:uav_1'"),
        (["--kill", "1:" + ",".join(f"uav_{i}" for i in range(8))], "the failures would kill all 8 UAVs"),
        (["--policy", "lloyd", "--actor", "assets/default_actor.pt"], "--actor: only used with --policy learned"),
        (["--policy", "nobody"], "--policy: unknown policy 'nobody'"),
    ],
)
def test_bad_arguments_are_one_line_exit_2(capsys, argv, message):
    rc = run_eval(["default", "--policy", "idle", "--episodes", "1", "--fast", *argv])
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], lines
    assert out.out == ""


def test_evaluate_refuses_bad_counts_directly():
    with pytest.raises(UserError, match="--episodes"):
        evaluate("default", "idle", episodes=True)
    with pytest.raises(UserError, match="reward_path"):
        evaluate("default", "idle", episodes=1, reward_path="slow")


def test_bad_kill_spec_via_cli_is_one_line_exit_2():
    proc = subprocess.run(
        [sys.executable, "main.py", "eval", "default", "--policy", "idle", "--episodes", "1", "--kill", "75:uav_42"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --kill:") and "uav_42" in lines[0]
    assert proc.stdout == ""


def test_bundled_actor_beats_random_on_default():
    learned = evaluate("default", "learned", episodes=3, reward_path="fast")
    rand = evaluate("default", "random", episodes=3, reward_path="fast")
    assert learned["coverage_mean"] > rand["coverage_mean"] + 0.15


def test_the_limit_follows_random_kills_and_additions():
    from sandbox.cli.args import with_faults

    base = load("default")
    killed = evaluate(with_faults(base, ["kill_random:step=5,count=2"]), "idle", episodes=2, reward_path="fast")
    assert killed["final_limit"] == pytest.approx(coverage_limit(base, base.count - 2))
    added = evaluate(with_faults(base, ["add:step=5,at=0;0/0.2;0.2"]), "idle", episodes=1, reward_path="fast")
    assert added["final_limit"] == pytest.approx(coverage_limit(base, base.count + 2))
    assert added["coverage_of_limit"] == pytest.approx(added["coverage_mean"] / added["final_limit"])


def test_the_end_state_check_counts_components_and_the_share_of_the_limit():
    from sandbox.cli.args import with_faults

    s = with_faults(load("paper-exp1-n8"), ["kill_random:step=40,count=2"])
    lloyd = evaluate(s, "lloyd", episodes=2, reward_path="fast")
    idle = evaluate(s, "idle", episodes=2, reward_path="fast")
    assert lloyd["one_component_at_recover_to_fraction"] == 1.0  # lloyd re-forms 6 UAVs within 110 steps
    assert idle["at_recover_to_of_limit_fraction"] == 0.0  # idle UAVs never spread
    for r in (lloyd, idle):
        both = r["one_component_at_recover_to_fraction"]
        assert both <= min(r["one_component_fraction"], r["at_recover_to_of_limit_fraction"])


def test_eval_without_a_policy_flies_the_default_actor_held_polished_filled_and_relocated(capsys):
    assert run_eval(["paper-exp1-n4", "--episodes", "1", "--json", "--fast"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert default["policy"] == "learned-relocate"
    assert run_eval(["paper-exp1-n4", "--policy", "learned-relocate", "--episodes", "1", "--json", "--fast"]) == 0
    assert json.loads(capsys.readouterr().out)["coverage_mean"] == default["coverage_mean"]
