"""The gap view (layout v3's last block): where the target lies that no other UAV of the group covers."""

import math

import numpy as np
import shapely

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import (
    BASE_OBS_SIZE,
    GAP_BANDS,
    GAP_SECTORS,
    OBS_SLICES,
    gap_view,
    grid_points,
)
from tests.helpers import view_of_live_swarm

BIG = shapely.box(-2.0, -2.0, 2.0, 2.0)
R = 0.1


def _areas(view: np.ndarray) -> np.ndarray:
    """(n, sectors, bands) gap areas in disk areas, from the squashed a / (1 + a)."""
    v = view.astype(np.float64)
    return (v / (1.0 - v)).reshape(len(v), GAP_SECTORS, len(GAP_BANDS))


def _view(pos, labels, target=BIG, count=40000):
    pts = grid_points(target, count)
    return gap_view(np.asarray(pos, float), np.asarray(labels), pts, R, target.area / len(pts))


def test_a_lone_uav_sees_the_whole_target_around_it_as_gap_band_by_band():
    a = _areas(_view([[0.0013, 0.0007]], [0], count=200000))[0]  # off the grid's diagonals, where ties would fall
    # bands 0-2r, 2-4r, 4-8r hold 4, 12 and 48 disk areas, an eighth in each sector
    for band, total in enumerate((4.0, 12.0, 48.0)):
        assert np.isclose(a[:, band].sum(), total, rtol=0.02), (band, a[:, band])
        assert np.allclose(a[:, band], total / GAP_SECTORS, rtol=0.12), (band, a[:, band])  # grid edges
    assert np.isclose(a.sum(), BIG.area / (math.pi * R * R), rtol=0.01)


def test_what_another_member_covers_is_no_gap_and_other_components_do_not_count():
    same = _areas(_view([[0.0, 0.0], [0.0, 0.0]], [0, 0]))
    apart = _areas(_view([[0.0, 0.0], [0.0, 0.0]], [0, 1]))
    assert np.isclose(same[0, :, 0].sum(), 3.0, rtol=0.03)  # the partner's disk is covered: 4 - 1
    assert np.isclose(apart[0, :, 0].sum(), 4.0, rtol=0.03)  # not reachable: its disk is still a gap
    assert np.allclose(same[0, :, 1:], apart[0, :, 1:], rtol=1e-6)


def test_sectors_point_where_the_target_is():
    east = shapely.box(0.5, -0.05, 0.7, 0.05)  # a strip due east, inside the 4-8r band
    a = _areas(_view([[0.0, 0.0]], [0], target=east, count=5000))[0]
    assert a[0, 2] > 0 and a[7, 2] > 0 and np.isclose(a[0, 2], a[7, 2], rtol=0.05)
    assert a[1:7].sum() == 0 and a[:, [0, 1, 3]].sum() == 0
    north = _areas(_view([[0.0, -0.6]], [0], target=east, count=5000))[0]
    assert north[0:2].sum() > 0.99 * north.sum() and north[1].sum() > 0  # 38-52 degrees from (0, -0.6)


def test_env_observations_follow_layout_v2_with_the_gap_view_of_the_live_swarm():
    env = CoverageEnv(load("paper-exp1-n8"))
    env.reset(seed=3)
    for _ in range(20):
        env.step({a: 1 for a in env.agents})
    env.kill("uav_2")
    want, got = view_of_live_swarm(env, gap_view)
    assert OBS_SLICES["gaps"].start == BASE_OBS_SIZE and got.shape[1] == OBS_SLICES["cell_area"].stop
    assert np.array_equal(got[:, OBS_SLICES["gaps"]], want)
    assert (got[:, OBS_SLICES["gaps"]] > 0).any() and (got[:, OBS_SLICES["gaps"]] < 1).all()


def test_the_fleet_share_is_the_groups_part_of_the_live_swarm():
    env = CoverageEnv(load("holdout-r008-n8-s"))  # comm range 0.25 on a random spawn: several groups
    env.reset(seed=0)
    for step in range(30):
        if step == 10:
            env.kill("uav_5")
        obs = env.observe_all()
        labels = env.graph.labels
        want = (np.bincount(labels)[labels] / len(labels)).astype(np.float32)
        got = np.stack([obs[a] for a in env.agents])[:, OBS_SLICES["fleet_share"]].ravel()
        assert np.array_equal(got, want)
        env.step({a: 3 for a in env.agents})
    assert len(labels) == 7 and 0 < got.min() < got.max() <= 1


def test_the_cover_ratio_states_how_many_times_over_the_live_swarm_could_cover_the_target():
    for backend in ("numpy", "c"):
        env = CoverageEnv(load("paper-exp1-n8"), backend=backend)
        env.reset(seed=0)
        seen = []
        for step in range(3):
            if step == 2:
                env.kill_agents(["uav_0", "uav_1", "uav_2", "uav_3"])
            obs = env.observe_all()
            a = len(env.agents) * np.pi * env.scenario.coverage_radius**2 / env.target_area
            got = np.stack([obs[x] for x in env.agents])[:, OBS_SLICES["cover_ratio"]].ravel()
            assert np.allclose(got, a / (1 + a), atol=1e-6), backend  # the same number for every UAV
            seen.append(float(got[0]))
            env.step({x: 3 for x in env.agents})
        assert np.isclose(seen[0], 0.724 / 1.724, atol=1e-3) and seen[2] < seen[0]  # 8 disks: 72.4%; then 4


def test_a_large_swarm_counts_on_fewer_points_each_worth_more():
    from sandbox.core.observation import GAP_PAIRS

    rng = np.random.default_rng(5)
    pts = grid_points(BIG, 1000)
    n = 2 * GAP_PAIRS // len(pts) + 1  # past the budget: every third point counts, three times
    pos = rng.uniform(-1.9, 1.9, size=(n, 2))
    big = _areas(gap_view(pos, np.arange(n), pts, R, BIG.area / len(pts)))
    thin = _areas(gap_view(pos[:5], np.arange(5), pts[::3], R, 3 * BIG.area / len(pts)))
    assert np.allclose(big[:5], thin, rtol=1e-5)
    assert np.isclose(big[0].sum(), BIG.area / (math.pi * R * R), rtol=0.02)  # still the whole target
