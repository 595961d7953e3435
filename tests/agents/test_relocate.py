"""``learned-relocate``: ``learned-fill`` whose polish also jumps one disk out of a local maximum
(agents/relocate.py)."""

import numpy as np
import shapely

from agents.evaluate import coverage_limit
from agents.relocate import RelocatedPolicy, best_jump, target_grid
from tests.agents.test_polish import covered, flown, hex_frame

STRIP = shapely.box(-1.0, -0.1, 1.0, 0.1)


def test_the_grid_covers_the_target_at_its_spacing():
    grid, cell = target_grid(STRIP, 0.1)
    assert np.isclose(cell, 0.02**2) and len(grid) == 100 * 10  # a 2 x 0.2 strip at spacing 0.2 r
    assert shapely.contains_xy(STRIP, grid[:, 0], grid[:, 1]).all()
    coarse, wide = target_grid(STRIP, 0.001)  # a tiny radius: at most MAX_POINTS points
    assert len(coarse) <= 1.02 * 20_000 and np.isclose(len(coarse) * wide, STRIP.area, rtol=0.02)


def test_a_piled_disk_jumps_to_the_uncovered_strip_and_the_gain_is_the_area_it_adds():
    r = 0.1
    pos = np.array([[-0.9, 0.0], [-0.88, 0.0], [-0.75, 0.0], [-0.6, 0.0]])  # two disks piled at the west end
    grid, cell = target_grid(STRIP, r)
    i, dest, gain = best_jump(pos, r, 0.5, grid, cell)
    assert i in (0, 1) and -0.6 < dest[0] <= -0.6 + 0.9 * 0.5  # east of the chain, within reach of its end
    moved = pos.copy()
    moved[i] = dest
    assert np.isclose(gain, covered(moved, r, STRIP) - covered(pos, r, STRIP), atol=0.1 * np.pi * r * r)
    assert gain > 0.5 * np.pi * r * r


def test_a_disk_that_links_the_others_never_jumps():
    r = 0.1
    pos = np.array([[-0.7, 0.0], [-0.45, 0.18], [-0.2, 0.0]])  # the middle one mostly off the strip
    grid, cell = target_grid(STRIP, r)
    assert best_jump(pos, r, 0.6, grid, cell)[0] == 1  # it covers least of its own
    i, _, _ = best_jump(pos, r, 0.35, grid, cell)  # now it is the only link between the other two
    assert i != 1
    assert best_jump(pos[:1], r, 0.35, grid, cell) is None  # a lone UAV has nowhere to jump from
    full = np.array([[x, 0.0] for x in np.arange(-1.0, 1.01, 0.05)])
    assert best_jump(full, r, 0.35, grid, cell) is None  # nothing uncovered


def test_relocate_lifts_the_hexagonal_frames_16_where_fill_leaves_disks_piled():
    s = hex_frame().with_changes(count=16, coverage_radius=0.15)  # the development cell sw-hex-frame-n16-r0.15
    ends = {}
    for name in ("learned-fill", "learned-relocate"):
        env, policy, labels = flown(s, name, 0)
        ends[name] = (env.metrics()["connected_coverage"] / coverage_limit(s, 16), labels, policy)
    assert isinstance(ends["learned-relocate"][2], RelocatedPolicy)
    assert "learned-relocate (moving a UAV)" in ends["learned-relocate"][1]
    assert ends["learned-fill"][0] < 0.88 and ends["learned-relocate"][0] > ends["learned-fill"][0] + 0.04
