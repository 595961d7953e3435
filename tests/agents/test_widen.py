"""A MAPPO warm start into wider hidden layers (``--hidden``): the grown nets compute what they did, then learn."""

import torch

from agents.checkpoint import load_actor
from agents.mappo import MAPPO, widen_hidden
from agents.train_mappo import train_mappo
from sandbox.cli import main
from sandbox.core.env import OBS_SIZE
from tests.helpers import mappo_cfg


def test_widened_actor_and_value_compute_what_the_narrow_ones_did():
    torch.manual_seed(3)
    narrow, wide = MAPPO((16, 12), mode="soft5+meet"), MAPPO((40, 24), mode="soft5+meet")
    wide.load_state(widen_hidden(narrow.state(), wide.state()), ("actor", "value", "norm", "std"))
    obs, alive = torch.randn(4, 6, OBS_SIZE), torch.ones(4, 6)
    alive[:, 4:] = 0.0
    with torch.no_grad():
        assert torch.allclose(wide.actor(obs), narrow.actor(obs), atol=1e-6)
        assert torch.allclose(wide.value(obs, alive), narrow.value(obs, alive), atol=1e-5)
    # the added units are live: their inputs are the fresh learner's, not zeros
    assert wide.actor.net[0].weight[16:].abs().sum() > 0 and wide.value.encode[0].weight[16:].abs().sum() > 0


def test_a_warm_start_with_wider_hidden_layers_starts_where_the_run_was_and_records_its_widths(tmp_path):
    src, out = tmp_path / "src", tmp_path / "wide"
    train_mappo(mappo_cfg(2, checkpoint_every=2), src, progress=False)
    train_mappo(
        mappo_cfg(4, hidden=(32, 24), warm_start=str(src / "train_state.pt"), snapshots=(0,)), out, progress=False
    )
    before, start, (after, meta) = (
        load_actor(src / "actor.pt")[0],
        load_actor(out / "actor_ep0.pt")[0],
        load_actor(out / "actor.pt"),
    )
    obs = torch.randn(9, OBS_SIZE)
    with torch.no_grad():
        assert start.hidden == (32, 24) and torch.allclose(start(obs), before(obs), atol=1e-6)
    assert meta["warm_start"]["hidden"] == [16, 16] and after.hidden == (32, 24)
    # training moves the added units' outgoing weights off zero: the extra width is used
    assert after.net[4].weight[:, 16:].abs().sum() > 0 and start.net[4].weight[:, 16:].abs().sum() == 0


def test_a_warm_start_into_narrower_or_other_depth_layers_is_one_line_naming_the_file(tmp_path, capsys):
    src = tmp_path / "src"
    train_mappo(mappo_cfg(2, checkpoint_every=2), src, progress=False)
    state = src / "train_state.pt"
    for hidden, needle in [(["8", "8"], "is wider than this run's"), (["32"], "not the same layers as this run's")]:
        argv = ["train", "paper-exp1-n4", "--algo", "mappo", "--warm-start", str(state), "--hidden", *hidden]
        rc = main([*argv, "--out", str(tmp_path / "x"), "--no-progress"])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and f"{state}: learner: does not fit" in err and needle in err and "\n" not in err, err
        assert not (tmp_path / "x").exists()


def test_a_warm_start_from_an_actor_file_flies_it_and_trains_only_the_value_during_the_warmup(tmp_path):
    src, held, free = tmp_path / "src", tmp_path / "held", tmp_path / "free"
    train_mappo(mappo_cfg(2, checkpoint_every=2), src, progress=False)
    actor_file = src / "actor.pt"
    given = load_actor(actor_file)[0].state_dict()
    # 4 episodes in rollouts of 2: the first rollout (episodes 1-2) is inside a warm-up of 2, the second is not
    train_mappo(mappo_cfg(4, warm_start=str(actor_file), value_warmup=2, snapshots=(0, 2)), held, progress=False)
    start, at2 = load_actor(held / "actor_ep0.pt")[0].state_dict(), load_actor(held / "actor_ep2.pt")[0].state_dict()
    end, meta = load_actor(held / "actor.pt")
    assert all(torch.equal(start[k], given[k]) for k in given)  # the run begins with the file's actor
    assert all(torch.equal(at2[k], given[k]) for k in given)  # held through the warm-up
    assert not all(torch.equal(v, given[k]) for k, v in end.state_dict().items())  # and learns after it
    assert meta["warm_start"]["actor_only"] and meta["warm_start"]["from"] == str(actor_file)
    # the value learns during the warm-up; the spread is held at its fresh value
    torch.manual_seed(0)  # the run's seed: the learner the run built before loading the actor
    fresh = MAPPO((16, 16), mode="soft5")
    state2 = torch.load(held / "train_state_ep2.pt", weights_only=True)["learner"]
    assert any(not torch.equal(v, fresh.value.state_dict()[k]) for k, v in state2["value"].items())
    assert torch.equal(state2["std"]["log_std"], fresh.std.log_std.detach())
    # without the warm-up the first rollout already moves the actor
    train_mappo(mappo_cfg(4, warm_start=str(actor_file), snapshots=(2,)), free, progress=False)
    moved = load_actor(free / "actor_ep2.pt")[0].state_dict()
    assert not all(torch.equal(moved[k], given[k]) for k in given)


def test_an_actor_file_of_other_widths_or_a_warmup_as_long_as_the_run_is_one_line(tmp_path, capsys):
    src = tmp_path / "src"
    train_mappo(mappo_cfg(2, checkpoint_every=2), src, progress=False)
    base = ["train", "paper-exp1-n4", "--algo", "mappo", "--warm-start", str(src / "actor.pt"), "--no-progress"]
    for extra, needle in [
        (["--hidden", "32", "32"], f"{src / 'actor.pt'}: hidden/action_mode: an actor of [16, 16]"),
        (["--hidden", "16", "16", "--episodes", "4", "--value-warmup", "4"], "--value-warmup: 4 episodes"),
    ]:
        rc = main([*base, *extra, "--out", str(tmp_path / "x")])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and err.startswith(f"error: {needle}") and "\n" not in err, err
        assert not (tmp_path / "x").exists()


def test_a_warm_start_from_an_actor_of_an_earlier_layout_flies_it_with_zero_weights_on_the_appended_inputs(
    tmp_path,
):
    bundled, _ = load_actor("assets/scratch_actor.pt")
    assert bundled.obs_size < OBS_SIZE  # the from-scratch actor (layout v6) reads a prefix of today's observation
    cfg = mappo_cfg(
        2, warm_start="assets/scratch_actor.pt", hidden=bundled.hidden, actions=bundled.mode, snapshots=(0,)
    )
    train_mappo(cfg, tmp_path / "run", progress=False)
    start, _ = load_actor(tmp_path / "run" / "actor_ep0.pt")
    w = start.net[0].weight
    assert start.obs_size == OBS_SIZE and torch.equal(w[:, : bundled.obs_size], bundled.net[0].weight)
    assert not w[:, bundled.obs_size :].any()
    obs = torch.randn(7, OBS_SIZE)
    with torch.no_grad():
        assert torch.allclose(start(obs), bundled(obs[:, : bundled.obs_size]), atol=1e-6)
