"""``main.py play``: the app runs the exact reward path (as the docs say) at a usable frame rate."""

import time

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


def test_exact_path_keeps_the_app_above_30_fps_with_8_uavs():
    from agents.policies import make_policy
    from sandbox.session import Session

    sb = Session.from_scenario("default", policy=lambda env: make_policy("lloyd", env), reward_path="exact")
    app = app_module.App(sb, size=(800, 800), window=False, realtime=False, steps_per_frame=1)
    app.run(frames=5)
    t0 = time.perf_counter()
    frames = app.run(frames=60)
    fps = frames / (time.perf_counter() - t0)
    assert fps > 30, f"{fps:.0f} fps stepping every frame"  # measured about 130 on a shared 2-core machine
