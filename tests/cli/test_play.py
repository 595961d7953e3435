"""``main.py play``: the app runs the exact reward path, as the docs say (its frame rate is a bench figure)."""

import main
from sandbox.cli import play
from sandbox.viewer import app as app_module


def test_play_flies_the_exact_reward_path(monkeypatch, tmp_path):
    seen = {}

    class Recorder(app_module.App):
        def run(self, frames=None, script=None):
            seen["path"] = self.sb.reward_path
            seen["env_path"] = self.sb.env.reward_path
            return super().run(frames=3)

    monkeypatch.setattr(play, "display_problem", lambda: None)
    monkeypatch.setattr(app_module, "App", Recorder)
    rc = main.main(["play", "default", "--policy", "lloyd", "--size", "320x320", "--out-dir", str(tmp_path)])
    assert rc == 0
    assert seen == {"path": "exact", "env_path": "exact"}
