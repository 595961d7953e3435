"""The teaching studio, driven by posted pygame events: timeline, saved runs, plot, inspector, legend, controls."""

import ast

import numpy as np
import pytest

from sandbox.viewer.app import App
from sandbox.viewer.render import pygame  # noqa: I001 - sets PYGAME_HIDE_SUPPORT_PROMPT first
from sandbox.viewer.theme import PALETTE
from sandbox.viewer.widgets import Button
from tests.helpers import ROOT, session

E = pygame.event.Event


def key(k, ch="", mod=0):
    return E(pygame.KEYDOWN, key=k, unicode=ch, mod=mod)


def click(pos, button=1):
    return [E(pygame.MOUSEBUTTONDOWN, pos=pos, button=button), E(pygame.MOUSEBUTTONUP, pos=pos, button=button)]


def make_app(tmp_path, policy="lloyd", scenario="default", size=(900, 700)):
    from agents.policies import make_policy

    menu = {n: (lambda env, n=n: make_policy(n, env)) for n in (policy, "idle")}
    return App(
        session(scenario, policy=policy), policies=menu, size=size, window=True, realtime=False, out_dir=tmp_path
    )


@pytest.fixture
def app(tmp_path):
    a = make_app(tmp_path)
    a.steps_per_frame = 1
    a.run(frames=30)
    a.steps_per_frame = None
    a.run(frames=1, script={0: [key(pygame.K_SPACE, " ")]})
    yield a
    a.close()


def screen(app, p):
    return tuple(float(v) for v in app.renderer.to_screen(np.array(p)))


def bar_x(app, step):
    tl = app.studio.timeline
    return tl.x_of(step, tl.span(app.sb)), tl.bar.centery


def button(app, name):
    b = app.studio.bar.find(name)
    assert isinstance(b, Button) and b.rect.width, name
    return b.rect.center


def test_timeline_scrubs_and_keys_step_through_the_recorded_run(app):
    sb = app.sb
    assert app.paused and sb.t == sb.length == 30
    history = [dict(m) for m in sb.history]
    down, x10, x20 = bar_x(app, 5), bar_x(app, 10), bar_x(app, 20)
    script = {
        0: [E(pygame.MOUSEBUTTONDOWN, pos=down, button=1)],
        1: [E(pygame.MOUSEMOTION, pos=x20, rel=(0, 0), buttons=(1, 0, 0))],
        2: [E(pygame.MOUSEMOTION, pos=x10, rel=(0, 0), buttons=(1, 0, 0))],
        3: [E(pygame.MOUSEBUTTONUP, pos=x10, button=1)],
    }
    app.run(frames=4, script=script)
    assert sb.t == 10 and sb.length == 30 and not app.studio.timeline.scrubbing
    assert sb.history[-1] == history[10]  # the state the run first reached at step 10
    app.run(frames=2, script={0: [key(pygame.K_RIGHT)], 1: [key(pygame.K_RIGHT)]})
    assert sb.t == 12 and sb.length == 30  # the recorded steps, not new ones
    app.run(frames=1, script={0: [key(pygame.K_LEFT)]})
    assert sb.t == 11
    app.run(frames=1, script={0: [key(pygame.K_END)]})
    assert sb.t == 30 and sb.history == history
    app.run(frames=1, script={0: [key(pygame.K_HOME)]})
    assert sb.t == 0 and sb.length == 30
    end = bar_x(app, 30)  # the handle at the bar's right end can be grabbed and dragged back
    script = {0: [E(pygame.MOUSEBUTTONDOWN, pos=end, button=1)], 1: [E(pygame.MOUSEMOTION, pos=x20, rel=(0, 0))]}
    app.run(frames=1, script={0: [key(pygame.K_END)]})
    app.run(frames=3, script=script)
    assert sb.t == 20


def test_a_kill_at_a_past_step_forks_the_run_and_the_timeline_shows_it(app):
    sb = app.sb
    app.run(frames=2, script={0: [key(pygame.K_HOME)], 1: [key(pygame.K_RIGHT)] * 10})
    assert sb.t == 10
    pos = sb.positions()
    app.run(frames=1, script={0: click(screen(app, pos[3]), 3)})
    assert "uav_3" not in sb.env.agents
    assert sb.length == 10 and [e["kind"] for e in sb.log] == ["kill"]  # the old future is gone
    app.run(frames=1, script={0: [key(pygame.K_RIGHT)] * 5})  # the new branch goes on; the handle moves on
    assert sb.t == sb.length == 15 and (10, (235, 87, 87), True) in app.studio.timeline.marks(sb)
    frame = pygame.surfarray.array3d(app.renderer.surface).transpose(1, 0, 2)
    x, y = bar_x(app, 10)  # the kill's mark, in the wreck colour, on the bar
    col = frame[int(y) - 2 : int(y) + 3, int(x) - 1 : int(x) + 2].reshape(-1, 3).astype(int)
    assert (np.abs(col - np.array([235, 87, 87])).sum(axis=1) < 60).any()


def test_ctrl_s_saves_the_run_and_play_load_opens_it_at_its_last_step(app, tmp_path, monkeypatch):
    import main
    from sandbox.cli import play
    from sandbox.viewer import app as app_module

    pos = app.sb.positions()
    app.run(frames=1, script={0: click(screen(app, pos[2]), 3)})  # a kill at step 30
    app.run(frames=3, script={0: [key(pygame.K_RIGHT)] * 3})
    app.run(frames=1, script={0: [key(pygame.K_s, "s", pygame.KMOD_LCTRL)]})
    runs = list(tmp_path.glob("ddmdac-run-*.json"))
    assert len(runs) == 1 and not list(tmp_path.glob("ddmdac-screenshot-*"))
    seen = {}

    class Recorder(app_module.App):
        def run(self, frames=None, script=None):
            seen["t"], seen["length"], seen["pos"] = self.sb.t, self.sb.length, self.sb.positions()
            seen["kills"] = self.sb.kills
            return super().run(frames=2)

    monkeypatch.setattr(play, "display_problem", lambda: None)
    monkeypatch.setattr(app_module, "App", Recorder)
    rc = main.main(["play", "--load", str(runs[0]), "--size", "400x400", "--out-dir", str(tmp_path)])
    assert rc == 0
    assert seen["t"] == seen["length"] == app.sb.length == 33
    np.testing.assert_array_equal(seen["pos"], app.sb.positions())
    assert seen["kills"] == app.sb.kills == [(30, ("uav_2",))]
    assert main.main(["play", "--load", str(tmp_path / "nope.json")]) == 2
    assert main.main(["play", "default", "--load", str(runs[0])]) == 2


def test_plot_panel_opens_beside_the_field_and_keeps_the_branch_after_a_seek(app):
    field = app.renderer.field_rect.copy()
    app.run(frames=1, script={0: [key(pygame.K_l, "l")]})
    assert app.show_plot and "plot" in app.studio.rects
    rect = app.studio.rects["plot"]
    assert app.renderer.field_rect.right <= rect.left and app.renderer.field_rect.x < field.x
    frame = pygame.surfarray.array3d(app.renderer.surface).transpose(1, 0, 2)
    panel = frame[rect.top : rect.bottom, rect.left : rect.right].reshape(-1, 3).astype(int)
    assert (np.abs(panel - np.array(PALETTE[0])).sum(axis=1) < 30).sum() > 30  # the connected-coverage line
    app.run(frames=1, script={0: [key(pygame.K_HOME)]})
    assert len(app.studio.branch.rows) == 31 and len(app.sb.history) == 1  # the branch ahead stays plotted
    app.run(frames=1, script={0: [key(pygame.K_a, "a")]})  # an edit at step 0 forks: the old future goes
    assert len(app.studio.branch.rows) == 1
    assert len(app.studio.branch.ghost) == 31  # ... and stays on the plot, faint, as the branch before the fork
    app.run(frames=1, script={0: [key(pygame.K_RIGHT)] * 5})
    app.run(frames=1, script={0: [key(pygame.K_RIGHTBRACKET)]})  # a range change keeps the old run to compare
    assert len(app.studio.branch.ghost) == 6 and app.studio.branch.rows == app.sb.history
    app.run(frames=1, script={0: [key(pygame.K_l, "l")]})
    assert not app.show_plot and app.renderer.field_rect == field


def test_click_inspects_a_uav_without_editing_the_run(app):
    sb = app.sb
    pos = sb.positions()
    log, length = list(sb.log), sb.length
    app.run(frames=1, script={0: click(screen(app, pos[4]))})
    assert app.selected == "uav_4" and app.dragging is None
    assert sb.log == log and sb.length == length  # selecting is not an edit
    ins = app.inspection()
    assert ins.goal is not None and ins.weights is None  # lloyd: a goal, no action probabilities
    assert len(ins.sensor_points) == 25 and ins.info["component_size"] >= 1
    assert "inspector" in app.studio.rects
    app.run(frames=1, script={0: click(screen(app, (0.95, -0.95)))})  # empty ground
    assert app.selected is None and "inspector" not in app.studio.rects


def test_inspector_shows_the_learned_actors_action_probabilities(tmp_path):
    a = make_app(tmp_path, policy="learned")
    try:
        a.steps_per_frame = 1
        a.run(frames=5)
        a.paused = True
        a.run(frames=1, script={0: click(screen(a, a.sb.positions()[1]))})
        ins = a.inspection()
        assert a.selected == "uav_1" and ins.weights is not None and ins.weights.sum() == pytest.approx(1, abs=1e-5)
        assert ins.goal is None
    finally:
        a.close()


def test_legend_and_layer_keys(app):
    app.run(frames=1, script={0: [key(pygame.K_e, "e")]})
    assert app.show_legend and "legend" in app.studio.rects
    layers = app.renderer.layers
    before = (layers.comm, layers.voronoi, layers.labels)
    app.run(frames=1, script={0: [key(pygame.K_1, "1"), key(pygame.K_4, "4"), key(pygame.K_5, "5")]})
    assert (layers.comm, layers.voronoi, layers.labels) == tuple(not b for b in before)


def test_control_bar_buttons(app):
    app.run(frames=1, script={0: click(button(app, "pause"))})
    assert not app.paused
    app.run(frames=1, script={0: click(button(app, "fast"))})
    assert app.speed == 4.0
    app.run(frames=1, script={0: click(button(app, "slow"))})
    assert app.speed == 0.25
    app.run(frames=1, script={0: click(button(app, "normal")) + click(button(app, "pause"))})
    assert app.speed == 1.0 and app.paused
    t = app.sb.t
    app.run(frames=1, script={0: click(button(app, "step"))})
    assert app.sb.t == t + 1
    app.run(frames=1, script={0: click(button(app, "reset"))})
    assert app.sb.t == 0 and app.sb.length == 0


def test_ranges_change_from_the_current_step_on(app):
    sb, t, pos = app.sb, app.sb.t, app.sb.positions()
    comm = sb.scenario.comm_range
    app.run(frames=1, script={0: click(button(app, "comm+"))})
    assert app.sb is not sb and app.sb.scenario.comm_range == pytest.approx(comm + 0.05)
    assert app.sb.t == t and np.array_equal(app.sb.positions(), pos)  # the swarm stands where it stood
    assert app.studio.bar.find("comm").label == f"comm {comm + 0.05:.2f}"
    r = app.sb.scenario.coverage_radius
    app.run(frames=1, script={0: [key(pygame.K_SEMICOLON, ";")]})
    assert app.sb.scenario.coverage_radius == pytest.approx(r - 0.01) and app.sb.t == t
    app.run(frames=1, script={0: [key(pygame.K_RIGHT)]})
    assert app.sb.t == t + 1


def test_untrained_ranges_warn_for_the_learned_actor(tmp_path):
    from sandbox.viewer.classroom import trained_ranges, untrained_warning

    a = make_app(tmp_path, policy="learned")
    try:
        ranges = trained_ranges(a.sb.policy)
        assert ranges["coverage_radius"] == (0.12, 0.12) and ranges["comm_range"] == (0.35, 1.0)
        assert untrained_warning(a.sb.policy, a.scenario) is None
        a.run(frames=1, script={0: [key(pygame.K_QUOTE, "'")]})
        assert "trained 0.12" in untrained_warning(a.sb.policy, a.scenario)
        assert a._badges()[0].endswith("(trained 0.12)")
    finally:
        a.close()
    lloyd = session("default", policy="lloyd")
    assert untrained_warning(lloyd.policy, lloyd.scenario.with_changes(comm_range=3.0)) is None


def test_scenario_buttons_cycle_the_shipped_scenarios(app):
    from sandbox.core.catalog import shipped_names

    names = shipped_names()
    first = app.scenario.name
    app.run(frames=1, script={0: [key(pygame.K_PAGEDOWN)]})
    i = names.index("default")
    assert app.sb.t == 0 and app.scenario.name != first
    assert app.sb.scenario.source.endswith(f"{names[(i + 1) % len(names)]}.toml")
    app.run(frames=1, script={0: click(button(app, "scenario-"))})
    assert app.scenario.name == first


def test_help_overlay_lists_every_key_the_handler_knows():
    src = (ROOT / "sandbox" / "viewer" / "keys.py").read_text()
    from sandbox.viewer.keys import HELP

    shown = " ".join(k for k, _ in HELP)
    for name in sorted(set(__import__("re").findall(r"pg\.K_([A-Za-z0-9_]+)", src))):
        label = {"ESCAPE": "Esc", "SPACE": "Space", "PERIOD": ".", "KP_PERIOD": ".", "RIGHT": "Right", "LEFT": "Left",
                 "HOME": "Home", "END": "End", "PLUS": "+", "EQUALS": "+", "KP_PLUS": "+", "MINUS": "-",
                 "KP_MINUS": "-", "LEFTBRACKET": "[", "RIGHTBRACKET": "]", "SEMICOLON": ";", "QUOTE": "'",
                 "PAGEUP": "PgUp", "PAGEDOWN": "PgDn"}.get(name, name.upper())  # fmt: skip
        assert label in shown, name


def test_the_viewer_never_imports_agents():
    for path in (ROOT / "sandbox" / "viewer").glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("agents"), path
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("agents") for a in node.names), path


def test_studio_benchmark_figures_are_measured_with_the_panels_open():
    from agents.policies import make_policy
    from sandbox.core.catalog import load
    from sandbox.viewer.studio_bench import seek_ms, studio_fps

    base = load("default")
    fps = studio_fps(base, lambda env: make_policy("lloyd", env), seconds=0.2, per_frame=1, size=400)
    assert 0 < fps < 10_000
    assert seek_ms(base, lambda env: make_policy("idle", env), steps=30) > 0


@pytest.mark.parametrize("size", [(640, 480), (800, 800), (1280, 720), (1600, 1000)])
def test_panels_timeline_and_controls_never_cover_the_field(tmp_path, size):
    a = make_app(tmp_path, size=size)
    try:
        a.selected = "uav_0"
        a.run(frames=2, script={0: [key(pygame.K_l, "l"), key(pygame.K_e, "e")]})
        r, st = a.renderer, a.studio
        field = r.field_rect
        assert field.width > 0.35 * size[0] or field.height > 0.45 * size[1]
        for rect in [st.side, st.timeline.rect, st.bar.rect, *st.rects.values()]:
            assert not field.colliderect(rect), rect
        assert field.top >= r.hud.top and st.bar.rect.bottom <= size[1] - r.hud.bottom
        assert st.bar.shown >= 3  # time, ranges and scenario buttons fit at any of these sizes
    finally:
        a.close()


def test_inspector_draws_the_neighbours_the_uav_observes_not_the_true_graph():
    from agents.policies import make_policy
    from sandbox.cli.args import with_faults
    from sandbox.core.catalog import load
    from sandbox.session import Session
    from sandbox.viewer.inspector import Inspection

    plain = session("default", policy="lloyd")
    plain.run(40)
    ins = Inspection(plain.env, plain.policy, "uav_0")
    pos = plain.positions()
    assert len(ins.neighbours) >= 1
    for q in ins.neighbours:  # each observed offset lands on a live UAV
        assert np.min(np.hypot(*(pos - q).T)) < 1e-5
    blind = Session(with_faults(load("default"), ["blind"]), policy=lambda env: make_policy("lloyd", env), seed=0)
    blind.run(40)
    assert len(blind.env.graph.edges) > 0  # the links are there ...
    assert len(Inspection(blind.env, blind.policy, "uav_0").neighbours) == 0  # ... but the UAV sees none


def test_the_inspector_marks_the_cell_centroid_the_uav_observes_near_lloyds_goal_for_it():
    from sandbox.viewer.inspector import Inspection

    sb = session("default", policy="lloyd")
    sb.run(60)
    r = sb.env.scenario.coverage_radius
    seen = [Inspection(sb.env, sb.policy, name) for name in sb.env.agents]
    goals = np.array([ins.goal for ins in seen])
    for ins in seen:
        assert ins.cell is not None and 0 < ins.cell_disks < sb.env.target_area / (np.pi * r * r)
        gap = np.hypot(*(goals - ins.cell).T)  # the cell Lloyd's method steps it toward, as the UAV sees it
        assert gap[seen.index(ins)] < 0.5 * r and np.argmin(gap) == seen.index(ins)
        off = np.hypot(*(ins.cell - ins.pos)) / r
        assert dict(ins.rows())["its cell"] == f"{ins.cell_disks:.1f} disks, {off:.1f} r off"


def test_dragging_the_target_moves_it_and_the_run_records_it(tmp_path):
    from agents.policies import make_policy
    from sandbox.session import Session
    from sandbox.viewer.app import App

    sb = Session.from_scenario("default", policy=lambda env: make_policy("idle", env), seed=0)
    app = App(sb, size=(640, 640), window=True, realtime=False, out_dir=tmp_path)
    try:
        sb.run(3)
        target = sb.env.target
        cx, cy = target.centroid.x, target.centroid.y
        occupied = [tuple(p) for p in sb.body_positions()]
        # a point of the target away from every UAV
        spot = next(
            (cx + dx, cy + dy)
            for dx in (0.0, 0.1, -0.1, 0.2, -0.2)
            for dy in (0.0, 0.1, -0.1)
            if target.contains(__import__("shapely").Point(cx + dx, cy + dy))
            and min(np.hypot(cx + dx - x, cy + dy - y) for x, y in occupied) > 0.1
        )
        start = tuple(float(v) for v in app.renderer.to_screen(np.array(spot)))
        end = tuple(float(v) for v in app.renderer.to_screen(np.array((spot[0], spot[1] + 0.2))))
        E = pygame.event.Event
        app.run(frames=3, script={
            0: [E(pygame.MOUSEBUTTONDOWN, pos=start, button=1)],
            1: [E(pygame.MOUSEMOTION, pos=end, rel=(0, 0), buttons=(1, 0, 0))],
            2: [E(pygame.MOUSEBUTTONUP, pos=end, button=1)],
        })  # fmt: skip
        assert sb.env.target_offset[1] == pytest.approx(0.2, abs=0.01)
        assert [e["kind"] for e in sb.log] == ["target"]
        moved = sb.env.target.bounds
        sb.step()
        sb.seek(0)
        sb.seek(sb.length)  # the edit replays with the run
        assert sb.env.target.bounds == pytest.approx(moved)
    finally:
        app.close()


def test_inspector_names_the_sixth_step_and_says_when_a_whole_group_may_not_take_it():
    from sandbox.viewer.inspector import Inspection

    sb = session("default", policy="learned")  # the bundled actor flies soft5+meet-short
    start = Inspection(sb.env, sb.policy, "uav_0")
    assert start.labels[-1] == "to meeting pt" and len(start.weights) == len(start.labels) == 6
    assert sb.env.metrics()["components"] > 1 and not start.withheld.any()  # short of the fleet: offered
    assert sb.run_until(lambda m: m["components"] == 1, within=150) is not None
    whole = Inspection(sb.env, sb.policy, "uav_0")
    assert whole.withheld.tolist() == [False] * 5 + [True]  # a whole group: the sixth step is withheld ...
    assert whole.weights[5] == 0 and whole.weights[:5].sum() == pytest.approx(1, abs=1e-5)  # ... and weighs 0
