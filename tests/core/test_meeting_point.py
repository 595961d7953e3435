"""Layout v5's meeting point: the target's point nearest its centroid, observed by every UAV."""

import numpy as np
import pytest
import shapely

from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_SLICES, meeting_point

MEET = OBS_SLICES["meeting_point"]


def test_a_target_that_holds_its_centroid_meets_there():
    square = shapely.box(0.0, 0.0, 1.0, 0.5)
    assert np.allclose(meeting_point(square), (0.5, 0.25))


def test_a_ring_meets_on_its_inner_edge_and_a_c_at_the_mouths_nearest_point():
    ring = shapely.Point(0.0, 0.0).buffer(0.4, 256).difference(shapely.Point(0.0, 0.0).buffer(0.2, 256))
    m = meeting_point(ring)
    assert ring.buffer(1e-9).covers(shapely.Point(m)) and abs(np.hypot(*m) - 0.2) < 1e-3
    c = shapely.box(0, 0, 1, 1).difference(shapely.box(0.3, 0.3, 1.0, 0.7))  # open to the east
    centroid = np.array(c.centroid.coords[0])
    m = meeting_point(c)
    assert not c.contains(shapely.Point(centroid)) and c.buffer(1e-9).covers(shapely.Point(m))
    assert np.isclose(np.linalg.norm(m - centroid), c.distance(shapely.Point(centroid)))
    assert np.array_equal(meeting_point(c), m)  # the same point every time


@pytest.mark.parametrize("backend", ["numpy", "auto"])
@pytest.mark.parametrize("name", ["holdout3-n20-r008-ring", "paper-exp1-n4"])
def test_every_uav_observes_the_same_place_on_the_target(name, backend):
    env = CoverageEnv(load(name), backend=backend)
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        obs, *_ = env.step({a: np.array([0.3, -0.2]) for a in env.agents})
    s = env.state_arrays()
    pos = s["positions"][s["live_index"]]
    places = pos + np.stack([obs[a][MEET] for a in env.agents])
    assert np.allclose(places, places[0], atol=1e-5)
    assert env.target.buffer(1e-6).covers(shapely.Point(places[0]))
    assert np.allclose(places[0], meeting_point(env.target), atol=1e-5)


def test_the_meeting_point_moves_with_the_target():
    env = CoverageEnv(load("paper-exp1-n4"))
    obs, _ = env.reset(seed=0)
    a = env.agents[0]
    before, at = obs[a][MEET].copy(), env.target_offset.copy()
    env.move_target(tuple(at + (0.1, -0.05)))
    after = env.observe_all()[a][MEET]
    assert np.allclose(after - before, (0.1, -0.05), atol=1e-5)
