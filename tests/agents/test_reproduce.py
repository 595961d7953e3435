"""``reproduce``: the whole table from a quick run, the same figures on any number of workers, resuming."""

import csv
import json

import pytest

from agents import reproduce
from agents.reproduce import Plan
from sandbox.cli import main
from tests.helpers import ROOT


def test_reproduce_quick_writes_the_whole_table(tmp_path, capsys):
    out = tmp_path / "rep"
    argv = ["reproduce", "--quick", "--episodes", "2", "--eval-episodes", "1", "--out", str(out)]
    assert main(argv) == 0
    md = (out / "results.md").read_text()
    for scenario, paper in [("paper-exp1-n4", "17.1%"), ("paper-exp2-1x1", "95.9%"), ("paper-exp3-r1.0", "93.9%")]:
        line = next(x for x in md.splitlines() if x.startswith(f"| {scenario} |"))
        assert line.endswith(f"| {paper} |") and line.count("%") >= 7
    assert md.count("| paper-exp") == 9 and "max coverage rate" in md
    assert all((out / f"exp{k}.png").stat().st_size > 1000 for k in (1, 2, 3)) and (out / "curves.png").exists()
    capsys.readouterr()


def _episodes(path):
    """A run's log without its timings."""
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(f)]


def _tiny(monkeypatch, tmp_path, name, workers=1, resume=False, episodes=2, seeds=2, said=None):
    monkeypatch.setattr(reproduce, "EXPERIMENTS", {1: [("paper-exp1-n4", 17.1)], 2: [("paper-exp2-1x1", 95.9)]})
    plan = Plan(episodes=episodes, seeds=seeds, eval_episodes=1, reward_path="fast", hidden=(8,), envs=2)
    out = tmp_path / name
    log = (lambda *_: None) if said is None else said.append
    return reproduce.run(plan, out, (1, 2), log=log, workers=workers, resume=resume), out


def test_two_workers_give_the_figures_of_one(monkeypatch, tmp_path):
    said_one, said_two = [], []
    one, a = _tiny(monkeypatch, tmp_path, "one", said=said_one)
    two, b = _tiny(monkeypatch, tmp_path, "two", workers=2, said=said_two)
    assert sorted(said_one) == sorted(said_two) and len(said_one) == 4 + 2  # a line per run, then per scenario
    assert said_one[0].startswith("paper-exp1-n4 seed 0: ") and said_one[0].endswith("% of the limit")
    assert one == two and [r["scenario"] for r in one["rows"]] == ["paper-exp1-n4", "paper-exp2-1x1"]
    assert [s["seed"] for s in one["rows"][0]["seeds"]] == [0, 1]
    logs = {d.name: _episodes(d / "log.csv") for d in sorted((a / "runs").iterdir())}
    assert len(logs) == 4 and len({str(v) for v in logs.values()}) == 4  # every seed and scenario its own run
    assert all(_episodes(b / "runs" / name / "log.csv") == rows for name, rows in logs.items())


def test_resume_keeps_finished_runs_and_continues_shorter_ones(monkeypatch, tmp_path):
    first, out = _tiny(monkeypatch, tmp_path, "rep", seeds=1)
    run = out / "runs" / "paper-exp1-n4-seed0"
    state = (run / "train_state.pt").read_bytes()
    again, _ = _tiny(monkeypatch, tmp_path, "rep", resume=True, seeds=1)
    assert again == first and (run / "train_state.pt").read_bytes() == state  # nothing retrained
    before = _episodes(run / "log.csv")
    _tiny(monkeypatch, tmp_path, "rep", resume=True, episodes=4, seeds=1)
    after = _episodes(run / "log.csv")
    assert len(before) == 2 and len(after) == 4 and after[:2] == before  # the first two episodes kept
    assert json.loads((out / "results.json").read_text())["plan"]["episodes"] == 4


@pytest.mark.parametrize("workers", [1, 2])
def test_a_signal_stops_the_whole_reproduce_and_no_later_run_starts(monkeypatch, tmp_path, capsys, workers):
    import agents.train_mappo

    real, started = agents.train_mappo.train_mappo, []

    def stopped_on_the_first(cfg, out, **kw):  # the first run is stopped by SIGTERM, as a run stops on one
        started.append(out.name)
        summary = real(cfg, out, **kw)
        return summary | {"signal": 15} if out.name == "paper-exp1-n4-seed0" else summary

    monkeypatch.setattr(agents.train_mappo, "train_mappo", stopped_on_the_first)
    monkeypatch.setattr(reproduce, "EXPERIMENTS", {1: [("paper-exp1-n4", 17.1)]})
    out = tmp_path / "rep"
    argv = ["reproduce", "--quick", "--episodes", "2", "--seeds", "3", "--eval-episodes", "1", "--out", str(out)]
    assert main([*argv, "--workers", str(workers), "--experiments", "1"]) == 128 + 15
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"SIGTERM stopped the run in {out / 'runs' / 'paper-exp1-n4-seed0'} (its state is saved); "
                   "continue with --resume"]  # fmt: skip
    assert not (out / "results.json").exists() and not (out / "results.md").exists()
    if workers == 1:
        assert sorted(p.name for p in (out / "runs").iterdir()) == ["paper-exp1-n4-seed0"]


def test_a_signal_sent_to_the_parent_alone_stops_every_worker(tmp_path):
    # `kill PID` of a reproduce with workers: the parent forwards it, each running job saves its state and stops
    import os
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "rep"
    argv = ["reproduce", "--quick", "--episodes", "5000", "--seeds", "2", "--experiments", "1", "--workers", "2"]
    env = os.environ | {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    proc = subprocess.Popen(
        [sys.executable, "main.py", *argv, "--out", str(out)], cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True
    )
    runs = lambda: sorted(p.name for p in (out / "runs").iterdir()) if (out / "runs").exists() else []  # noqa: E731
    deadline = time.monotonic() + 120
    while len(runs()) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    started = runs()
    assert len(started) == 2, "both workers should have started"  # a signal before their loops is kept for them
    proc.send_signal(signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        for pid in _children(proc.pid) + [proc.pid]:  # the workers too: they would train on after the test
            os.kill(pid, signal.SIGKILL)
        raise AssertionError("the workers went on training after the parent's SIGTERM") from None
    assert proc.returncode == 128 + 15
    line = err.strip().splitlines()[-1]
    assert line.startswith("SIGTERM stopped the run in ") and line.endswith(
        "(its state is saved); continue with --resume"
    )
    assert not (out / "results.json").exists()
    assert sorted(p.name for p in (out / "runs").iterdir()) == started  # no queued run started
    assert all((out / "runs" / name / "train_state.pt").exists() for name in started)


def _children(pid):
    """The pids of ``pid``'s live child processes (from /proc: the fourth field of stat is the parent's pid)."""
    from pathlib import Path

    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found
