"""The target editor (``main.py edit``) driven by pygame events posted to the dummy display's queue."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import main
from sandbox.cli import edit as edit_cli
from sandbox.core.catalog import load
from sandbox.viewer import editor as editor_module
from sandbox.viewer.editor import Editor
from sandbox.viewer.render import pygame  # noqa: I001 - sets PYGAME_HIDE_SUPPORT_PROMPT first
from tests.helpers import ROOT

E = pygame.event.Event
BOUNDARY = [(-0.7, -0.5), (0.7, -0.6), (0.8, 0.5), (0.0, 0.75), (-0.75, 0.45)]
HOLE = [(-0.2, -0.1), (0.25, -0.2), (0.1, 0.25)]
RECT = [(-0.5, -0.25), (0.5, -0.25), (0.5, 0.25), (-0.5, 0.25)]  # the default scenario's target


def idle_policies():
    from agents.policies import make_policy

    return {"idle": lambda env: make_policy("idle", env)}


def make_editor(tmp_path, keep_target=False, scenario="default"):
    return Editor(
        load(scenario),
        tmp_path / "out.toml",
        idle_policies(),
        keep_target=keep_target,
        size=(480, 480),
        window=True,
        realtime=False,
        out_dir=tmp_path,
    )


@pytest.fixture
def ed(tmp_path):
    e = make_editor(tmp_path)
    yield e
    e.close()


@pytest.fixture
def rect_ed(tmp_path):
    e = make_editor(tmp_path, keep_target=True)
    yield e
    e.close()


def sp(ed, p):
    return tuple(float(v) for v in ed.renderer.to_screen(np.array(p)))


def press(ed, p, button=1):
    return E(pygame.MOUSEBUTTONDOWN, pos=sp(ed, p), button=button)


def release(ed, p, button=1):
    return E(pygame.MOUSEBUTTONUP, pos=sp(ed, p), button=button)


def motion(ed, p, buttons=(1, 0, 0)):
    return E(pygame.MOUSEMOTION, pos=sp(ed, p), rel=(0, 0), buttons=buttons)


def click(ed, p, button=1):
    return [press(ed, p, button), release(ed, p, button)]


def key(k, mod=0, ch=""):
    return E(pygame.KEYDOWN, key=k, unicode=ch, mod=mod)


ENTER = key(pygame.K_RETURN)
CTRL_S = key(pygame.K_s, pygame.KMOD_CTRL, "\x13")
TAB = key(pygame.K_TAB, ch="\t")


def polygon(ed, points):
    """The events that draw ``points`` and close them with Enter."""
    return [ev for p in points for ev in click(ed, p)] + [ENTER]


def post(ed, events, frames=2):
    """Put ``events`` on pygame's queue and let the editor run ``frames`` frames."""
    pygame.event.clear()
    for ev in events:
        pygame.event.post(ev)
    ed.run(frames=frames)


def near(a, b, ed):
    """Equal to within half a pixel (the mouse's resolution)."""
    return np.allclose(a, b, atol=0.5 / ed.renderer.scale)


def test_draw_a_polygon_and_a_hole_then_save_a_file_check_accepts(ed, tmp_path):
    out = tmp_path / "out.toml"
    post(ed, polygon(ed, BOUNDARY) + polygon(ed, HOLE))
    assert len(ed.sketch.rings) == 2 and not ed.sketch.draft
    assert not out.exists()  # nothing is written before Ctrl+S
    post(ed, [CTRL_S])
    assert out.is_file(), ed.message
    res = subprocess.run(
        [sys.executable, "main.py", "check", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stdout + res.stderr
    assert "1 holes" in res.stdout
    s = load(out)
    assert len(s.target) == 5 and len(s.holes) == 1 and len(s.holes[0]) == 3
    assert near(s.target, BOUNDARY, ed) and near(s.holes[0], HOLE, ed)
    assert s == ed.saved
    base = load("default")  # everything but the target comes from the scenario edited
    assert (s.count, s.bounds, s.coverage_radius, s.max_steps) == (8, base.bounds, base.coverage_radius, 150)
    assert not ed.dirty and ed.message is not None and not ed.message[1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.toml"]  # no temporary file left beside it


def test_dragging_a_vertex_moves_exactly_that_vertex(rect_ed):
    ed = rect_ed
    before = [list(r) for r in ed.sketch.rings]
    goal = (0.7, 0.6)
    path = [(0.55, 0.35), (0.62, 0.48), goal]
    post(ed, [press(ed, RECT[2])] + [motion(ed, p) for p in path] + [release(ed, goal)])
    after = ed.sketch.rings[0]
    assert near(after[2], goal, ed)
    assert after[:2] == before[0][:2] and after[3:] == before[0][3:]  # the others did not move at all
    assert len(after) == 4 and not ed.sketch.draft  # a drag adds no vertex
    post(ed, [motion(ed, (0.0, 0.0), buttons=(0, 0, 0))])  # after the release the cursor moves nothing
    assert near(ed.sketch.rings[0][2], goal, ed)


def test_right_click_deletes_the_vertex_under_the_cursor(rect_ed):
    ed = rect_ed
    post(ed, click(ed, (0.0, 0.6), button=3))  # empty ground: nothing to delete
    assert ed.sketch.rings[0] == RECT
    post(ed, click(ed, RECT[1], button=3))
    assert ed.sketch.rings[0] == [RECT[0], RECT[2], RECT[3]]
    tri = [(-0.1, -0.1), (0.1, -0.1), (0.0, 0.1)]
    post(ed, polygon(ed, tri))
    post(ed, click(ed, RECT[0], button=3))  # a 3-vertex boundary with a hole: refused
    assert len(ed.sketch.rings) == 2 and ed.message[1]
    post(ed, click(ed, tri[2], button=3))  # a 3-vertex hole goes away
    assert ed.sketch.rings == [[RECT[0], RECT[2], RECT[3]]]


def test_a_self_intersecting_polygon_is_refused_and_the_file_is_untouched(ed, tmp_path):
    out = tmp_path / "out.toml"
    out.write_bytes(b"old contents\n")
    bowtie = [(-0.5, -0.5), (0.5, 0.5), (0.5, -0.5), (-0.5, 0.5)]
    post(ed, polygon(ed, bowtie) + [CTRL_S])
    assert out.read_bytes() == b"old contents\n"
    text, problem, _ = ed.message
    assert problem and "target.polygon" in text and "Self-intersection" in text
    assert 0 in ed.sketch.problems()  # drawn in red before any save
    assert ed.saved is None and ed.dirty
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.toml"]


def test_a_hole_outside_the_boundary_is_refused(ed, tmp_path):
    out = tmp_path / "out.toml"
    post(ed, polygon(ed, RECT) + polygon(ed, [(0.6, 0.6), (0.9, 0.6), (0.8, 0.9)]))
    assert "not inside the boundary" in ed.message[0]  # said when it is closed
    post(ed, [CTRL_S])
    assert not out.exists()
    assert ed.message[1] and "target.holes[0]" in ed.message[0]


def test_the_draft_keys_enter_backspace_and_esc(ed):
    post(ed, click(ed, (0.0, 0.0)) + click(ed, (0.3, 0.0)) + [ENTER])
    assert ed.sketch.rings == [] and len(ed.sketch.draft) == 2 and ed.message[1]  # 2 vertices cannot close
    post(ed, [key(pygame.K_BACKSPACE)])
    assert ed.sketch.draft == [(0.0, 0.0)]
    post(ed, [CTRL_S])  # an open polygon is not saved
    assert "finish the polygon" in ed.message[0]
    post(ed, [key(pygame.K_ESCAPE)])
    assert ed.sketch.draft == [] and ed.running
    post(ed, [key(pygame.K_ESCAPE)])  # unsaved edits: the first Esc only warns
    assert ed.running and "unsaved" in ed.message[0]
    post(ed, [key(pygame.K_ESCAPE)])
    assert not ed.running


def test_a_click_outside_the_world_adds_no_vertex(ed):
    post(ed, click(ed, (1.2, 0.0)))
    assert ed.sketch.draft == [] and ed.message[1]


def test_middle_drag_and_shift_drag_move_the_whole_target_inside_the_bounds(rect_ed):
    ed = rect_ed
    post(ed, polygon(ed, [(-0.1, -0.1), (0.1, -0.1), (0.0, 0.1)]))
    before = [np.array(r) for r in ed.sketch.rings]
    post(ed, [press(ed, (0.0, 0.0), 2), motion(ed, (0.2, 0.3), (0, 1, 0)), release(ed, (0.2, 0.3), 2)])
    for ring, old in zip(ed.sketch.rings, before):
        assert np.allclose(np.array(ring) - old, (0.2, 0.3), atol=1.0 / ed.renderer.scale)
    pygame.key.set_mods(pygame.KMOD_SHIFT)
    try:
        post(ed, [press(ed, (0.0, 0.0)), motion(ed, (0.9, 0.0)), release(ed, (0.9, 0.0))])
    finally:
        pygame.key.set_mods(0)
    xs = [x for ring in ed.sketch.rings for x, _ in ring]
    assert max(xs) == pytest.approx(1.0)  # stopped at the world's edge, shape unchanged
    assert np.allclose(np.ptp(np.array(ed.sketch.rings[0]), axis=0), np.ptp(before[0], axis=0))
    assert len(ed.sketch.draft) == 0  # a Shift-click adds no vertex


def test_delete_removes_the_hole_under_the_cursor(rect_ed):
    ed = rect_ed
    post(ed, polygon(ed, [(-0.1, -0.1), (0.1, -0.1), (0.0, 0.1)]))
    post(ed, [motion(ed, (0.3, 0.0), (0, 0, 0)), key(pygame.K_DELETE)])  # not inside a hole
    assert len(ed.sketch.rings) == 2
    post(ed, [motion(ed, (0.0, -0.05), (0, 0, 0)), key(pygame.K_DELETE)])
    assert ed.sketch.rings == [RECT]


def test_tab_runs_a_session_on_the_edited_target_and_comes_back(ed):
    post(ed, [TAB])  # nothing to run yet
    assert ed.mode == "edit" and ed.message[1] and "no target" in ed.message[0]
    post(ed, polygon(ed, BOUNDARY) + polygon(ed, HOLE) + [TAB])
    assert ed.mode == "run"
    sb = ed.app.sb
    assert sb.scenario.target == ed.sketch.outer() and sb.scenario.holes == ed.sketch.holes()
    assert sb.env.scenario.target == ed.sketch.outer()
    ed.run(frames=30)  # 1/60 s a frame at 1x: a 0.1 s step about every sixth frame
    assert sb.t >= 3
    post(ed, [TAB])
    assert ed.mode == "edit" and ed.app is None
    t = sb.t
    post(ed, polygon(ed, [(-0.5, -0.3), (-0.3, -0.3), (-0.4, -0.1)]), frames=20)  # editing steps nothing
    assert sb.t == t and len(ed.sketch.rings) == 3
    post(ed, [TAB])  # a new run on the changed target
    assert ed.mode == "run" and ed.app.sb is not sb and len(ed.app.sb.scenario.holes) == 2
    post(ed, [key(pygame.K_ESCAPE)])  # Esc also comes back
    assert ed.mode == "edit" and ed.running
    assert pygame.display.get_surface().get_size() == (480, 480)


def test_an_invalid_target_does_not_start_run_mode(ed):
    post(ed, polygon(ed, [(-0.5, -0.5), (0.5, 0.5), (0.5, -0.5), (-0.5, 0.5)]) + [TAB])
    assert ed.mode == "edit" and ed.app is None
    assert ed.message[1] and ed.message[0].startswith("cannot run: target.polygon")


def test_a_save_that_cannot_write_is_a_message_not_a_crash(tmp_path):
    folder = tmp_path / "gone"
    folder.mkdir()
    e = Editor(load("default"), folder / "x.toml", idle_policies(), size=(320, 320), realtime=False)
    try:
        folder.rmdir()
        post(e, [CTRL_S])
        assert e.running and e.message[1] and "cannot write" in e.message[0]
    finally:
        e.close()


def test_edit_to_an_unwritable_place_is_one_line_and_exit_2(tmp_path):
    for out in (tmp_path / "no-such-folder" / "x.toml", tmp_path, ROOT / "main.py" / "x.toml"):
        res = subprocess.run(
            [sys.executable, "main.py", "edit", "default", "--out", str(out)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert res.returncode == 2, res
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: --out:"), res.stderr
        assert not (tmp_path / "no-such-folder").exists()


def test_edit_without_a_display_is_one_line_and_exit_2(tmp_path, capsys):
    rc = main.main(["edit", "--out", str(tmp_path / "x.toml"), "--policy", "idle"])  # the dummy driver
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "needs a window" in err[0]


def test_edit_command_end_to_end(monkeypatch, tmp_path, capsys):
    out = tmp_path / "made.toml"

    class Scripted(Editor):
        def run(self, frames=None, script=None):
            events = polygon(self, BOUNDARY) + [CTRL_S, key(pygame.K_ESCAPE)]
            return super().run(frames=5, script={0: events})

    monkeypatch.setattr(edit_cli, "display_problem", lambda: None)
    monkeypatch.setattr(editor_module, "Editor", Scripted)
    rc = main.main(["edit", "--out", str(out), "--policy", "idle", "--size", "320x320"])
    assert rc == 0
    assert f"saved {out}" in capsys.readouterr().out
    s = load(out)
    assert len(s.target) == 5 and s.holes == ()


def test_edit_without_out_is_one_line_and_exit_2(capsys):
    rc = main.main(["edit", "default"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("error: --out: give the file")
