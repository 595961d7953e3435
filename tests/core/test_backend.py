"""The C backend against the numpy reference (np.allclose), its buffer checks, and lazy loading."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import shapely

from sandbox import load_scenario
from sandbox.core import backend, graph, kernel, observation
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.raster import RasterCoverage
from tests.helpers import SCENARIOS

needs_kernel = pytest.mark.skipif(not kernel.available(), reason=f"C kernel: {kernel.status()}")


@pytest.fixture
def c() -> backend.CBackend:
    return backend.make_backend("c")


def test_nothing_is_loaded_at_import():
    code = "import sys, sandbox.core.env, sandbox.core.backend; print('sandbox.core._ddmdac_kernel' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_backend_names(monkeypatch):
    assert type(backend.make_backend("numpy")) is backend.NumpyBackend
    with pytest.raises(ValueError, match="backend must be one of"):
        backend.make_backend("fortran")
    monkeypatch.setenv("DDMDAC_KERNEL", "0")
    assert kernel._find() == (None, "off (DDMDAC_KERNEL=0): numpy backend")


def _swarm(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 4) x, y, vx, vy: clustered enough for several components, collisions and full neighbour rows."""
    pos = rng.uniform(-1, 1, (n, 2)) * rng.choice([0.1, 0.4, 1.0])
    return np.concatenate([pos, rng.normal(size=(n, 2))], axis=1)


@needs_kernel
def test_tables_match_numpy(c):
    rng = np.random.default_rng(5)
    for _ in range(200):
        n = int(rng.integers(0, graph.DENSE_LIMIT + 1))
        pos = _swarm(rng, n)[:, :2].copy()
        comm, body = rng.uniform(0.05, 0.6), rng.uniform(0.01, 0.08)
        want = graph.tables(pos, comm, body, observation.NEIGHBOURS)
        got = c.tables(pos, comm, body, observation.NEIGHBOURS)
        assert got.graph.count == want.graph.count
        np.testing.assert_array_equal(got.graph.labels, want.graph.labels)
        np.testing.assert_array_equal(got.graph.edges.reshape(-1, 2), want.graph.edges.reshape(-1, 2))
        np.testing.assert_array_equal(got.pairs.reshape(-1, 2), want.pairs.reshape(-1, 2))
        np.testing.assert_array_equal(got.near, want.near)


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_raster_areas_match_numpy(c, path):
    s = load_scenario(path)
    cov = RasterCoverage(s.target_polygon(), s.coverage_radius)
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = s.bounds
    for _ in range(30):
        n = int(rng.integers(0, 300))
        pos = rng.uniform([x0, y0], [x1, y1], (n, 2)) * rng.choice([0.2, 1.0, 1.6])  # some off the raster
        labels = np.unique(rng.integers(0, int(rng.integers(1, 6)), n), return_inverse=True)[1].astype(np.int64)
        count = int(labels.max()) + 1 if n else 0
        want, got = cov.areas(pos, labels, count), c.areas(cov, pos, labels, count)
        np.testing.assert_allclose(got[0], want[0], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(got[1], want[1], rtol=1e-12, atol=1e-15)
        assert got[2] == pytest.approx(want[2], rel=1e-12, abs=1e-15)


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_sensor_matches_shapely(c, path):
    s = load_scenario(path)
    target = s.target_polygon()
    off = observation.sensor_offsets(s.coverage_radius)
    pos = np.random.default_rng(1).uniform(s.bounds[:2], s.bounds[2:], (400, 2))
    np.testing.assert_array_equal(c.sensor(target, pos, off), observation.target_sensor(target, pos, off))


@needs_kernel
def test_observations_match_numpy(c):
    rng = np.random.default_rng(11)
    target = shapely.box(-0.5, -0.25, 0.5, 0.25)
    for _ in range(100):
        n = int(rng.integers(1, 30))
        pv = _swarm(rng, n)
        tab = graph.tables(pv[:, :2], 0.5, 0.03, observation.NEIGHBOURS)
        sensor = rng.random((n, 25)) < 0.5
        scalars = [rng.random(n) for _ in range(3)]
        frame = observation.make_frame(target, rng.normal(size=2), rng.uniform(0.5, 2.0, 2), 1.27, 0.12, 0.5)
        want = observation.build_observations(pv, tab.near, sensor, *scalars, frame)
        got = c.observations(pv, tab.near, sensor, *scalars, frame)
        assert got.dtype == np.float32 and got.shape == (n, observation.OBS_SIZE)
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7)


@needs_kernel
def test_buffers_are_checked_before_c_sees_them(c):
    cov = RasterCoverage(shapely.box(0, 0, 1, 1), 0.1)
    pos = np.zeros((3, 2))
    with pytest.raises(ValueError, match="labels: values must lie in 0..1"):
        c.areas(cov, pos, np.array([0, 1, 2]), 2)
    with pytest.raises(ValueError, match="pos: need a C-contiguous float64 array of shape \\(3, 2\\)"):
        c.areas(cov, np.zeros((3, 3)), np.zeros(3, dtype=np.int64), 1)
    pv, near = np.zeros((2, 4)), np.array([[1] + [-1] * 7, [5] + [-1] * 7])
    frame = observation.make_frame(shapely.box(0, 0, 1, 1), np.zeros(2), np.ones(2), 1.0, 0.1, 0.5)
    with pytest.raises(ValueError, match="near: values must lie in -1..1"):
        c.observations(pv, near, np.zeros((2, 25), dtype=bool), np.zeros(2), np.zeros(2), np.zeros(2), frame)
    with pytest.raises(ValueError, match="sensor: need a C-contiguous bool array"):
        c.observations(
            pv, near * 0, np.zeros((2, 25), dtype=bool)[:, ::-1], np.zeros(2), np.zeros(2), np.zeros(2), frame
        )


def _episode(name: str, path: str, which: str, seed: int = 0) -> tuple[list, list, list, list]:
    env = CoverageEnv(load(name), reward_path=path, backend=which)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed + 1)
    pos, ob, rew = [], [], []
    while env.agents:
        obs, r, *_ = env.step({a: int(rng.integers(5)) for a in env.agents})
        pos.append(env.world.positions())
        ob.append(np.concatenate([obs[a] for a in sorted(obs)]))
        rew.append([r[a] for a in sorted(r)])
    return pos, ob, rew, env.history


@needs_kernel
@pytest.mark.parametrize("path", ["fast", "exact"])
@pytest.mark.parametrize("name", ["default", "failure-drill", "freeform-ring-lake"])
def test_whole_episodes_c_and_numpy_agree(name, path):
    a, b = _episode(name, path, "numpy"), _episode(name, path, "c")
    for step_a, step_b in zip(zip(*a[:3]), zip(*b[:3]), strict=True):
        np.testing.assert_allclose(step_a[0], step_b[0], rtol=1e-9, atol=1e-12)  # positions
        np.testing.assert_allclose(step_a[1], step_b[1], rtol=1e-6, atol=1e-6)  # observations (float32)
        np.testing.assert_allclose(step_a[2], step_b[2], rtol=1e-9, atol=1e-12)  # rewards
    for ha, hb in zip(a[3], b[3], strict=True):
        assert ha.keys() == hb.keys()
        np.testing.assert_allclose([ha[k] for k in ha], [hb[k] for k in ha], rtol=1e-9, atol=1e-12)
