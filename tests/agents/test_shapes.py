"""Random target shapes: valid polygons of the sizes their draws promise."""

import numpy as np
import shapely

from agents.shapes import frame_target, thin_target
from tests.helpers import pinched


def test_narrow_thin_targets_have_passages_a_disk_cannot_pass_and_the_standard_ones_never():
    rng = np.random.default_rng(12)
    standard = [thin_target(rng, 0.1) for _ in range(80)]
    narrow = [thin_target(rng, 0.1, "narrow") for _ in range(80)]
    standard, narrow = [[shapely.Polygon(d[0]) for d in ds if d is not None] for ds in (standard, narrow)]
    assert len(standard) > 45 and len(narrow) > 30 and all(p.is_valid for p in standard + narrow)
    assert not any(pinched(p, 0.1) for p in standard)
    assert 0.2 <= np.mean([pinched(p, 0.1) for p in narrow]) <= 0.8


def test_frames_are_bands_a_few_disks_wide_closed_around_a_hole_or_cut_open():
    rng = np.random.default_rng(17)
    closed = opened = 0
    for _ in range(120):
        r = float(rng.uniform(0.05, 0.15))
        drawn = frame_target(rng, r)
        if drawn is None:
            continue
        ring, holes = drawn
        poly = shapely.Polygon(ring, holes)
        assert poly.is_valid and np.max(np.hypot(*np.array(ring).T)) <= 0.95 + 1e-9
        assert not poly.buffer(-1.05 * r).is_empty  # a disk fits in the band (2.2r and up)
        assert poly.buffer(-0.7 * 5 * r).is_empty  # and none much over half its widest (5r; corners give more)
        assert len(holes) <= 1
        closed, opened = closed + len(holes), opened + (not holes)
    assert closed >= 20 and opened >= 20  # half closed, half cut open
