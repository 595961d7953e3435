"""``train --collision-discount``: every training env flies Eq. 8 with the given gamma_r; nothing else changes."""

import json

import torch

import sandbox.core.env as env_module
from agents.train_mappo import train_mappo
from sandbox.cli import main
from tests.helpers import mappo_cfg


def _recording(monkeypatch):
    """Each CoverageEnv the training loop builds, its scenario's collision discount appended to a list."""
    seen = []

    class Recording(env_module.CoverageEnv):
        def __init__(self, scenario, *args, **kwargs):
            seen.append(scenario.collision_discount)
            super().__init__(scenario, *args, **kwargs)

    monkeypatch.setattr(env_module, "CoverageEnv", Recording)
    return seen


def test_every_training_env_flies_the_given_discount_and_the_run_records_it(tmp_path, monkeypatch):
    seen = _recording(monkeypatch)
    train_mappo(mappo_cfg(4, collision_discount=0.5), tmp_path / "a", progress=False)
    assert len(seen) >= 2 and set(seen) == {0.5}  # shipped and random targets alike
    meta = torch.load(tmp_path / "a" / "actor.pt", weights_only=True)["meta"]
    assert json.loads(meta["config"])["collision_discount"] == 0.5
    seen.clear()
    train_mappo(mappo_cfg(4), tmp_path / "b", progress=False)
    assert len(seen) >= 2 and set(seen) == {0.99}  # the scenarios' own: the paper's 0.99


def test_a_discount_outside_0_to_1_or_for_maddpg_is_one_line(tmp_path, capsys):
    base = ["train", "paper-exp1-n4", "--episodes", "2", "--no-progress", "--out", str(tmp_path / "x")]
    for extra, needle in [
        (["--algo", "mappo", "--collision-discount", "1.5"], "--collision-discount: must be in (0, 1]"),
        (["--algo", "maddpg", "--collision-discount", "0.9"], "--collision-discount: a training option of MAPPO's"),
    ]:
        rc = main([*base, *extra])
        err = capsys.readouterr().err.strip()
        assert rc == 2 and err.startswith(f"error: {needle}") and "\n" not in err, err
        assert not (tmp_path / "x").exists()
