"""The open view (layout v6's last block): the target within 2r that no UAV of the group covers."""

import math

import numpy as np
import shapely

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import GAP_BANDS, GAP_SECTORS, OBS_SIZE, OBS_SLICES, OPEN_UNIT, gap_view, grid_points
from sandbox.core.observation import open_view as view
from tests.helpers import view_of_live_swarm

BIG = shapely.box(-2.0, -2.0, 2.0, 2.0)
R = 0.1


def _disks(v: np.ndarray) -> np.ndarray:
    """(n, 8) open areas in disk areas, from the squashed a / (1 + a) in OPEN_UNITs."""
    v = v.astype(np.float64)
    return v / (1.0 - v) * OPEN_UNIT


def _open(pos, labels, target=BIG, count=90000):  # two UAVs on every point: under GAP_PAIRS
    pts = grid_points(target, count)
    return _disks(view(np.asarray(pos, float), np.asarray(labels), pts, R, target.area / len(pts)))


def test_a_lone_uav_sees_the_ring_between_r_and_2r_open_an_eighth_in_each_sector():
    a = _open([[0.0013, 0.0007]], [0], count=200000)[0]  # off the grid's diagonals, where ties would fall
    assert np.isclose(a.sum(), 3.0, rtol=0.01)  # pi (2r)^2 - pi r^2: its own disk is covered
    assert np.allclose(a, 3.0 / GAP_SECTORS, rtol=0.1)  # a ring 11 grid steps wide: its edges in each sector


def test_ground_only_i_covers_is_a_gap_but_not_open():
    pts = grid_points(BIG, 200000)
    pos, labels = np.array([[0.0013, 0.0007]]), np.array([0])
    gap = gap_view(pos, labels, pts, R, BIG.area / len(pts)).astype(np.float64)
    band0 = (gap / (1 - gap)).reshape(GAP_SECTORS, len(GAP_BANDS))[:, 0].sum()
    opened = _disks(view(pos, labels, pts, R, BIG.area / len(pts)))[0].sum()
    assert np.isclose(band0, 4.0, rtol=0.01) and np.isclose(opened, 3.0, rtol=0.01)  # the disk itself: 1


def test_a_members_disk_closes_ground_and_another_components_does_not():
    same = _open([[0.0, 0.0], [0.15, 0.0]], [0, 0])
    apart = _open([[0.0, 0.0], [0.15, 0.0]], [0, 1])
    assert np.allclose(apart[0], _open([[0.0, 0.0]], [0])[0], rtol=1e-6)  # not reachable: its disk is still open
    assert same[0, 0] + same[0, 7] < 0.5 * (apart[0, 0] + apart[0, 7])  # east, where the partner flies
    assert np.allclose(same[0, 2:6], apart[0, 2:6], rtol=1e-6)  # west of the y axis the partner covers nothing


def test_a_bare_tip_beside_a_covering_uav_shows_in_its_sector():
    """The star's tips: the UAV covers ground of its own, and a small piece of the target just beyond its
    disk, due east, is what no one covers. The gap view's first band mixes the two; the open view
    shows the tip alone, in the sectors it lies in."""
    body = shapely.Point(0.0, 0.0).buffer(0.09, quad_segs=32)
    tip = shapely.box(0.08, -0.02, 0.16, 0.02)
    target = shapely.union(body, tip)
    pts = grid_points(target, 4000)
    unit = target.area / len(pts)
    a = _disks(view(np.array([[0.0, 0.0]]), np.array([0]), pts, R, unit))[0]
    bare = shapely.difference(tip, shapely.Point(0.0, 0.0).buffer(R, quad_segs=64)).area / (math.pi * R * R)
    assert np.isclose(a[0] + a[7], bare, rtol=0.15) and a[1:7].sum() == 0
    g = gap_view(np.array([[0.0, 0.0]]), np.array([0]), pts, R, unit).astype(np.float64)
    band0 = (g / (1 - g)).reshape(GAP_SECTORS, len(GAP_BANDS))[:, 0]
    assert band0[2:6].min() > bare  # ground only i covers, a gap in every sector; open in none
    assert band0[0] + band0[7] > 2 * (a[0] + a[7])  # in the tip's sectors, the tip is under half of the gap


def test_env_observations_hold_the_open_view_of_the_live_swarm_before_the_cover_ratio():
    env = CoverageEnv(load("holdout-r008-n8-s"))  # comm range 0.25 on a random spawn: several groups
    env.reset(seed=2)
    for _ in range(3):
        env.step({a: 2 for a in env.agents})
    env.kill("uav_1")
    want, got = view_of_live_swarm(env, view)
    assert OBS_SLICES["open_near"].stop == OBS_SLICES["cover_ratio"].start == OBS_SIZE - 4 == got.shape[1] - 4
    assert np.array_equal(got[:, OBS_SLICES["open_near"]], want)
    assert (want > 0).any() and (want < 1).all() and env.graph.count > 1
