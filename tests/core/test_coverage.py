"""The paper's reward (Eqs. 2-9) against hand-computed cases, on both paths.

Every hand-computed case runs on the exact shapely path
(:class:`sandbox.core.coverage.ExactCoverage`) and on the fast raster path
(:class:`sandbox.core.raster.RasterCoverage`); the exact path is held to its polygonal
circle error (< 0.2%), the fast path to 0.5 percentage points of the target.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
import shapely
import shapely.affinity

from sandbox import load_scenario
from sandbox.core import coverage, graph, raster, reward
from tests.helpers import SCENARIOS

R = 0.12  # the paper's coverage radius
BODY = 0.03
DISK = math.pi * R * R
# A 1 x 0.5 target (the paper's exp. 1), area 0.5.
TARGET = shapely.box(-0.5, -0.25, 0.5, 0.25)
T_AREA = 0.5
PATHS = ("exact", "fast")


def make_coverage(path: str, target: shapely.Geometry = TARGET, radius: float = R):
    """The coverage helper of one reward path."""
    if path == "exact":
        return coverage.ExactCoverage(target, radius)
    return raster.RasterCoverage(target, radius)


def own_areas(cov, pos) -> np.ndarray:
    """Each disk's own ``mu(T & c(A_i))``."""
    pos = np.asarray(pos, dtype=float)
    return cov.areas(pos, np.zeros(len(pos), dtype=np.int64), 1)[1]


def total_area(cov, pos) -> float:
    """``mu(T & union of all disks)``."""
    pos = np.asarray(pos, dtype=float)
    return cov.areas(pos, np.zeros(len(pos), dtype=np.int64), 1)[2]


def component_areas(cov, pos, labels, count) -> np.ndarray:
    return cov.areas(np.asarray(pos, dtype=float), labels, count)[0]


def tolerance(path: str, area: float, target_area: float = T_AREA) -> float:
    """Allowed absolute area error: 0.2% relative (exact), 0.5 pp of mu(T) (fast)."""
    return 0.002 * area if path == "exact" else 0.005 * target_area


def rewards(path: str, pos, comm_range: float = 0.5, body: float = BODY, discount: float = 0.99) -> np.ndarray:
    """Eq. 9 for every agent: graph, reachable sets, union area, penalty."""
    pos = np.asarray(pos, dtype=float)
    cov = make_coverage(path)
    g = graph.comm_graph(pos, comm_range)
    areas = component_areas(cov, pos, g.labels, g.count)
    pen = reward.collision_penalty(len(pos), graph.collision_pairs(pos, body), g.labels, discount)
    return reward.coverage_reward(pen, areas[g.labels], cov.area)


def lens_area(r: float, d: float) -> float:
    """Area of the intersection of two radius-r disks whose centres are d apart."""
    return 2 * r * r * math.acos(d / (2 * r)) - 0.5 * d * math.sqrt(4 * r * r - d * d)


# -- hand-computed cases ------------------------------------------------------


@pytest.mark.parametrize("path", PATHS)
def test_two_disjoint_disks_inside_the_target(path):
    pos = [[-0.2, 0.0], [0.2, 0.0]]  # 0.4 apart: connected, disks disjoint
    want = 2 * DISK
    cov = make_coverage(path)
    g = graph.comm_graph(np.array(pos), 0.5)
    assert g.count == 1
    area = component_areas(cov, np.array(pos), g.labels, g.count)[0]
    assert area == pytest.approx(want, abs=tolerance(path, want))
    assert total_area(cov, np.array(pos)) == pytest.approx(want, abs=tolerance(path, want))
    np.testing.assert_allclose(rewards(path, pos), 100 * want / T_AREA, atol=100 * tolerance(path, want) / T_AREA)


@pytest.mark.parametrize("path", PATHS)
@pytest.mark.parametrize("d", [0.06, 0.12, 0.2])
def test_two_connected_overlapping_disks_use_the_lens_formula(path, d):
    pos = np.array([[0.0, 0.0], [d, 0.0]])
    want = 2 * DISK - lens_area(R, d)
    cov = make_coverage(path)
    g = graph.comm_graph(pos, 0.5)
    assert g.count == 1
    assert component_areas(cov, pos, g.labels, 1)[0] == pytest.approx(want, abs=tolerance(path, want))
    # d >= 2 * body radius: no collision, so both get the full union
    np.testing.assert_allclose(rewards(path, pos), 100 * want / T_AREA, atol=100 * tolerance(path, want) / T_AREA)


@pytest.mark.parametrize("path", PATHS)
def test_agent_cut_off_from_the_others_gets_only_its_own_coverage(path):
    # Two overlapping disks on the left (connected), a third one 0.4 away: out of a 0.3 comm range.
    pos = np.array([[-0.3, 0.0], [-0.2, 0.0], [0.2, 0.0]])
    g = graph.comm_graph(pos, 0.3)
    assert g.count == 2
    assert list(g.labels) == [0, 0, 1]
    pair = 2 * DISK - lens_area(R, 0.1)
    r = rewards(path, pos, comm_range=0.3)
    assert r[2] == pytest.approx(100 * DISK / T_AREA, abs=100 * tolerance(path, DISK) / T_AREA)
    assert r[0] == pytest.approx(100 * pair / T_AREA, abs=100 * tolerance(path, pair) / T_AREA)
    assert r[0] == r[1]
    # once connected (comm range 0.5), everyone shares the union of all three
    r = rewards(path, pos, comm_range=0.5)
    all3 = pair + DISK
    np.testing.assert_allclose(r, 100 * all3 / T_AREA, atol=100 * tolerance(path, all3) / T_AREA)


@pytest.mark.parametrize("path", PATHS)
def test_colliding_pair_loses_one_percent_per_collision(path):
    # Bodies of radius 0.03 centres 0.05 apart: 0.03 + 0.03 > 0.05, a collision (Eq. 8).
    pos = np.array([[0.0, 0.0], [0.05, 0.0], [-0.3, 0.0]])
    pairs = graph.collision_pairs(pos, BODY)
    assert pairs.tolist() == [[0, 1]]
    g = graph.comm_graph(pos, 0.5)
    union = component_areas(make_coverage(path), pos, g.labels, g.count)[0]
    base = 100 * union / T_AREA
    r = rewards(path, pos)
    assert r[0] == pytest.approx(0.99 * base, rel=1e-12)
    assert r[1] == pytest.approx(0.99 * base, rel=1e-12)
    assert r[2] == pytest.approx(base, rel=1e-12)  # reaches the pair but collides with nobody
    want = 3 * DISK - lens_area(R, 0.05)
    assert union == pytest.approx(want, abs=tolerance(path, want))


def test_collision_penalty_counts_each_collision_and_ignores_other_components():
    # Three bodies pairwise touching: each is in two collisions, 0.99 ** 2.
    pos = np.array([[0.0, 0.0], [0.04, 0.0], [0.02, 0.03]])
    pairs = graph.collision_pairs(pos, BODY)
    assert sorted(map(tuple, pairs.tolist())) == [(0, 1), (0, 2), (1, 2)]
    pen = reward.collision_penalty(3, pairs, np.zeros(3, dtype=np.int64), 0.99)
    np.testing.assert_allclose(pen, [0.99**2] * 3, rtol=1e-15)
    # the same pairs in different components do not count (Eq. 7 ranges over G_i^C)
    pen = reward.collision_penalty(3, pairs, np.array([0, 1, 1]), 0.99)
    np.testing.assert_allclose(pen, [1.0, 0.99, 0.99], rtol=1e-15)
    # touching exactly (f_i + f_j == d_ij) is not a collision
    assert len(graph.collision_pairs(np.array([[0.0, 0.0], [0.0625, 0.0]]), 0.03125)) == 0
    # per-agent radii
    assert graph.collision_pairs(np.array([[0.0, 0.0], [0.1, 0.0]]), np.array([0.06, 0.05])).tolist() == [[0, 1]]
    assert reward.coverage_reward(np.array([0.5]), np.array([0.25]), 0.5).tolist() == [25.0]


@pytest.mark.parametrize("path", PATHS)
def test_disk_half_outside_the_target(path):
    pos = np.array([[0.5, 0.0]])  # centred on the right edge
    cov = make_coverage(path)
    want = DISK / 2
    assert own_areas(cov, pos)[0] == pytest.approx(want, abs=tolerance(path, want))
    assert component_areas(cov, pos, np.zeros(1, dtype=np.int64), 1)[0] == pytest.approx(
        want, abs=tolerance(path, want)
    )
    assert rewards(path, pos)[0] == pytest.approx(100 * want / T_AREA, abs=100 * tolerance(path, want) / T_AREA)
    # a quarter at a corner, nothing far outside
    assert own_areas(cov, np.array([[0.5, 0.25]]))[0] == pytest.approx(DISK / 4, abs=tolerance(path, DISK / 4))
    assert own_areas(cov, np.array([[0.9, 0.9]]))[0] == 0.0
    assert total_area(cov, np.zeros((0, 2))) == 0.0


@pytest.mark.parametrize("path", PATHS)
def test_empty_swarm_and_target_with_a_hole(path):
    ring = shapely.Polygon(
        [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)], [[(-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2)]]
    )
    cov = make_coverage(path, ring)
    assert cov.area == pytest.approx(1.0 - 0.16)
    assert own_areas(cov, np.array([[0.0, 0.0]]))[0] == pytest.approx(0.0, abs=tolerance(path, 0.0, cov.area))
    # a disk centred on the hole's edge: half of it over land
    assert own_areas(cov, np.array([[0.2, 0.0]]))[0] == pytest.approx(DISK / 2, abs=tolerance(path, DISK / 2, cov.area))
    assert component_areas(cov, np.zeros((0, 2)), np.zeros(0, dtype=np.int64), 0).shape == (0,)


# -- accuracy ---------------------------------------------------------------------


def test_exact_path_circle_error_below_0_2_percent():
    err = coverage.circle_area_error()
    assert 0 < err < 0.002
    cov = coverage.ExactCoverage(TARGET, R)
    area = own_areas(cov, np.array([[0.0, 0.0]]))[0]
    assert abs(area - DISK) / DISK < 0.002
    assert area == pytest.approx(DISK * (1 - err), rel=1e-9)


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_fast_path_agrees_with_exact_within_half_a_point(path):
    s = load_scenario(path)
    target = s.target_polygon()
    exact = coverage.ExactCoverage(target, s.coverage_radius)
    fast = raster.RasterCoverage(target, s.coverage_radius)
    assert fast.area == pytest.approx(exact.area, rel=1e-12)
    rng = np.random.default_rng(zlib.crc32(path.stem.encode()))
    minx, miny, maxx, maxy = target.bounds
    r = s.coverage_radius
    worst = 0.0
    for k in range(25):
        n = int(rng.integers(1, 2 * s.count + 1))
        pos = rng.uniform([minx - r, miny - r], [maxx + r, maxy + r], size=(n, 2))
        if k % 5 == 0:  # clustered: lots of overlap
            pos = pos[:1] + rng.normal(scale=r, size=(n, 2))
        g = graph.comm_graph(pos, s.comm_range)
        ea = component_areas(exact, pos, g.labels, g.count)
        fa = component_areas(fast, pos, g.labels, g.count)
        diffs = [
            np.abs(ea - fa).max(),
            np.abs(own_areas(exact, pos) - own_areas(fast, pos)).max(),
            abs(total_area(exact, pos) - total_area(fast, pos)),
        ]
        worst = max(worst, max(diffs) / exact.area)
    assert worst < 0.005, f"fast path off by {100 * worst:.3f} percentage points"


# -- connectivity: union-find against a brute-force DFS ------------------------------


def dfs_labels(n: int, edges: np.ndarray) -> np.ndarray:
    """Algorithm 1 literally: one DFS per unvisited agent, labels in order of the lowest index."""
    adj: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges.tolist():
        adj[a].append(b)
        adj[b].append(a)
    labels = np.full(n, -1, dtype=np.int64)
    k = 0
    for start in range(n):
        if labels[start] >= 0:
            continue
        stack = [start]
        labels[start] = k
        while stack:
            v = stack.pop()
            for w in adj[v]:
                if labels[w] < 0:
                    labels[w] = k
                    stack.append(w)
        k += 1
    return labels


def brute_edges(pos: np.ndarray, comm_range: float) -> np.ndarray:
    """Eq. 2 by checking every pair."""
    d = np.sqrt(((pos[:, None, :] - pos[None, :, :]) ** 2).sum(-1))
    i, j = np.nonzero(np.triu(d <= comm_range, 1))
    return np.stack([i, j], axis=1)


@pytest.mark.parametrize("n", [1, 2, 3, 10, 60, 300, 1000])
def test_components_match_dfs_on_random_graphs(n):
    rng = np.random.default_rng(n)
    for density in (0.0, 0.5, 1.0, 2.0, 5.0):  # mean degree
        m = int(density * n / 2)
        edges = rng.integers(0, n, size=(m, 2)) if n > 1 else np.zeros((0, 2), dtype=np.int64)
        edges = edges[edges[:, 0] != edges[:, 1]]
        edges = np.sort(edges, axis=1)
        labels, count = graph.components(n, edges)
        want = dfs_labels(n, edges)
        np.testing.assert_array_equal(labels, want)
        assert count == want.max() + 1


@pytest.mark.parametrize("n", [8, graph.DENSE_LIMIT, graph.DENSE_LIMIT + 1, 1000])
def test_comm_graph_matches_brute_force_on_both_sides_of_dense_limit(n):
    rng = np.random.default_rng(1000 + n)
    side = math.sqrt(n / 8) * 2.0  # the default scenario's density
    pos = rng.uniform(-side / 2, side / 2, size=(n, 2))
    for comm in (0.2, 0.5, 1.0):
        g = graph.comm_graph(pos, comm)
        want = brute_edges(pos, comm)
        got = g.edges[np.lexsort((g.edges[:, 1], g.edges[:, 0]))]
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(g.labels, dfs_labels(n, want))
        assert g.count == len(np.unique(g.labels))
    pairs = graph.collision_pairs(pos, 0.05)
    want = brute_edges(pos, 0.1 - 1e-12)  # strict: f_i + f_j > d_ij
    got = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs
    np.testing.assert_array_equal(got.reshape(-1, 2), want.reshape(-1, 2))


def test_largest_component_prefers_more_agents_then_more_area():
    labels = np.array([0, 0, 1, 1, 2])
    assert graph.largest_component(labels, 3) == 0
    assert graph.largest_component(labels, 3, np.array([0.1, 0.3, 0.9])) == 1
    assert graph.largest_component(np.zeros(0, dtype=np.int64), 0) == -1


def cell_mask_areas(cov, pos, labels, count):
    """Raster areas the slow, literal way: a boolean mask of the cells whose centres lie within r."""
    ny, nx = cov.weights.shape
    xs = cov.origin[0] + (np.arange(nx) + 0.5) * cov.h
    ys = cov.origin[1] + (np.arange(ny) + 0.5) * cov.h
    gx, gy = np.meshgrid(xs, ys)
    masks = [(gx - x) ** 2 + (gy - y) ** 2 <= cov.radius**2 for x, y in pos]
    own = np.array([cov.weights[m].sum() for m in masks])
    comp = np.array(
        [cov.weights[np.any([m for m, k in zip(masks, labels) if k == c], axis=0)].sum() for c in range(count)]
    )
    return comp, own, cov.weights[np.any(masks, axis=0)].sum()


@pytest.mark.parametrize("path", SCENARIOS[:6], ids=[p.stem for p in SCENARIOS[:6]])
def test_raster_row_runs_cover_exactly_the_cells_within_the_radius(path):
    """The prefix-sum runs of RasterCoverage.areas against a literal per-cell mask: a wrong run end
    is off by a whole cell (about 1e-4 of a disk), far above rounding."""
    s = load_scenario(path)
    target = s.target_polygon()
    cov = raster.RasterCoverage(target, s.coverage_radius)
    rng = np.random.default_rng(zlib.crc32(path.stem.encode()) + 7)
    minx, miny, maxx, maxy = target.bounds
    r = s.coverage_radius
    for k in range(8):
        n = int(rng.integers(1, 2 * s.count + 1))
        pos = rng.uniform([minx - 2 * r, miny - 2 * r], [maxx + 2 * r, maxy + 2 * r], size=(n, 2))
        if k % 4 == 0:  # clustered: lots of overlap
            pos = pos[:1] + rng.normal(scale=r, size=(n, 2))
        if k % 4 == 1:  # on the cell grid's centres and edges
            pos = np.round(pos / (cov.h / 2)) * (cov.h / 2)
        g = graph.comm_graph(pos, s.comm_range * rng.uniform(0.2, 1.5))
        want = cell_mask_areas(cov, pos, g.labels, g.count)
        comp, own, tot = cov.areas(pos, g.labels, g.count)
        np.testing.assert_allclose(comp, want[0], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(own, want[1], rtol=1e-12, atol=1e-15)
        assert tot == pytest.approx(want[2], rel=1e-12, abs=1e-15)


def test_raster_ignores_non_finite_and_far_positions():
    cov = raster.RasterCoverage(TARGET, R)
    pos = np.array([[np.nan, 0.0], [np.inf, 0.0], [0.0, -np.inf], [1e300, 1e300], [0.0, 0.0]])
    comp, own, tot = cov.areas(pos, np.zeros(5, dtype=np.int64), 1)
    assert own[:4].tolist() == [0.0] * 4
    assert own[4] == pytest.approx(DISK, rel=0.01)
    assert tot == pytest.approx(own[4], rel=1e-12) and comp[0] == pytest.approx(own[4], rel=1e-12)


def test_exact_rectangle_clip_equals_intersection():
    """The exact path clips to an axis-aligned rectangular target instead of intersecting: same areas."""
    rects = 0
    for path in SCENARIOS:
        s = load_scenario(path)
        target = s.target_polygon()
        fast, plain = (
            coverage.ExactCoverage(target, s.coverage_radius),
            coverage.ExactCoverage(target, s.coverage_radius, rect_clip=False),
        )
        assert plain.rect is None
        assert (fast.rect is not None) == target.equals(shapely.box(*target.bounds))
        if fast.rect is None:
            continue
        rects += 1
        rng = np.random.default_rng(zlib.crc32(path.stem.encode()))
        minx, miny, maxx, maxy = target.bounds
        r = s.coverage_radius
        for k in range(20):
            n = int(rng.integers(1, 2 * s.count + 1))
            pos = rng.uniform([minx - 2 * r, miny - 2 * r], [maxx + 2 * r, maxy + 2 * r], size=(n, 2))
            if k % 4 == 0:  # clustered: unions, some across the target's edge
                pos = pos[:1] + rng.normal(scale=r, size=(n, 2))
            g = graph.comm_graph(pos, s.comm_range)
            got, want = fast.areas(pos, g.labels, g.count), plain.areas(pos, g.labels, g.count)
            np.testing.assert_allclose(got[0], want[0], rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(got[1], want[1], rtol=1e-12, atol=1e-15)
            assert got[2] == pytest.approx(want[2], rel=1e-12, abs=1e-15)
    assert rects >= 3  # the paper's targets are rectangles
    tilted = shapely.affinity.rotate(TARGET, 30)
    assert coverage.ExactCoverage(tilted, R).rect is None


def test_exact_ignores_non_finite_and_far_positions():
    cov = coverage.ExactCoverage(TARGET, R)
    pos = np.array([[np.nan, 0.0], [np.inf, 0.0], [0.0, -np.inf], [1e300, 1e300], [0.62, 0.0], [0.0, 0.0]])
    comp, own, tot = cov.areas(pos, np.zeros(6, dtype=np.int64), 1)
    assert own[:5].tolist() == [0.0] * 5  # the disk at x = 0.62 lies 0.12 from the target: touching, no area
    assert own[5] == pytest.approx(DISK, rel=0.002)
    assert tot == comp[0] == own[5]
    empty = cov.areas(np.zeros(0), np.zeros(0, dtype=np.int64), 0)
    assert empty[0].shape == (0,) and empty[1].shape == (0,) and empty[2] == 0.0


def test_close_pairs_hands_out_its_own_arrays():
    pos = np.random.default_rng(4).uniform(-1, 1, (12, 2))
    first = graph.close_pairs(pos, np.inf)
    first[0][:] = 0
    first[1][:] = 0
    again = graph.close_pairs(pos, np.inf)
    np.testing.assert_array_equal(again[0], np.triu_indices(12, 1)[0])
    np.testing.assert_array_equal(again[1], np.triu_indices(12, 1)[1])
