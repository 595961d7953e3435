"""The renderer: frame size, colours of target/background, shading, wrecks, components."""

import numpy as np
import pygame
import pytest

from sandbox import CoverageEnv, load_scenario
from sandbox.core.world import STAY
from sandbox.viewer import render as R
from sandbox.viewer import theme as T
from tests.helpers import ROOT

DEFAULT = ROOT / "scenarios" / "default.toml"
LAKE = ROOT / "scenarios" / "freeform-ring-lake.toml"
FAR = [[-0.9 + 0.05 * i, 0.9] for i in range(8)]  # all UAVs parked along the top edge


def _env(path=DEFAULT, positions=FAR, render_mode="rgb_array"):
    env = CoverageEnv(load_scenario(path), render_mode=render_mode, reward_path="exact")
    env.reset(seed=0, options={"positions": positions})
    return env


def _px(env, p):
    x, y = env._renderer.to_screen(np.array(p))
    return int(round(y)), int(round(x))


def test_rgb_array_frame_shape_and_dtype():
    env = _env()
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (480, 480, 3) and frame.dtype == np.uint8
    env.close()


def test_target_colour_inside_background_outside_and_hole():
    env = _env(LAKE)
    frame = env.render()
    inside = frame[_px(env, (0.0, -0.4))]  # in the ring, far from any UAV
    outside = frame[_px(env, (0.8, -0.8))]  # world, outside the target
    hole = frame[_px(env, (0.0, 0.0))]  # the lake
    border = frame[2, 2]  # the HUD band
    assert tuple(inside) == T.TARGET
    assert tuple(outside) in (T.WORLD, T.GRID)
    assert tuple(hole) == T.HOLE
    assert len({tuple(inside), tuple(outside), tuple(hole)}) == 3
    assert tuple(border) == T.HUD_BG
    env.close()


def _shaded(frame):
    """Pixels painted with one of the coverage shades."""
    shades = np.array(T.SHADES, dtype=np.int16)
    f = frame.astype(np.int16)
    return (np.abs(f[:, :, None, :] - shades[None, None]).sum(axis=3) == 0).any(axis=2).sum()


def _covered_share(env, frame):
    """Share of the target's interior pixels not showing the bare target colour."""
    r = env._renderer
    inside = np.zeros(frame.shape[:2], dtype=bool)
    rect = r._mask_rect
    inside[rect.y : rect.bottom, rect.x : rect.right] = pygame.surfarray.array_alpha(r._mask).T > 0
    core = inside.copy()  # erode by 2 px: the outline is drawn over the boundary
    for dy, dx in ((-2, 0), (2, 0), (0, -2), (0, 2)):
        core &= np.roll(inside, (dy, dx), axis=(0, 1))
    bare = (frame == np.array(T.TARGET, dtype=np.uint8)).all(axis=2)
    return 1.0 - (bare & core).sum() / core.sum()


def test_shaded_area_grows_when_a_uav_enters_the_target_and_matches_coverage():
    env = _env()
    before = _shaded(env.render())
    assert before == 0
    env.move_agent("uav_0", (-0.3, 0.0))
    after = _shaded(env.render())
    assert after > 1000
    env.move_agent("uav_1", (0.3, 0.0))
    frame = env.render()
    both = _shaded(frame)
    assert both > 1.8 * after
    # the covered share of the target's pixels is the total coverage
    assert _covered_share(env, frame) == pytest.approx(env.metrics()["total_coverage"], abs=0.015)
    env.close()


def test_components_get_distinct_colours_largest_first():
    pos = [[-0.4, 0.0], [-0.3, 0.0], [-0.2, 0.0], [0.6, 0.6]] + [[-0.9 + 0.05 * i, -0.9] for i in range(4)]
    pos[4:] = [[-0.9, -0.9], [-0.85, -0.9], [-0.8, -0.9], [-0.75, -0.9]]
    env = _env(positions=pos)
    frame = env.render()
    assert env.metrics()["components"] == 3
    big = tuple(frame[_px(env, pos[0])])
    lone = tuple(frame[_px(env, pos[3])])
    assert big != lone
    # the two 4-/3-UAV groups: the largest (4 UAVs, bottom-left) is drawn in the first palette colour
    assert tuple(frame[_px(env, pos[4])]) == T.PALETTE[0]
    assert big in T.PALETTE and lone in T.PALETTE
    env.close()


def test_killed_uav_leaves_a_wreck_marker():
    env = _env(positions=[[0.0, 0.6]] + FAR[1:])
    env.render()
    y, x = _px(env, (0.0, 0.6))
    alive = env.render()[y - 6 : y + 7, x - 6 : x + 7].reshape(-1, 3)
    env.kill("uav_0")
    env.step({a: STAY for a in env.agents})
    wreck = env.render()[y - 6 : y + 7, x - 6 : x + 7].reshape(-1, 3)
    red = lambda px: ((px[:, 0] > 180) & (px[:, 1] < 130) & (px[:, 2] < 130)).sum()  # noqa: E731
    assert red(wreck) > 10 and red(wreck) > red(alive)
    env.close()


def test_fixed_camera_and_resize():
    r = R.Renderer((-1, -1, 1, 1), size=(400, 300))
    p = np.array([0.25, -0.5])
    assert np.allclose(r.to_world(r.to_screen(p)), p)
    s1 = r.scale
    r.resize((800, 600))
    assert 2 * s1 <= r.scale <= 2.3 * s1  # the HUD and footer are text: the field gets the rest
    assert r.surface.get_size() == (800, 600)
    # any surface of the renderer's size can be drawn on, and the camera never moves
    env = _env()
    state = env.state_arrays()
    surf = pygame.Surface((800, 600))
    corner = r.to_screen(np.array([-1.0, -1.0]))
    r.draw(surf, state, policy="idle", fps=60.0)
    assert np.allclose(r.to_screen(np.array([-1.0, -1.0])), corner)
    env.close()


def test_human_mode_shows_a_window_and_never_starts_the_mixer():
    env = _env(render_mode="human")
    env.step({a: STAY for a in env.agents})  # human mode renders on every step
    assert pygame.display.get_surface() is not None
    assert pygame.display.get_surface().get_size() == (480, 480)
    env.close()
    assert pygame.mixer.get_init() is None
