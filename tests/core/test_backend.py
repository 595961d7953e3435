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
from sandbox.core.coverage import ExactCoverage
from sandbox.core.env import CoverageEnv
from sandbox.core.events import Event
from sandbox.core.faults import parse_fault_spec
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


@pytest.mark.parametrize("name", ["numpy", "auto"])
def test_a_swarm_killed_to_the_last_uav_observes_nothing_and_takes_a_new_one(name):
    env = CoverageEnv(load("paper-exp1-n8"), backend=name)
    env.reset(seed=0)
    env.kill_agents(list(env.agents))
    assert env.agents == [] and env.metrics()["alive"] == 0 and env.observe_all() == {}
    env.add_agent((0.0, 0.0))
    (obs,) = env.observe_all().values()
    assert obs.shape == (observation.OBS_SIZE,) and obs[observation.OBS_SLICES["fleet_share"]] == 1.0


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


def _args(pv, tab, pairs, cov, frame, offset=(0.0, 0.0), gaps=None):
    offsets = observation.sensor_offsets(cov.radius)
    if gaps is None:
        pts = observation.grid_points(cov.target, observation.GAP_POINTS)
        gaps = (pts, cov.area / len(pts))
    return (pv, tab, pairs, cov, np.asarray(offset), offsets, frame, np.pi * cov.radius**2, cov.area, 0.99, gaps)


def _outcomes(c, *args, **kwargs):
    """The numpy reference's and the C backend's Outcome of one evaluation."""
    return backend.NumpyBackend().evaluate(*_args(*args, **kwargs)), c.evaluate(*_args(*args, **kwargs))


def _assert_outcomes_match(want, got):
    for name in ("comp", "own", "reward"):
        np.testing.assert_allclose(getattr(got, name), getattr(want, name), rtol=1e-12, atol=1e-15, err_msg=name)
    assert got.total == pytest.approx(want.total, rel=1e-12, abs=1e-15)
    np.testing.assert_array_equal(got.sizes, want.sizes)
    np.testing.assert_array_equal(got.hits, want.hits)
    assert got.largest == want.largest
    assert got.obs.dtype == np.float32 and got.obs.shape == want.obs.shape == (len(got.own), observation.OBS_SIZE)
    np.testing.assert_allclose(got.obs, want.obs, rtol=1e-6, atol=1e-7)
    gaps = slice(observation.BASE_OBS_SIZE, None)
    np.testing.assert_array_equal(got.obs[:, gaps], want.obs[:, gaps])  # the gap view: equal to the bit


def _random_tables(rng, n):
    """Tables with random labels, no neighbours and random collision pairs (areas need only the labels)."""
    labels = np.unique(rng.integers(0, int(rng.integers(1, 6)), n), return_inverse=True)[1].astype(np.int64)
    count = int(labels.max()) + 1 if n else 0
    i, j = np.triu_indices(n, 1)
    pick = rng.random(len(i)) < min(1.0, 3.0 / max(n, 1))
    pairs = np.stack([i[pick], j[pick]], axis=1).astype(np.int64)
    near = np.full((n, observation.NEIGHBOURS), -1, dtype=np.int64)
    return graph.Tables(graph.Graph(np.zeros((0, 2), dtype=np.int64), labels, count), pairs, near)


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_raster_areas_sensor_and_reward_match_numpy(c, path):
    """Any labels, any pairs, swarms of 0..300 (so the buffers grow and shrink), disks off the raster."""
    s = load_scenario(path)
    cov = RasterCoverage(s.target_polygon(), s.coverage_radius)
    frame = observation.make_frame(cov.target, np.zeros(2), np.ones(2), 1.27, s.coverage_radius, s.comm_range)
    rng = np.random.default_rng(3)
    x0, y0, x1, y1 = s.bounds
    for _ in range(30):
        n = int(rng.integers(0, 300))
        pos = rng.uniform([x0, y0], [x1, y1], (n, 2)) * rng.choice([0.2, 1.0, 1.6])  # some off the raster
        pv = np.concatenate([pos, rng.normal(size=(n, 2))], axis=1)
        tab = _random_tables(rng, n)
        want, got = _outcomes(c, pv, tab, tab.pairs, cov, frame)
        np.testing.assert_allclose(want.comp, cov.areas(pos, tab.graph.labels, tab.graph.count)[0])
        _assert_outcomes_match(want, got)


@needs_kernel
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_sensor_matches_shapely(c, path):
    s = load_scenario(path)
    cov = RasterCoverage(s.target_polygon(), s.coverage_radius)
    frame = observation.make_frame(cov.target, np.zeros(2), np.ones(2), 1.27, s.coverage_radius, s.comm_range)
    pos = np.random.default_rng(1).uniform(s.bounds[:2], s.bounds[2:], (400, 2))
    pv = np.concatenate([pos, np.zeros((400, 2))], axis=1)
    offsets = observation.sensor_offsets(s.coverage_radius)
    got = _outcomes(c, pv, _random_tables(np.random.default_rng(2), 400), np.zeros((0, 2), np.int64), cov, frame)[1]
    sensor = got.obs[:, observation.OBS_SLICES["target_sensor"]]
    np.testing.assert_array_equal(sensor, observation.target_sensor(cov.target, pos, offsets))


@needs_kernel
def test_observations_and_reward_match_numpy(c):
    """Real tables (C and numpy), with and without extra contact pairs, in a target frame off the origin."""
    rng = np.random.default_rng(11)
    target = shapely.box(-0.5, -0.25, 0.5, 0.25)
    cov = RasterCoverage(target, 0.12)
    exact = ExactCoverage(target, 0.12)
    for _ in range(100):
        n = int(rng.integers(1, 30))
        pv = _swarm(rng, n)
        frame = observation.make_frame(target, rng.normal(size=2), rng.uniform(0.5, 2.0, 2), 1.27, 0.12, 0.5)
        offset = rng.normal(size=2) * 0.1
        for tab in (c.tables(pv[:, :2], 0.5, 0.03, observation.NEIGHBOURS), graph.tables(pv[:, :2], 0.5, 0.03, 8)):
            extra = np.array([[0, n - 1]]) if n > 1 else np.zeros((0, 2), dtype=np.int64)
            for pairs in (tab.pairs, np.unique(np.concatenate([tab.pairs, extra]), axis=0)):
                for coverage in (cov, exact):
                    _assert_outcomes_match(*_outcomes(c, pv, tab, pairs, coverage, frame, offset))


@needs_kernel
def test_buffers_are_checked_before_c_sees_them(c):
    cov = RasterCoverage(shapely.box(0, 0, 1, 1), 0.1)
    frame = observation.make_frame(cov.target, np.zeros(2), np.ones(2), 1.0, 0.1, 0.5)
    pv = np.zeros((3, 4))
    good = _random_tables(np.random.default_rng(0), 3)
    near = good.near.copy()
    near[1, 0] = 5
    cases = [
        (good._replace(graph=graph.Graph(good.graph.edges, np.array([0, 1, 2]), 2)), good.pairs, "index out of range"),
        (good._replace(near=near), good.pairs, "index out of range"),
        (good, np.array([[0, 3]]), "index out of range"),
        (good, np.array([0, 1]), "pairs: need shape"),
        (good._replace(graph=graph.Graph(good.graph.edges, np.zeros(2, dtype=np.int64), 1)), good.pairs, "labels"),
    ]
    for tab, pairs, message in cases:
        with pytest.raises(ValueError, match=message):
            c.evaluate(*_args(pv, tab, pairs, cov, frame))
    with pytest.raises(ValueError, match="pv: need shape"):
        c.evaluate(*_args(np.zeros((3, 3)), good, good.pairs, cov, frame))
    with pytest.raises(ValueError, match="pos: need shape"):
        c.tables(np.zeros((3, 3)), 0.5, 0.03, observation.NEIGHBOURS)
    _assert_outcomes_match(*_outcomes(c, pv, good, good.pairs, cov, frame))  # the backend still works after


def _with_faults(name: str, *specs: str):
    s = load(name)
    return s.with_changes(faults=tuple(parse_fault_spec(f, s.agent_names) for f in specs))


#: Scenarios the whole-episode comparison runs: shipped ones (failure-drill kills two UAVs halfway),
#: link faults (the tables cut between the two backend calls), sensing faults (the observations
#: altered after), an event that kills three UAVs, and 150 UAVs (tables from numpy, the rest in C).
EPISODES = {
    "default": lambda: load("default"),
    "failure-drill": lambda: load("failure-drill"),
    "freeform-ring-lake": lambda: load("freeform-ring-lake"),
    "link-faults": lambda: _with_faults(
        "paper-exp1-n8", "link_dropout:p=0.3", "link_cut:pairs=uav_0-uav_1/uav_2-uav_3"
    ),
    "sensing-faults": lambda: _with_faults("paper-exp1-n8", "position_noise:std=0.02", "blind:agents=uav_1|uav_4"),
    "kills-and-links": lambda: _with_faults("default", "link_burst:p_fail=0.2,mean_outage=4").with_changes(
        events=(Event(step=20, kill=("uav_0", "uav_3", "uav_6")),)
    ),
    "n150": lambda: load("default").with_changes(count=150, spawn="random", max_steps=12),
}


def _episode(scenario, path: str, which: str, seed: int = 0) -> tuple[list, list, list, list, list]:
    env = CoverageEnv(scenario, reward_path=path, backend=which)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed + 1)
    pos, ob, rew, inf = [], [], [], []
    while env.agents:
        obs, r, _, _, infos = env.step({a: int(rng.integers(5)) for a in env.agents})
        pos.append(env.world.positions())
        ob.append(np.concatenate([obs[a] for a in sorted(obs)]))
        rew.append([r[a] for a in sorted(r)])
        inf.append([[v for k, v in sorted(infos[a].items())] for a in sorted(infos)])
    return pos, ob, rew, inf, env.history


@needs_kernel
def test_gap_view_matches_numpy_exactly(c):
    """Random swarms, components, radii and points, none, and a swarm past GAP_PAIRS (both count on the
    same every-k-th points): the gap view's and the open view's columns are equal to the bit."""
    rng = np.random.default_rng(8)
    cov = RasterCoverage(shapely.box(-1, -1, 1, 1), 0.1)
    opened = 0
    for n in [*rng.integers(1, 50, 40).tolist(), 7, 500]:
        pv = np.concatenate([rng.uniform(-1, 1, (n, 2)), np.zeros((n, 2))], axis=1)
        tab = _random_tables(rng, n)
        frame = observation.make_frame(cov.target, np.zeros(2), np.ones(2), 1.0, float(rng.uniform(0.03, 0.3)), 0.5)
        pts = rng.uniform(-1, 1, (0 if n == 7 else int(rng.integers(1, 700)), 2))
        if n == 500:
            pts = observation.grid_points(cov.target, 600)
        gaps = (pts, float(rng.uniform(1e-4, 1e-2)))
        want, got = _outcomes(c, pv, tab, tab.pairs, cov, frame, gaps=gaps)
        _assert_outcomes_match(want, got)
        opened += (want.obs[:, observation.OBS_SLICES["open_near"]] > 0).sum()
    assert opened > 1000  # the open view was not all zeros


@needs_kernel
@pytest.mark.parametrize("path", ["fast", "exact"])
@pytest.mark.parametrize("name", list(EPISODES))
def test_whole_episodes_c_and_numpy_agree(name, path):
    if name == "n150" and path == "exact":
        pytest.skip("150 UAVs on the exact path: minutes, and nothing the fast path does not cover")
    scenario = EPISODES[name]()
    a, b = _episode(scenario, path, "numpy"), _episode(scenario, path, "c")
    assert len(a[0]) == len(b[0]) > 0
    for step_a, step_b in zip(zip(*a[:4]), zip(*b[:4]), strict=True):
        np.testing.assert_allclose(step_a[0], step_b[0], rtol=1e-9, atol=1e-12)  # positions
        np.testing.assert_allclose(step_a[1], step_b[1], rtol=1e-6, atol=1e-6)  # observations (float32)
        np.testing.assert_allclose(step_a[2], step_b[2], rtol=1e-9, atol=1e-12)  # rewards
        for ia, ib in zip(step_a[3], step_b[3], strict=True):  # infos
            np.testing.assert_allclose(ia, ib, rtol=1e-9, atol=1e-12)
    for ha, hb in zip(a[4], b[4], strict=True):
        assert ha.keys() == hb.keys()
        np.testing.assert_allclose([ha[k] for k in ha], [hb[k] for k in ha], rtol=1e-9, atol=1e-12)
    if name in ("failure-drill", "kills-and-links"):
        assert min(h["alive"] for h in a[4]) < scenario.count  # the episode did lose UAVs
    if name in ("link-faults", "kills-and-links"):
        assert max(h["components"] for h in a[4]) > 1
