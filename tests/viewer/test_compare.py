"""``play --compare``: policies side by side in one window; a kill in one panel happens in all."""

import numpy as np

import main
from sandbox.cli import play
from sandbox.viewer import compare
from sandbox.viewer.render import pygame
from tests.helpers import session

E = pygame.event.Event


def _app(**kw):
    sessions = [session("paper-exp1-n8", policy=p, seed=1) for p in ("lloyd", "idle")]
    return compare.CompareApp(sessions, ["lloyd", "idle"], panel=(240, 240), window=True, realtime=False, **kw)


def test_panels_step_together_and_differ_by_policy():
    app = _app()
    app.run(frames=31)  # 31 frames at 1/60 s, 1x speed: 5 steps
    a, b = app.sessions
    assert a.t == b.t == 5
    assert not np.array_equal(a.positions(), b.positions())  # lloyd moved, idle did not
    shot = pygame.surfarray.array3d(app.screen)
    assert shot.shape[:2] == (480, 240) and not np.array_equal(shot[:240], shot[240:])


def test_a_right_click_kills_that_uav_in_every_panel():
    app = _app()
    a, b = app.sessions
    pos = a.positions()[3]
    r = a.renderer((240, 240))
    x, y = (float(v) for v in r.to_screen(np.asarray(pos)))
    app.paused = True
    app.run(frames=1, script={0: [E(pygame.MOUSEBUTTONDOWN, pos=(x + 240, y), button=3)]})  # right panel
    assert "uav_3" not in a.env.agents and "uav_3" not in b.env.agents
    assert a.kills == b.kills == [(0, ("uav_3",))]


def test_keys_pause_step_and_quit():
    app = _app()
    key = lambda k, ch="": E(pygame.KEYDOWN, key=k, unicode=ch, mod=0)  # noqa: E731
    app.run(frames=3, script={0: [key(pygame.K_SPACE, " ")], 1: [key(pygame.K_PERIOD, ".")]})
    assert app.paused and app.sessions[0].t == 1
    app.run(frames=5, script={0: [key(pygame.K_q, "q")]})
    assert not app.running


def test_play_compare_builds_one_session_per_policy(monkeypatch, tmp_path):
    seen = {}

    class Recorder(compare.CompareApp):
        def run(self, frames=None, script=None):
            seen["labels"] = self.labels
            seen["seeds"] = [sb.seed for sb in self.sessions]
            return super().run(frames=2)

    monkeypatch.setattr(play, "display_problem", lambda: None)
    monkeypatch.setattr(compare, "CompareApp", Recorder)
    rc = main.main(["play", "default", "--compare", "lloyd,random", "--seed", "3", "--size", "480x240"])
    assert rc == 0 and seen == {"labels": ["lloyd", "random"], "seeds": [3, 3]}
    assert main.main(["play", "default", "--compare", "lloyd"]) == 2
