"""The interactive app driven by scripted pygame events on the dummy display."""

import numpy as np
import pytest

from sandbox.viewer.app import SPEEDS, App
from sandbox.viewer.render import pygame  # noqa: I001 - sets PYGAME_HIDE_SUPPORT_PROMPT first
from tests.helpers import ROOT, session

E = pygame.event.Event
FAR = [(-0.9 + 0.05 * i, 0.9) for i in range(8)]


def key(k, ch=""):
    return E(pygame.KEYDOWN, key=k, unicode=ch, mod=0)


def click(pos, button):
    return [E(pygame.MOUSEBUTTONDOWN, pos=pos, button=button), E(pygame.MOUSEBUTTONUP, pos=pos, button=button)]


@pytest.fixture
def app(tmp_path):
    from agents.policies import make_policy

    menu = {name: (lambda env, name=name: make_policy(name, env)) for name in ("idle", "lloyd", "random")}
    a = App(
        session("default", policy="idle"), policies=menu, size=(320, 320), window=True, realtime=False, out_dir=tmp_path
    )
    for i, p in enumerate(FAR):
        a.sb.env.move_agent(f"uav_{i}", p)
    a._sync_positions()
    yield a
    a.close()


def screen(app, p):
    return tuple(float(v) for v in app.renderer.to_screen(np.array(p)))


def test_loop_runs_scripted_frames_and_exits_cleanly(app):
    script = {3: [key(pygame.K_h, "h")], 10: [key(pygame.K_h, "h")], 40: [E(pygame.QUIT)]}
    n = app.run(frames=100, script=script)
    assert n == 41 and not app.running
    assert app.sb.t == 41 // 6  # 1x speed: one 0.1 s step per six 1/60 s frames
    assert not app.show_help
    assert pygame.display.get_surface().get_size() == (320, 320)
    assert pygame.mixer.get_init() is None


def test_events_from_the_pygame_queue_are_handled(app):
    pygame.event.post(E(pygame.KEYDOWN, key=pygame.K_SPACE, unicode=" ", mod=0))
    app.run(frames=2)
    assert app.paused


def test_right_click_kills_the_uav_under_it(app):
    app.sb.env.move_agent("uav_3", (0.2, 0.1))
    app.run(frames=2, script={0: click(screen(app, (0.205, 0.1)), 3)})
    assert "uav_3" not in app.sb.env.agents
    assert app.sb.kills == [(0, ("uav_3",))]
    assert len(app.sb.env.agents) == 7
    # a right click on empty space kills nothing
    app.run(frames=2, script={0: click(screen(app, (-0.5, -0.5)), 3)})
    assert len(app.sb.env.agents) == 7


def test_drag_moves_the_uav_towards_the_cursor_and_it_still_collides(app):
    env = app.sb.env
    env.move_agent("uav_0", (-0.5, 0.0))
    env.move_agent("uav_1", (0.0, 0.0))  # in the way
    app._sync_positions()
    app.steps_per_frame = 1
    start, goal = screen(app, (-0.5, 0.0)), screen(app, (0.5, 0.0))
    script = {0: [E(pygame.MOUSEBUTTONDOWN, pos=start, button=1)]}
    for k in range(1, 11):  # sweep the cursor to the goal over ten frames
        p = tuple(np.add(start, np.subtract(goal, start) * k / 10))
        script[k] = [E(pygame.MOUSEMOTION, pos=p, rel=(0, 0), buttons=(1, 0, 0))]
    gaps = []
    for k in range(30):
        app.run(frames=1, script={0: script.get(k, [])})
        pos = app.sb.positions()
        gaps.append(float(np.hypot(*(pos[0] - pos[1]))))
    assert app.dragging == "uav_0" and env.world.grabbed == 0
    pos = app.sb.positions()
    assert pos[0][0] > 0.0  # well on its way from -0.5 to the cursor at 0.5
    assert np.hypot(*(pos[0] - [0.5, 0.0])) < np.hypot(*(pos[0] - [-0.5, 0.0]))
    assert np.hypot(*(pos[1] - [0.0, 0.0])) > 0.03  # the obstacle was shoved
    r = env.scenario.body_radius
    assert min(gaps) > 2 * r - 0.02  # the bodies never passed through each other
    app.run(frames=1, script={0: [E(pygame.MOUSEBUTTONUP, pos=goal, button=1)]})
    assert app.dragging is None and env.world.grabbed is None


def test_keys_kill_add_pause_step_speed_policy_help(app):
    env = app.sb.env
    env.move_agent("uav_2", (0.3, -0.3))
    app._sync_positions()
    at = screen(app, (0.3, -0.3))
    motion = E(pygame.MOUSEMOTION, pos=at, rel=(0, 0), buttons=(0, 0, 0))
    app.run(frames=1, script={0: [motion, key(pygame.K_k, "k")]})
    assert "uav_2" not in env.agents
    app.run(frames=1, script={0: [key(pygame.K_a, "a")]})
    assert "uav_8" in env.agents
    assert np.allclose(app.sb.positions()[8], (0.3, -0.3), atol=0.02)
    app.run(frames=1, script={0: [key(pygame.K_SPACE, " ")]})
    t = app.sb.t
    app.run(frames=30)
    assert app.sb.t == t
    app.run(frames=1, script={0: [key(pygame.K_PERIOD, ".")]})
    assert app.sb.t == t + 1
    app.run(frames=1, script={0: [key(pygame.K_EQUALS, "+"), key(pygame.K_EQUALS, "+")]})
    assert app.speed == SPEEDS[SPEEDS.index(1.0) + 2]
    app.run(frames=1, script={0: [key(pygame.K_MINUS, "-")]})
    assert app.speed == 2.0
    before = app.sb.policy_name
    app.run(frames=1, script={0: [key(pygame.K_p, "p")]})
    assert app.sb.policy_name != before
    app.run(frames=1, script={0: [key(pygame.K_SLASH, "?")]})
    assert app.show_help
    app.run(frames=1, script={0: [key(pygame.K_r, "r")]})
    assert app.sb.t == 0 and len(env.agents) == 8


def test_screenshot_recording_and_resize(app, tmp_path):
    app.run(frames=1, script={0: [key(pygame.K_s, "s")]})
    shots = list(tmp_path.glob("ddmdac-screenshot-*.png"))
    assert len(shots) == 1
    img = pygame.image.load(str(shots[0]))
    assert img.get_size() == (320, 320)
    app.steps_per_frame = 1
    app.run(frames=5, script={0: [key(pygame.K_g, "g")], 4: [key(pygame.K_g, "g")]})
    gifs = list(tmp_path.glob("ddmdac-recording-*.gif"))
    assert len(gifs) == 1
    import imageio.v3 as iio

    frames = iio.imread(gifs[0], index=None)
    assert frames.shape[0] == 5 and frames.shape[1:3] == (480, 480)  # the start + 4 steps
    scale = app.renderer.scale
    app.run(frames=1, script={0: [E(pygame.VIDEORESIZE, w=640, h=640, size=(640, 640))]})
    assert app.renderer.size == (640, 640)
    # twice the window, at least twice the field: the HUD, timeline, control bar and footer are text, not a
    # share of the window; the field fills the room they leave (one side touches it, less a margin)
    r = app.renderer
    assert 2 * scale <= r.scale
    assert r.field_area.contains(r.field_rect)
    pad = max(6, int(640 * 0.02))
    assert min(r.field_area.width - r.field_rect.width, r.field_area.height - r.field_rect.height) <= 2 * pad + 2
    assert list(tmp_path.glob(".*")) == []  # no temp files left behind


def test_play_without_a_display_writes_the_demo_gif(tmp_path, capsys):
    import main

    scenario = tmp_path / "short.toml"
    text = (ROOT / "scenarios" / "default.toml").read_text().replace("max_steps = 150", "max_steps = 4")
    scenario.write_text(text)
    out = tmp_path / "demo.gif"
    rc = main.main(["play", str(scenario), "--policy", "idle", "--demo-gif", str(out)])
    assert rc == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 and "no display" in lines[0] and str(out) in lines[0]
    import imageio.v3 as iio

    assert iio.imread(out, index=None).shape == (5, 480, 480, 3)


def test_p_cycles_every_bundled_actor_and_baseline_naming_each(tmp_path, monkeypatch):
    from sandbox.cli.play import policy_menu

    a = App(
        session("default", policy="idle"), policies=policy_menu("learned", None, 0), size=(320, 320), window=True,
        realtime=False, out_dir=tmp_path,
    )  # fmt: skip
    drawn = []
    draw = a.renderer.draw
    monkeypatch.setattr(a.renderer, "draw", lambda *args, **kw: drawn.append(kw.get("policy")) or draw(*args, **kw))
    seen, toasts = [], []
    try:
        for _ in range(18):
            a.run(frames=1, script={0: [key(pygame.K_p, "p")]})
            seen.append(a.sb.policy_name)
            toasts.append(a.toast[0])
    finally:
        a.close()
    assert seen[:17] == [
        "learned", "mappo", "maddpg", "imitation", "learned-rally", "learned-links", "learned-compact",
        "learned-compact-small", "learned-sym", "learned-polish", "learned-hold", "learned-fill",
        "learned-relocate", "lloyd", "lloyd-fine", "random", "idle",
    ]  # fmt: skip
    assert seen[17] == "learned"
    assert toasts[:4] == ["policy learned", "policy mappo", "policy maddpg", "policy imitation"]
    assert "learned" in drawn and "mappo" in drawn and "learned-rally" in drawn and "lloyd-fine" in drawn
