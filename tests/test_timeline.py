"""The run as data: seek reproduces every step bit for bit, edits fork, save/load round-trips."""

import json

import numpy as np
import pytest

from sandbox.core.errors import UserError
from sandbox.session import Session
from tests.helpers import session


def _state(sb):
    pos, vel = sb.env.world.state()
    obs = sb.env.observe_all()
    return {
        "t": sb.t,
        "pos": pos.copy(),
        "vel": vel.copy(),
        "alive": sb.env.world.alive.copy(),
        "obs": {a: o.copy() for a, o in obs.items()},
        "metrics": sb.metrics(),
    }


def _same(a, b):
    assert a["t"] == b["t"]
    assert np.array_equal(a["pos"], b["pos"]) and np.array_equal(a["vel"], b["vel"])
    assert np.array_equal(a["alive"], b["alive"])
    assert a["obs"].keys() == b["obs"].keys()
    for k in a["obs"]:
        assert np.array_equal(a["obs"][k], b["obs"][k]), k
    assert a["metrics"] == b["metrics"]


def _scripted_run(policy="lloyd", seed=3):
    """A run with kills, an add and a drag; the state first reached at every step."""
    sb = session("default", policy=policy, seed=seed)
    states = [_state(sb)]
    for t in range(40):
        if t == 8:
            sb.kill(["uav_1", "uav_5"])
        if t == 12:
            sb.add((0.1, -0.2))
        if t == 15:
            sb.drag("uav_0", (0.5, 0.5))
        if 15 < t < 20:
            sb.drag("uav_0", (0.5 - 0.05 * (t - 15), 0.5))
        if t == 20:
            sb.release("uav_0")
        sb.step()
        states.append(_state(sb))
    return sb, states


def test_seek_reproduces_every_step_bit_for_bit():
    sb, states = _scripted_run()
    assert sb.length == 40 and [e["kind"] for e in sb.log][:3] == ["kill", "add", "grab"]
    for t in [0, 40, 7, 8, 9, 13, 16, 21, 39, 1, 25]:
        sb.seek(t)
        _same(_state(sb), states[t])
    sb.seek(10)
    sb.run(30)  # stepping after a seek follows the recorded branch
    _same(_state(sb), states[40])


def test_save_and_load_replay_the_same_run(tmp_path):
    sb, states = _scripted_run(policy="random", seed=5)
    path = sb.save(tmp_path / "run.json")
    data = json.loads(path.read_text())
    assert data["format"] == "ddmdac-run" and data["version"] == 1 and len(data["actions"]) == 40
    back = Session.load(path, policies=lambda name: session_policy(name))
    assert back.t == 40
    _same(_state(back), states[40])
    for t in (0, 9, 17, 33):
        back.seek(t)
        _same(_state(back), states[t])


def session_policy(name):
    from agents.policies import make_policy

    return lambda env: make_policy(name, env, seed=5)


def test_an_edit_after_a_seek_forks_the_run():
    sb, states = _scripted_run()
    sb.seek(10)
    assert sb.kill(["uav_2"]) == ["uav_2"]
    assert sb.length == 10  # the old future is gone
    assert [e["t"] for e in sb.log] == [8, 10]  # the add at 12 and the drags are dropped
    sb.run(5)
    assert sb.t == 15 and sb.length == 15
    assert "uav_2" not in sb.env.agents and sb.metrics()["alive"] == 5
    # the prefix is untouched
    sb.seek(9)
    _same(_state(sb), states[9])


def test_several_edits_at_one_step_stay_together():
    sb = session("default", policy="idle", seed=0)
    sb.run(3)
    sb.kill("uav_1")
    sb.kill("uav_2")
    sb.add((0.0, 0.0))
    sb.run(2)
    final = _state(sb)
    sb.seek(0)
    sb.seek(5)
    _same(_state(sb), final)
    assert [e["kind"] for e in sb.log] == ["kill", "kill", "add"]


def test_run_until_returns_the_steps_taken_or_none():
    sb = session("default", policy="lloyd", seed=1)
    took = sb.run_until(lambda m: m["components"] == 1 and m["connected_coverage"] > 0.3, within=80)
    assert took is not None and 0 < took <= 80 and sb.t == took
    assert sb.run_until(lambda m: m["alive"] > 100, within=3) is None and sb.t == took + 3


def test_positions_are_nan_for_the_dead():
    sb = session("default", policy="idle")
    sb.kill("uav_4")
    pos = sb.positions()
    assert pos.shape == (8, 2) and np.isnan(pos[4]).all() and np.isfinite(np.delete(pos, 4, axis=0)).all()


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.update(version=99), "version"),
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(seed=-1), "seed"),
        (lambda d: d["actions"].__setitem__(0, {"uav_0": 9}), "actions[0]"),
        (lambda d: d["log"].__setitem__(0, {"t": 999, "kind": "kill", "names": ["uav_1"]}), "log[0].t"),
        (lambda d: d["log"].__setitem__(0, {"t": 1, "kind": "explode"}), "log[0].kind"),
        (lambda d: d["scenario"].update(count=-3), "count"),
    ],
)
def test_bad_run_files_are_one_line(tmp_path, mutate, field):
    sb = session("default", policy="idle")
    sb.run(2)
    sb.kill("uav_1")
    sb.run(1)
    path = sb.save(tmp_path / "run.json")
    data = json.loads(path.read_text())
    mutate(data)
    path.write_text(json.dumps(data))
    with pytest.raises(UserError) as info:
        Session.load(path, policies=session_policy)
    msg = str(info.value)
    assert len(msg.splitlines()) == 1 and str(path) in msg and field in msg
