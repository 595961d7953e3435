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
