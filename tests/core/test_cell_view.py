"""The cell view (layout v8's last block): each UAV's Voronoi cell on the target among its group."""

import math

import numpy as np
import shapely

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import CELL_REACH, OBS_SIZE, OBS_SLICES, cell_view, grid_points
from tests.helpers import view_of_live_swarm

R = 0.1
CELL = slice(OBS_SLICES["cell_centroid"].start, OBS_SLICES["cell_area"].stop)


def _cells(pos, labels, target, count=20000):
    pts = grid_points(target, count)
    return cell_view(np.asarray(pos, float), np.asarray(labels), pts, R, target.area / len(pts)).astype(np.float64)


def _voronoi(pos, target):
    """Each UAV's Voronoi cell clipped to ``target``, by shapely: the reference the grid approximates."""
    cells = shapely.voronoi_polygons(shapely.multipoints(pos), extend_to=target.buffer(1.0)).geoms
    return [next(c for c in cells if c.contains(shapely.Point(p))).intersection(target) for p in pos]


def test_a_connected_groups_cells_are_its_voronoi_cells_on_the_target():
    target = shapely.Polygon([(-0.5, -0.3), (0.6, -0.4), (0.5, 0.5), (0.0, 0.1), (-0.4, 0.45)])  # concave
    pos = np.array([[-0.3, 0.0], [0.1, -0.2], [0.35, 0.2], [0.2, -0.3]])
    got = _cells(pos, [0, 0, 0, 0], target)
    for row, cell, p in zip(got, _voronoi(pos, target), pos, strict=True):
        a = cell.area / (math.pi * R**2)
        assert np.isclose(row[2], a / (1 + a), atol=0.002)
        want = (np.array(cell.centroid.coords[0]) - p) / R
        assert np.linalg.norm(want) < CELL_REACH and np.allclose(row[0:2], want, atol=0.05)
    assert np.isclose(sum(v / (1 - v) for v in got[:, 2]) * math.pi * R**2, target.area, rtol=1e-5)  # cells tile it


def test_other_groups_do_not_split_a_cell_and_far_centroids_are_shortened():
    target = shapely.box(-0.5, -0.5, 0.5, 0.5)
    pos = [[-0.45, 0.0], [-0.4, 0.05], [0.45, 0.0]]
    apart = _cells(pos, [0, 0, 1], target)
    together = _cells(pos, [0, 0, 0], target)
    whole = target.area / (math.pi * R**2)
    assert np.isclose(apart[2, 2], whole / (1 + whole))  # alone in its group: the whole target is its cell
    assert apart[0, 2] < apart[2, 2] and together[2, 2] < apart[2, 2]
    assert np.isclose(np.linalg.norm(apart[2, 0:2]), CELL_REACH, rtol=1e-6)  # 4.5 radii off: shortened
    assert apart[2, 0] < 0 and abs(apart[2, 1]) < 0.1  # towards the target's centre, to the west
    for rows in (apart[0:2], together):  # each group's cells tile the target
        assert np.isclose(sum(v / (1 - v) for v in rows[:, 2]), whole, rtol=1e-5)


def test_an_empty_swarm_or_target_gives_empty_rows():
    assert cell_view(np.zeros((0, 2)), np.zeros(0, int), np.zeros((5, 2)), R, 0.1).shape == (0, 3)
    assert not cell_view(np.zeros((2, 2)), np.zeros(2, int), np.zeros((0, 2)), R, 0.1).any()


def test_env_observations_end_with_the_cell_view_of_the_live_swarm_on_both_backends():
    for backend in ("numpy", "c"):
        env = CoverageEnv(load("holdout-r008-n8-s"), backend=backend)  # several groups on a random spawn
        env.reset(seed=2)
        for _ in range(3):
            env.step({a: 2 for a in env.agents})
        env.kill("uav_1")
        want, got = view_of_live_swarm(env, cell_view)
        assert CELL.stop == OBS_SIZE == got.shape[1] and OBS_SLICES["cover_ratio"].stop == CELL.start
        assert np.allclose(got[:, CELL], want, atol=1e-6), backend
        assert env.graph.count > 1 and (want[:, 2] > 0).all() and len(want) == 7
