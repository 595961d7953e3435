"""Training rewards (agents/rewards.py): ``meet-gap``'s pull toward the holes of a swarm that could fill its target,
``meet-fill``'s shrunk disks and ``meet-centroid``'s pull toward each UAV's Voronoi centroid."""

import numpy as np

from agents.rewards import centroid_potential, difference_rewards, fill_radius, gap_potential, target_points
from agents.rollout import Episode, thrust_to_weights
from sandbox import CoverageEnv, load_scenario
from tests.helpers import ROOT

POINTS = np.array([[x, y] for x in np.linspace(0, 1, 11) for y in np.linspace(0, 0.2, 3)])  # a 1 x 0.2 strip


def test_gap_potential_pulls_only_redundant_uavs_toward_the_nearest_hole():
    pos = np.array([[0.1, 0.1], [0.12, 0.1], [0.5, 0.1]])  # 0 and 1 overlap; 2 alone covers the middle
    phi = gap_potential(pos, POINTS, 0.25, pull=10.0)
    # 0 and 1 share everything they cover: neither covers a point alone; the nearest hole is x = 0.8
    assert phi[2] == 0.0
    hole = POINTS[np.all(((POINTS[None] - pos[:, None]) ** 2).sum(-1) > 0.25**2, axis=0)]
    assert np.allclose(phi[:2], -10.0 * np.sqrt(((hole[None] - pos[:2, None]) ** 2).sum(-1)).min(1))
    assert phi[1] > phi[0]  # 1 is nearer the hole
    full = np.array([[0.1, 0.1], [0.5, 0.1], [0.9, 0.1], [0.5, 0.12]])
    assert (gap_potential(full, POINTS, 0.25) == 0).all()  # no hole: no pull at all


def test_meet_gap_pays_a_redundant_uav_for_closing_on_a_hole():
    """8 UAVs of r 0.3 could cover paper-exp1-n8's target (limit 1): flying a redundant one toward the
    nearest hole pays more under meet-gap than under meet, and nothing changes for a swarm that cannot."""
    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml")

    def first_reward(reward, radius, sign=1.0):
        spawn = tuple((0.02 * k - 0.08, 0.0) for k in range(8))  # huddled in a row: 1-6 cover nothing alone
        env = CoverageEnv(base.with_changes(spawn=spawn, coverage_radius=radius))
        ep = Episode(env, np.random.default_rng(0), 8, 0.0, reward)
        ep.observe()
        pos = env.world.state()[0]
        out = ep.points[np.all(((ep.points[None] - pos[:, None]) ** 2).sum(-1) > radius**2, axis=0)]
        thrust = np.zeros((8, 2))
        if len(out):
            way = out[np.argmin(((out - pos[3]) ** 2).sum(-1))] - pos[3]
            thrust[3] = sign * way / np.abs(way).sum()  # UAV 3 heads for the hole nearest it (or away)
        return ep.step(thrust_to_weights(thrust))[0]

    meet, gap = first_reward("meet", 0.3), first_reward("meet-gap", 0.3)
    assert gap[3] > meet[3]
    assert gap[3] > first_reward("meet-gap", 0.3, sign=-1.0)[3]  # closing on the hole pays more than leaving it
    assert np.array_equal(first_reward("meet", 0.05), first_reward("meet-gap", 0.05))  # limit under 1
    assert np.array_equal(first_reward("meet", 0.05), first_reward("meet-cell", 0.05))
    assert first_reward("meet-cell", 0.3)[3] > first_reward("meet-cell", 0.3, sign=-1.0)[3]


def test_meet_cell_also_pulls_each_covering_uav_toward_the_holes_of_its_own_voronoi_cell():
    pos = np.array([[0.1, 0.1], [0.12, 0.1], [0.5, 0.1]])  # as above: 2 alone covers the middle
    gap, cell = gap_potential(pos, POINTS, 0.25, pull=10.0), gap_potential(pos, POINTS, 0.25, pull=10.0, cells=True)
    assert np.array_equal(cell[:2], gap[:2])  # the redundant UAVs are pulled as under meet-gap
    d2 = ((POINTS[None] - pos[:, None]) ** 2).sum(-1)
    hole_of_2 = (d2.min(0) > 0.25**2) & (d2.argmin(0) == 2)  # uncovered points nearer 2 than 0 or 1
    assert hole_of_2.any() and gap[2] == 0.0
    assert np.isclose(cell[2], -10.0 * np.sqrt(d2[2, hole_of_2].min()))
    # two covering UAVs, the hole (x >= 0.9) in the second's cell: only the second is pulled, by its distance
    two = np.array([[0.25, 0.1], [0.6, 0.1]])
    assert np.allclose(gap_potential(two, POINTS, 0.28, pull=10.0, cells=True), [0.0, -3.0])
    assert (gap_potential(two, POINTS, 0.28, pull=10.0) == 0.0).all()


def test_meet_fill_pays_an_even_spread_that_the_true_disks_pay_nothing():
    """8 UAVs of r 0.5 on paper-exp1-n8's 1 x 0.5 target (4.7 times over) in an even 4 x 2 grid: every point
    lies in two disks or more, so no UAV's difference reward is above 0; on the disks of fill_radius,
    which could just cover the target once, every UAV covers ground of its own."""
    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml")
    grid = tuple((x, y) for x in (-0.375, -0.125, 0.125, 0.375) for y in (-0.125, 0.125))
    env = CoverageEnv(base.with_changes(spawn=grid, placement="fixed", coverage_radius=0.5, comm_range=1.0))
    env.reset(seed=0)
    points, ones = target_points(env), np.ones(8)
    assert np.isclose(fill_radius(env), np.sqrt(0.5 / (8 * np.pi)))
    assert (difference_rewards(env, points, ones) == 0).all()
    assert (difference_rewards(env, points, ones, fill_radius(env)) > 0).all()
    env.kill_agents([f"uav_{i}" for i in range(7)])  # the radius is the live swarm's
    assert np.isclose(fill_radius(env), np.sqrt(0.5 / np.pi))
    env = CoverageEnv(base.with_changes(coverage_radius=0.1))  # 8 disks of r 0.1 cover 63% of it at most
    env.reset(seed=0)
    assert fill_radius(env) == 0.1


def test_meet_fill_is_meet_cell_where_the_swarm_cannot_cover_the_target_more_than_once():
    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml")

    def rewards(reward, radius):
        env = CoverageEnv(base.with_changes(coverage_radius=radius))
        ep = Episode(env, np.random.default_rng(0), 8, 0.0, reward)
        out = []
        for _ in range(5):
            ep.observe()
            out.append(ep.step(thrust_to_weights(np.tile([[0.5, 0.2]], (8, 1))))[0])
        return np.array(out)

    assert np.array_equal(rewards("meet-fill", 0.1), rewards("meet-cell", 0.1))  # 8 disks of r 0.1: 63%
    assert not np.array_equal(rewards("meet-fill", 0.3), rewards("meet-cell", 0.3))  # 4.5 times over


def test_centroid_potential_pulls_each_uav_toward_the_centroid_of_its_voronoi_cell_of_the_target():
    pos = np.array([[0.1, 0.1], [0.12, 0.1], [0.5, 0.1]])  # a crowd of two at one end of the strip, one alone
    phi = centroid_potential(pos, POINTS, pull=10.0)
    owner = ((POINTS[None] - pos[:, None]) ** 2).sum(-1).argmin(0)
    for i in range(3):
        c = POINTS[owner == i].mean(0)
        assert np.isclose(phi[i], -10.0 * np.linalg.norm(pos[i] - c))
    assert phi[1] < phi[0]  # UAV 1's cell reaches to x = 0.3, its centroid far from it: pulled harder
    assert np.isclose(centroid_potential(np.array([[0.5, 0.1]]), POINTS)[0], 0.0)  # the strip's centroid
    assert centroid_potential(np.array([[0.5, 0.1], [0.5, 0.1]]), POINTS)[1] == 0.0  # owns no point (tie to 0)
    # moving every UAV to its centroid (one Lloyd step) raises the sum of the potentials
    moved = np.stack([POINTS[owner == i].mean(0) for i in range(3)])
    assert centroid_potential(moved, POINTS).sum() > centroid_potential(pos, POINTS).sum()


def test_meet_centroid_is_meet_cell_plus_the_centroid_pull_and_only_where_the_limit_is_1():
    base = load_scenario(ROOT / "scenarios" / "paper-exp1-n8.toml")
    spawn = tuple((0.02 * k - 0.08, 0.0) for k in range(8))

    def rewards(reward, radius):
        env = CoverageEnv(base.with_changes(spawn=spawn, coverage_radius=radius))
        ep = Episode(env, np.random.default_rng(0), 8, 0.0, reward)
        out = []
        for _ in range(3):
            ep.observe()
            thrust = np.tile([[0.5, 0.0]], (8, 1)) * (np.arange(8)[:, None] % 2 * 2 - 1)  # odd east, even west
            pos = env.world.state()[0].copy()
            out.append((ep.step(thrust_to_weights(thrust))[0], pos, env.world.state()[0].copy(), ep.points))
        return out

    cell, cent = rewards("meet-cell", 0.3), rewards("meet-centroid", 0.3)
    for (a, before, after, points), (b, _, _, _) in zip(cell, cent):
        want = 0.99 * centroid_potential(after, points) - centroid_potential(before, points)
        assert np.allclose(b - a, want, atol=1e-4) and np.abs(want).max() > 0.01
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(rewards("meet-cell", 0.05), rewards("meet-centroid", 0.05)))
