"""The HUD band, the footer and the help overlay: text never over the field, help columns aligned."""

import numpy as np
import pytest

from sandbox import CoverageEnv, load_scenario
from sandbox.viewer import hud
from sandbox.viewer.app import HELP
from sandbox.viewer.render import Renderer, pygame, surface_to_array
from tests.helpers import ROOT

LONG_TITLE = "Failure drill: 8 UAVs lose two at step 75, then the survivors re-form around the target"


@pytest.fixture(scope="module")
def state():
    env = CoverageEnv(load_scenario(ROOT / "scenarios" / "failure-drill.toml"), reward_path="exact")
    env.reset(seed=0)
    yield env.state_arrays()
    env.close()


def _frame(r, state, step, policy, fps, title, alive=None):
    st = dict(state)
    st["metrics"] = dict(state["metrics"], step=step, alive=alive if alive is not None else state["metrics"]["alive"])
    r.draw(r.surface, st, policy=policy, fps=fps, title=title)
    return surface_to_array(r.surface)


@pytest.mark.parametrize("size", [(480, 480), (640, 640), (800, 800), (800, 480), (480, 900), (1600, 500)])
def test_hud_and_footer_text_never_falls_inside_the_field(state, size):
    r = Renderer((-1, -1, 1, 1), size=size)
    a = _frame(r, state, 150, "lloyd-fine", 59.7, LONG_TITLE)
    b = _frame(r, state, 999_999, "learned", 999.0, "x", alive=0)
    c = _frame(r, state, 150, None, None, None)
    field = r.field_rect
    assert field.top >= r.hud.top and field.bottom <= size[1] - r.hud.bottom
    diff = (a != b).any(axis=2) | (a != c).any(axis=2)
    assert diff.any()  # the text is drawn ...
    rows, cols = np.nonzero(diff)
    inside = (rows >= field.top) & (rows < field.bottom) & (cols >= field.left) & (cols < field.right)
    assert not inside.any(), f"HUD text at {list(zip(rows[inside][:5], cols[inside][:5]))} inside {field}"
    assert ((rows < r.hud.top) | (rows >= size[1] - r.hud.bottom)).all()  # ... in the band and footer only


def test_step_with_three_digits_at_800_wide_stays_in_the_band(state):
    r = Renderer((-1, -1, 1, 1), size=(800, 800))
    text = _frame(r, state, 150, "lloyd-fine", 60.0, "t")
    none = _frame(r, state, 150, None, None, "t")
    rows = np.nonzero((text != none).any(axis=2))[0]
    assert rows.max() < r.hud.top  # every stats row inside the band


def test_a_line_too_long_for_its_row_shrinks_then_drops_items():
    r = Renderer((-1, -1, 1, 1), size=(480, 480))
    parts = ["step 150", "alive 8/8", "1 comp.", "a-policy-name-of-some-length", "60 fps"]
    full = r.font(14).size(hud.GAP.join(parts))[0]
    assert hud.fit_line(r, parts, full, 14).get_width() <= full
    shrunk = hud.fit_line(r, parts, full - 20, 14)
    assert shrunk is not None and shrunk.get_width() <= full - 20
    tiny = hud.fit_line(r, parts, 60, 14)
    assert tiny is not None and tiny.get_width() <= 60
    assert hud.fit_line(r, parts, 3, 14) is None


@pytest.mark.parametrize("size", [(640, 640), (800, 800), (640, 480), (1280, 720)])
def test_help_lists_every_row_inside_the_window_with_aligned_columns(size):
    r = Renderer((-1, -1, 1, 1), size=size)
    r.surface.fill((0, 0, 0))
    placed = hud.draw_help(r, r.surface, HELP, "DDMDAC sandbox")
    assert len(placed) == len(HELP)
    screen = r.surface.get_rect()
    assert all(screen.contains(k) and screen.contains(d) for k, d in placed)
    blocks: dict[int, list] = {}
    for k, d in placed:  # rows of one block share their key column's left edge
        blocks.setdefault(k.x, []).append((k, d))
    assert 1 <= len(blocks) <= 2
    frame = surface_to_array(r.surface).astype(int)
    panel_bg = frame[placed[0][1].y + 1, placed[0][1].x - 4]
    for rows in blocks.values():
        lefts = {d.x for _, d in rows}
        assert len(lefts) == 1
        assert min(lefts) > max(k.right for k, _ in rows)
        firsts = []  # the first lit pixel of each description, in the pixels actually drawn
        for k, d in rows:
            band = frame[d.top : d.bottom, k.right + 1 : d.right]
            lit = (np.abs(band - panel_bg).sum(axis=2) > 60).any(axis=0)
            firsts.append(k.right + 1 + int(np.argmax(lit)))
        assert max(firsts) - min(firsts) <= 2, firsts  # glyph side bearings differ by a pixel or two at most


def test_help_names_every_key_the_app_handles():
    text = " ".join(k for k, _ in HELP)
    for k in ("Space", "Left", "Right", "Home", "End", "Ctrl+S", "L", "E", "PgUp", "[", ";", "Z", "1", "6"):
        assert k in text, k


def test_footer_badges_never_overlap_the_title():
    r = Renderer((-1, -1, 1, 1), size=(480, 480))
    surf = pygame.Surface((480, 480))
    hud.draw_footer(r, surf, LONG_TITLE, "PAUSED  2x  REC 12", (255, 120, 117))
    frame = surface_to_array(surf)
    strip = frame[480 - r.hud.bottom :]
    red = (strip[:, :, 0] > 200) & (strip[:, :, 1] < 160)
    grey = (np.abs(strip.astype(int) - np.array(hud.TEXT_DIM, dtype=int)).sum(axis=2) < 120) & ~red
    assert red.any() and grey.any()
    assert np.nonzero(grey)[1].max() < np.nonzero(red)[1].min()
