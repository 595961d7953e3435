"""``learned-polish``: learned-sym until the swarm settles, then gradient ascent on the covered area (agents/polish.py)."""

import numpy as np
import shapely

from agents.evaluate import coverage_limit
from agents.policies import make_policy
from agents.polish import POINTS, PolishedPolicy, area_gradient
from sandbox.cli.args import with_faults
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv

BOX = shapely.box(-0.5, -0.25, 0.5, 0.25)


def covered(pos, r, target=BOX):
    return shapely.union_all(shapely.buffer(shapely.points(pos), r, quad_segs=64)).intersection(target).area


def test_the_gradient_is_zero_inside_the_target_and_points_inward_at_its_edge():
    assert np.allclose(area_gradient(np.array([[0.0, 0.0]]), 0.1, BOX), 0.0, atol=1e-12)
    g = area_gradient(np.array([[0.5, 0.0]]), 0.1, BOX)[0]  # centred on the east edge: the west half counts
    assert g[0] < 0 and abs(g[1]) < 1e-9 and abs(-g[0] - 2 * 0.1) < 2 * 0.1 * 4 / POINTS  # the half circle's 2r


def test_the_gradient_is_the_derivative_of_the_covered_area():
    rng = np.random.default_rng(3)
    pos, r, h = rng.uniform([-0.45, -0.2], [0.45, 0.2], size=(6, 2)), 0.12, 1e-4
    g = area_gradient(pos, r, BOX)
    fd = np.zeros_like(pos)
    for i in range(len(pos)):
        for k in range(2):
            up, down = pos.copy(), pos.copy()
            up[i, k] += h
            down[i, k] -= h
            fd[i, k] = (covered(up, r) - covered(down, r)) / (2 * h)
    assert np.allclose(g, fd, atol=0.1 * np.abs(fd).max())
    assert (np.einsum("ij,ij->i", g, fd) > 0).sum() >= len(pos) - 1  # each UAV is pushed the way the area grows


def test_polish_flies_learned_sym_until_the_swarm_settles_then_raises_what_it_covers():
    s = with_faults(load("paper-exp1-n8"), ["add:step=75,at=0;0/0.08;0/0;0.08/0.08;0.08"])
    env_a, env_b = CoverageEnv(s), CoverageEnv(s)
    polish, sym = make_policy("learned-polish", env_a), make_policy("learned-sym", env_b)
    assert isinstance(polish, PolishedPolicy) and polish.name == polish.label == "learned-polish"
    obs_a, _ = env_a.reset(seed=0)
    obs_b, _ = env_b.reset(seed=0)
    polish.reset(env_a, seed=0)
    sym.reset(env_b, seed=0)
    started, polishing = None, []
    for t in range(s.max_steps):
        acts_a, acts_b = polish.act(env_a, obs_a), sym.act(env_b, obs_b)
        polishing.append(polish.polishing)
        if polish.polishing and started is None:
            started = t
        if started is None:  # before it first settles it flies learned-sym action for action
            assert acts_a.keys() == acts_b.keys() and all(np.array_equal(acts_a[k], acts_b[k]) for k in acts_a)
        obs_a, *_ = env_a.step(acts_a)
        obs_b, *_ = env_b.step(acts_b)
    assert (
        started is not None and any(polishing[75:]) and polishing[-1] and polish.label == "learned-polish (polishing)"
    )
    assert not any(polishing[76:86])  # the 4 UAVs added at step 75 hand control back until the swarm settles anew
    share = [e.metrics()["connected_coverage"] / coverage_limit(s, int(e.metrics()["alive"])) for e in (env_a, env_b)]
    assert share[0] > share[1] + 0.01 and share[0] >= 0.9, share
