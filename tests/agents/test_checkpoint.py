"""The actor checkpoint format: what loads, and the one-line refusal of every bad file."""

import os
import pickle

import pytest
import torch

from agents.checkpoint import actor_checkpoint, load_actor, save
from agents.learned import DEFAULT_ACTOR, LearnedPolicy
from agents.maddpg import Actor
from sandbox import CoverageEnv, load_scenario
from sandbox.cli import main
from sandbox.core.errors import UserError
from sandbox.core.observation import OBS_SIZE
from tests.helpers import ROOT


class _Evil:
    def __reduce__(self):
        return (os.system, ("echo pwned > /dev/null",))


def _saved(tmp_path, name, data):
    path = tmp_path / name
    torch.save(data, path)
    return path


def _v3_id():
    """The ``obs_layout`` id of layout v3: today's fields up to the gap view."""
    from sandbox.core.observation import OBS_LAYOUT

    upto = [key for key, _ in OBS_LAYOUT].index("gaps") + 1
    return "ddmdac-obs-v3:" + ",".join(f"{k}={n}" for k, n in OBS_LAYOUT[:upto])


def _v3_actor(tmp_path):
    """An actor file saved for observation layout v3 (the values before the fleet share), with an eval."""
    from sandbox.core.observation import OBS_SLICES

    size = OBS_SLICES["gaps"].stop
    ck = actor_checkpoint(Actor(size, (16,)), {"eval": {"scenarios": {"paper-exp1-n4": {"coverage_mean": 0.35}}}})
    ck["obs_layout"] = _v3_id()
    path = tmp_path / "v3.pt"
    save(ck, path)
    return path


def test_bundled_actor_loads_and_drives_another_swarm_size():
    actor, meta = load_actor(DEFAULT_ACTOR)
    assert actor.hidden == (128, 128) and isinstance(meta, dict)
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "paper-exp1-n4.toml"))
    obs, _ = env.reset(seed=0)
    acts = LearnedPolicy(actor).act(env, obs)
    assert set(acts) == set(env.agents) and all(a.shape == (2,) for a in acts.values())


def test_save_is_atomic_and_round_trips(tmp_path):
    path = tmp_path / "a.pt"
    save(actor_checkpoint(Actor(hidden=(8,)), {"k": 1}), path)
    actor, meta = load_actor(path)
    assert meta == {"k": 1} and actor.hidden == (8,)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pt"]


def test_pickled_code_is_refused(tmp_path):
    with pytest.raises(UserError, match="refused"):
        load_actor(_saved(tmp_path, "evil.pt", {"format": "ddmdac-actor", "payload": _Evil()}))
    plain = tmp_path / "evil.pkl"
    plain.write_bytes(pickle.dumps(_Evil()))
    with pytest.raises(UserError):
        load_actor(plain)


def _bad(mutate):
    ck = actor_checkpoint(Actor(hidden=(8, 8)), {})
    mutate(ck)
    return ck


BAD = {
    "nan weights": (lambda c: c["state_dict"]["net.2.weight"].fill_(float("nan")), "net.2.weight: holds NaN"),
    "inf bias": (lambda c: c["state_dict"]["net.0.bias"].fill_(float("inf")), "net.0.bias: holds NaN or infinite"),
    "meta not a dict": (lambda c: c.update(meta=[1, 2]), "meta: expected a dict, got list"),
    "obs_size off": (
        lambda c: c.update(obs_size=81),
        f"obs_size: 81 disagrees with the observation layout ({OBS_SIZE}",
    ),
    "obs_size text": (lambda c: c.update(obs_size="80"), "obs_size: '80' disagrees"),
    "huge hidden": (lambda c: c.update(hidden=[20000, 20000]), "hidden: layer widths must be integers in 1..4096"),
    "hidden not a list": (lambda c: c.update(hidden=64), "hidden: expected 1 to 8 layer widths"),
    "wrong shape": (lambda c: c["state_dict"].update({"net.0.weight": torch.zeros(3, 3)}), "net.0.weight: expected"),
    "missing key": (lambda c: c["state_dict"].pop("net.4.bias"), "state_dict: keys"),
    "version": (lambda c: c.update(format_version=9), "format_version: 9 is not supported"),
    "layout": (lambda c: c.update(obs_layout="other"), "obs_layout"),
    "actions": (lambda c: c.update(action_count=4), "action_count: 4"),
    "action mode": (lambda c: c.update(action_mode="soft7"), "action_mode: 'soft7' is not one of soft5, soft5+rally"),
    "rally with five": (
        lambda c: c.update(action_mode="soft5+rally"),
        "action_count: 5, action mode soft5+rally has 6",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_checkpoint_is_one_line_naming_file_and_field(tmp_path, case):
    mutate, needle = BAD[case]
    path = _saved(tmp_path, "bad.pt", _bad(mutate))
    with pytest.raises(UserError) as exc:
        load_actor(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: ") and needle in msg and "\n" not in msg


def test_oversize_hidden_is_refused_before_building(tmp_path):
    ck = _bad(lambda c: None)
    ck["hidden"] = [4096, 4096]  # in range, but the state dict is the small one
    path = _saved(tmp_path, "big.pt", ck)
    with pytest.raises(UserError, match="expected a float tensor of shape"):
        load_actor(path)  # refused from the shapes, before a 4096 x 4096 network is built


def test_truncated_and_foreign_files(tmp_path):
    good = tmp_path / "good.pt"
    save(actor_checkpoint(Actor(), {}), good)
    data = good.read_bytes()
    (tmp_path / "trunc.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(UserError, match="truncated"):
        load_actor(tmp_path / "trunc.pt")
    with pytest.raises(UserError, match="format: not a DDMDAC actor"):
        load_actor(_saved(tmp_path, "foreign.pt", {"weights": torch.zeros(3)}))
    (tmp_path / "empty.pt").write_bytes(b"")
    with pytest.raises(UserError, match="empty file"):
        load_actor(tmp_path / "empty.pt")
    with pytest.raises(UserError, match="not a regular file"):
        load_actor(tmp_path)
    for k, text in enumerate(["episode,scenario\n1,paper-exp1-n4\n", "}"]):  # text given by mistake
        (tmp_path / f"text{k}.pt").write_text(text)
        with pytest.raises(UserError, match="truncated or not a torch checkpoint"):
            load_actor(tmp_path / f"text{k}.pt")


def test_cli_reports_bad_checkpoint_in_one_line(tmp_path, capsys):
    bad = _saved(tmp_path, "nan.pt", _bad(lambda c: c["state_dict"]["net.0.weight"].fill_(float("nan"))))
    before = sorted((p.name, p.read_bytes()) for p in tmp_path.iterdir())
    rc = main(["eval", "default", "--policy", "learned", "--actor", str(bad), "--episodes", "1", "--fast"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0] == f"error: {bad}: state_dict: net.0.weight: holds NaN or infinite values"
    assert sorted((p.name, p.read_bytes()) for p in tmp_path.iterdir()) == before


def test_actors_saved_for_earlier_layouts_fly_on_todays_observations_by_their_first_values(tmp_path):
    from agents.checkpoint import layout_fits
    from sandbox.core.observation import BASE_LAYOUT, BASE_OBS_SIZE, OBS_LAYOUT, OBS_LAYOUT_ID, OBS_SLICES

    v2 = "ddmdac-obs-v2:" + ",".join(f"{k}={n}" for k, n in BASE_LAYOUT)
    assert layout_fits(v2, OBS_LAYOUT_ID) and layout_fits(OBS_LAYOUT_ID, OBS_LAYOUT_ID)
    assert not layout_fits(OBS_LAYOUT_ID, v2) and not layout_fits("ddmdac-obs-v2:self_pos=3", OBS_LAYOUT_ID)
    assert not layout_fits("other:" + v2.partition(":")[2], OBS_LAYOUT_ID)
    actor, _ = load_actor(ROOT / "assets" / "imitation_actor.pt")
    assert actor.obs_size == BASE_OBS_SIZE < OBS_SIZE
    obs = torch.randn(6, OBS_SIZE)
    assert torch.equal(actor(obs), actor(obs[:, :BASE_OBS_SIZE]))
    assert not torch.equal(actor(obs), actor(torch.cat([obs[:, :1] + 1, obs[:, 1:]], 1)))
    v3 = _v3_id()
    assert layout_fits(v3, OBS_LAYOUT_ID) and not layout_fits(OBS_LAYOUT_ID, v3)
    v3_size = OBS_SLICES["gaps"].stop
    actor, _ = load_actor(_v3_actor(tmp_path))
    # layout v3 lacks the fleet share, meeting point, open view, cover ratio and cell view: 1 + 2 + 8 + 1 + 3
    assert actor.obs_size == v3_size == OBS_SIZE - 15
    assert torch.equal(actor(obs), actor(obs[:, :v3_size]))
    for n in range(1, 17):  # bit for bit whatever follows its inputs, at every swarm size
        wide = torch.randn(n, OBS_SIZE + 7)
        assert torch.equal(actor(wide), actor(wide[:, :v3_size].clone())), n
    v5_size = OBS_SLICES["meeting_point"].stop  # layout v5: all but the open view, the cover ratio and the cell view
    ck = actor_checkpoint(Actor(v5_size, (16,)), {})
    ck["obs_layout"] = "ddmdac-obs-v5:" + ",".join(f"{k}={n}" for k, n in OBS_LAYOUT[:-4])
    save(ck, tmp_path / "v5.pt")
    actor, _ = load_actor(tmp_path / "v5.pt")
    assert actor.obs_size == v5_size == OBS_SIZE - 12 and torch.equal(actor(obs), actor(obs[:, :v5_size]))
    scratch, _ = load_actor(ROOT / "assets" / "scratch_actor.pt")  # layout v6: all but the cover ratio and cells
    assert scratch.obs_size == OBS_SLICES["open_near"].stop == OBS_SIZE - 4
    assert torch.equal(scratch(obs), scratch(obs[:, : OBS_SIZE - 4]))
    default = load_actor(ROOT / "assets" / "default_actor.pt")[0]  # the default (ZF6 soup): layout v8, all of it
    assert default.obs_size == OBS_SLICES["cell_area"].stop == OBS_SIZE


def test_annotating_an_actor_of_an_earlier_layout_keeps_its_layout_and_weights(tmp_path):
    from agents.checkpoint import annotate

    src = _v3_actor(tmp_path)
    out = annotate(src, tmp_path / "a.pt", {"note": "figures added"})
    before, after = torch.load(src, weights_only=True), torch.load(out, weights_only=True)
    assert after["obs_layout"] == before["obs_layout"] and after["obs_size"] == before["obs_size"]
    assert all(torch.equal(before["state_dict"][k], after["state_dict"][k]) for k in before["state_dict"])
    _, meta = load_actor(out)
    assert meta["note"] == "figures added" and meta["eval"] == before["meta"]["eval"]
