"""The C kernel of the fast path against the Python code it replaces.

Tables and observations must match bit for bit; raster areas cover the same
cells and differ only in summation order (held to 1e-12 of the target area).
A whole episode with the kernel and one without give the same trajectories,
the same neighbour tables and the same observations up to that rounding.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from sandbox import CoverageEnv, load_scenario
from sandbox.core import geometry, kernel
from sandbox.core.env import NEIGHBOURS, OBS_LAYOUT, OBS_SIZE, _fill_observations, _obs_head, _small_tables_xy
from tests.helpers import SCENARIOS

needs_kernel = pytest.mark.skipif(not kernel.available(), reason=f"kernel: {kernel.status()}")


def test_kernel_is_built():
    """``make test`` builds the kernel first; running without it must be asked for."""
    if os.environ.get("DDMDAC_KERNEL") == "0":
        pytest.skip("DDMDAC_KERNEL=0")
    assert kernel.available(), kernel.status()


def _swarm(rng: np.random.Generator, n: int) -> np.ndarray:
    spread = rng.choice([0.05, 0.3, 1.0, 3.0])
    pos = rng.uniform(-spread, spread, (n, 2))
    if n > 3 and rng.random() < 0.3:  # exact duplicates and ties in distance
        pos[1] = pos[0]
        pos[3] = 2 * pos[2] - pos[1]
    return np.concatenate([pos, rng.normal(size=(n, 2))], axis=1)


@needs_kernel
def test_tables_match_plain_python_bit_for_bit():
    rng = np.random.default_rng(7)
    for _ in range(400):
        n = int(rng.integers(1, 30))
        pv = _swarm(rng, n)
        comm, body = float(rng.choice([0.2, 0.5, 1.5])), float(rng.choice([0.03, 0.1, 0.4]))
        edges, labels, count, pairs, near = kernel.tables(pv, comm, body, NEIGHBOURS)
        e2, l2, c2, p2, n2 = _small_tables_xy(pv[:, :2].tolist(), comm, body, NEIGHBOURS)
        assert edges.tolist() == [list(e) for e in e2]
        assert labels.tolist() == l2 and count == c2
        assert pairs.tolist() == [list(p) for p in p2]
        assert near.tolist() == [list(r) for r in n2]


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_raster_areas_match_numpy(path):
    s = load_scenario(path)
    cov = geometry.RasterCoverage(s.target_polygon(), s.coverage_radius)
    handle = kernel.raster_struct(cov)
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = s.bounds
    worst = 0.0
    for _ in range(60):
        n = int(rng.integers(0, 40))
        pos = rng.uniform([x0, y0], [x1, y1], (n, 2)) * rng.choice([0.2, 1.0, 1.6])  # some off the raster
        labels = np.unique(rng.integers(0, int(rng.integers(1, 6)), n), return_inverse=True)[1].astype(np.int64)
        count = int(labels.max()) + 1 if n else 0
        for total in (False, True):
            for separated in (False, True):
                want = cov._areas_intervals(pos, labels, count, total, separated)
                got = kernel.raster_areas(handle, pos, labels, count, total, separated)
                assert got[0].shape == want[0].shape and got[1].shape == want[1].shape
                for a, b in zip(got[:2], want[:2]):
                    worst = max(worst, float(np.abs(a - b).max(initial=0.0)))
                worst = max(worst, abs(got[2] - want[2]))
    assert worst <= 1e-12 * cov.area


@needs_kernel
def test_fill_obs_matches_numpy_bit_for_bit():
    rng = np.random.default_rng(11)
    for _ in range(300):
        n = int(rng.integers(1, 30))
        pv = _swarm(rng, n)
        _, labels, count, _, near = kernel.tables(pv, 0.5, 0.03, NEIGHBOURS)
        sensor = rng.random((n, 25)) < 0.5
        own, comp = rng.random(n) * 0.05, rng.random(count) * 0.5
        centroid, box = rng.normal(size=2), rng.normal(size=4)
        center, half, vmax = rng.normal(size=2), rng.uniform(0.5, 2.0, 2), 1.27
        head = _obs_head(centroid, center, half, vmax, box)
        want = _fill_observations(
            pv[:, :2],
            pv[:, 2:],
            labels,
            sensor,
            own / 0.045,
            comp[labels] / 0.5,
            centroid,
            center,
            half,
            0.12,
            0.5,
            vmax,
            near,
            box,
            np.bincount(labels)[labels].tolist(),
            pv,
            head,
        )
        got = kernel.fill_obs(
            pv, near, sensor, own, 0.045, comp, labels, count, 0.5, np.concatenate(head), 0.12, 0.5, vmax, OBS_SIZE
        )
        assert got.dtype == np.float32 and got.shape == (n, OBS_SIZE)
        assert got.tobytes() == want.tobytes()  # signed zeros included


def _episode(scenario, path: str, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    env = CoverageEnv(scenario, reward_path=path)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    o, r, p = [], [], []
    while env.agents:
        if env.t == 40:
            env.kill("uav_1")
        acts = dict(zip(env.agents, rng.integers(5, size=len(env.agents)).tolist()))
        obs, rew, *_ = env.step(acts)
        live = [a for a in env.possible_agents if a in rew and a in env.agents]
        o.append(np.stack([obs[a] for a in live]) if live else np.zeros((0, OBS_SIZE)))
        r.append(np.array([rew[a] for a in live]))
        p.append(env.world.positions())
    return np.concatenate(o), np.concatenate(r), np.stack(p)


@needs_kernel
@pytest.mark.parametrize("name", ["paper-exp1-n8", "freeform-ring-lake"])
def test_episode_same_with_and_without_kernel(name):
    s = load_scenario(next(p for p in SCENARIOS if p.stem == name))
    with_k = _episode(s, "fast")
    with kernel.disabled():
        without = _episode(s, "fast")
    assert np.array_equal(with_k[2], without[2])  # the physics never sees the kernel
    cov_cols = [i for i, (k, _) in enumerate(OBS_LAYOUT) if k in ("own_coverage", "group_coverage")]
    at = np.cumsum([0] + [w for _, w in OBS_LAYOUT])
    cols = np.zeros(OBS_SIZE, dtype=bool)
    for i in cov_cols:
        cols[at[i] : at[i + 1]] = True
    assert with_k[0].shape == without[0].shape
    assert np.array_equal(with_k[0][:, ~cols], without[0][:, ~cols])
    np.testing.assert_allclose(with_k[0][:, cols], without[0][:, cols], rtol=0, atol=1e-6)
    np.testing.assert_allclose(with_k[1], without[1], rtol=1e-12, atol=1e-12)


@needs_kernel
def test_exact_path_episode_bit_for_bit_with_and_without_kernel():
    """The exact path's coverage is shapely's either way, so nothing may change at all."""
    s = load_scenario(next(p for p in SCENARIOS if p.stem == "freeform-star"))
    with_k = _episode(s, "exact", seed=2)
    with kernel.disabled():
        without = _episode(s, "exact", seed=2)
    for a, b in zip(with_k, without):
        assert a.tobytes() == b.tobytes()


def test_load_reports_off_and_stale(monkeypatch, tmp_path):
    try:
        monkeypatch.setenv("DDMDAC_KERNEL", "0")
        assert kernel._load() is None and kernel.status().startswith("off")
        monkeypatch.delenv("DDMDAC_KERNEL")
        if kernel.available():
            other = tmp_path / "_kernel.c"
            other.write_text(kernel.SOURCE.read_text() + "\n/* changed */\n")
            monkeypatch.setattr(kernel, "SOURCE", other)
            assert kernel._load() is None and kernel.status().startswith("stale")
    finally:
        monkeypatch.undo()
        kernel._load()  # the status line of the real state again


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_sensor_matches_shapely(path):
    import shapely
    import shapely.affinity

    from sandbox.core.env import _sensor_offsets

    s = load_scenario(path)
    off = _sensor_offsets(s.coverage_radius)
    ox, oy = off[:, 0].copy(), off[:, 1].copy()
    rng = np.random.default_rng(5)
    for angle in (0.0, 33.3, 90.0):
        poly = shapely.affinity.rotate(s.target_polygon(), angle, origin="centroid")
        rings = kernel.polygon_rings(poly)
        x0, y0, x1, y1 = poly.bounds
        pos = rng.uniform([x0 - 0.3, y0 - 0.3], [x1 + 0.3, y1 + 0.3], (500, 2))
        got = kernel.sensor(rings, pos, ox, oy)
        want = shapely.contains_xy(poly, pos[:, 0:1] + ox, pos[:, 1:2] + oy)
        assert got.dtype == np.bool_ and np.array_equal(got, want)
        assert 0 < got.mean() < 1
        corners = np.asarray(poly.exterior.coords)
        assert not kernel.sensor(rings, corners, np.zeros(1), np.zeros(1)).any()  # on the boundary: outside


@needs_kernel
def test_raster_ignores_non_finite_and_far_positions():
    s = load_scenario(next(p for p in SCENARIOS if p.stem == "paper-exp1-n8"))
    cov = geometry.RasterCoverage(s.target_polygon(), s.coverage_radius)
    pos = np.array([[0.0, 0.0], [np.nan, 0.0], [np.inf, 1.0], [1e300, -1e300], [-np.inf, np.nan], [0.1, 0.05]])
    labels = np.array([0, 1, 1, 2, 2, 0])
    comp, own, total = kernel.raster_areas(kernel.raster_struct(cov), pos, labels, 3, True, False)
    assert own[1:5].tolist() == [0.0] * 4 and comp[1:].tolist() == [0.0, 0.0]
    assert own[0] > 0 and own[5] > 0 and own[0] + own[5] > comp[0] > max(own[0], own[5]) and total == comp[0]
