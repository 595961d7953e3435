"""``learned-polish``: learned-sym until the swarm settles, then gradient ascent on the covered area; ``learned-hold``:
the same, and a patrolling swarm flown back to its best placement (agents/polish.py)."""

import numpy as np
import shapely

from agents.evaluate import coverage_limit
from agents.policies import make_policy
from agents.polish import POINTS, STALE, TOL, FilledPolicy, HeldPolicy, PolishedPolicy, area_gradient, exposed_points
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


def band(outer, hole, count, radius, comm_range):
    """A held-out set's band cell as docs/scripts/sweep.py writes it: holdout3-n8-r010-h with its target (one hole),
    swarm and comm range replaced."""
    changes = {"count": count, "coverage_radius": radius, "comm_range": comm_range}
    return load("holdout3-n8-r010-h").with_changes(target=outer, holes=(hole,), name="band", **changes)


def pentagon():
    """3 UAVs of r 0.08 on a hollow pentagon (held-out set 24's): the learned swarm travels round it to the end."""
    outer = ((0.808, 0.263), (0.5, -0.688), (-0.5, -0.688), (-0.808, 0.263), (0.0, 0.85))
    hole = ((-0.428, -0.139), (-0.0, -0.45), (0.428, -0.139), (0.265, 0.364), (-0.265, 0.364))
    return band(outer, hole, 3, 0.08, 0.45)


def test_hold_goes_back_to_the_best_placement_of_a_patrolling_swarm_then_polishes():
    s = pentagon()
    env_a, env_b = CoverageEnv(s, reward_path="exact"), CoverageEnv(s, reward_path="exact")
    hold, polish = make_policy("learned-hold", env_a), make_policy("learned-polish", env_b)
    assert isinstance(hold, HeldPolicy) and hold.label == "learned-hold"
    obs_a, _ = env_a.reset(seed=2)
    obs_b, _ = env_b.reset(seed=2)
    hold.reset(env_a, seed=2)
    polish.reset(env_b, seed=2)
    labels, best, best_pos, trace = [], 0.0, None, []
    for _ in range(s.max_steps):
        acts_a, acts_b = hold.act(env_a, obs_a), polish.act(env_b, obs_b)
        labels.append(hold.label)
        if not hold.polishing:  # until it holds, it flies learned-polish action for action
            assert acts_a.keys() == acts_b.keys() and all(np.array_equal(acts_a[k], acts_b[k]) for k in acts_a)
        obs_a, *_ = env_a.step(acts_a)
        obs_b, *_ = env_b.step(acts_b)
        c = env_a.metrics()["connected_coverage"]
        trace.append(c)
        if not hold.polishing and c > best:
            best, best_pos = c, env_a.world.positions().copy()
    back = labels.index("learned-hold (back to its best)")
    assert back >= STALE and trace[back - 1] < best  # held after a stall, away from where it was best
    first = labels.index("learned-hold (polishing)")
    assert first > back and set(labels[first:]) == {"learned-hold (polishing)"}
    arrived = env_a.world.positions()  # the ascent moves a swarm whose disks all lie on the band no further
    assert np.abs(arrived - best_pos).max() < 3 * TOL * s.coverage_radius
    share = [e.metrics()["connected_coverage"] / coverage_limit(s, 3) for e in (env_a, env_b)]
    assert share[0] >= 0.99 and share[0] > share[1] + 0.05 and trace[-1] >= best - 1e-9, share


def test_hold_forgets_the_best_placement_when_the_swarm_changes():
    s = with_faults(pentagon(), ["add:step=100,at=0;-0.57"])
    env = CoverageEnv(s, reward_path="exact")
    hold = make_policy("learned-hold", env)
    obs, _ = env.reset(seed=2)
    hold.reset(env, seed=2)
    held = []
    for _ in range(s.max_steps):
        obs, *_ = env.step(hold.act(env, obs))
        held.append((hold.polishing, hold._best_at is not None, len(env.live_index)))
    added = [n for _, _, n in held].index(4)  # the fourth UAV flies from the step after
    assert 95 <= added <= 100 and any(p for p, _, _ in held[:added])
    assert not any(p or back for p, back, _ in held[added + 1 : added + 11])  # the new swarm is flown by learned-sym


def flown(s, name, seed):
    """``name`` flown over one whole episode of ``s`` on the exact path: the env at its end, the policy and
    every HUD label it showed."""
    env = CoverageEnv(s, reward_path="exact")
    policy = make_policy(name, env)
    obs, _ = env.reset(seed=seed)
    policy.reset(env, seed=seed)
    labels = set()
    for _ in range(s.max_steps):
        obs, *_ = env.step(policy.act(env, obs))
        labels.add(policy.label)
    return env, policy, labels


def hex_frame():
    """12 UAVs of r 0.08 on a hexagonal frame (held-out set 22's): seed 4 of learned-hold ends with a disk over the hole."""
    outer = ((0.425, -0.736), (-0.425, -0.736), (-0.85, 0.0), (-0.425, 0.736), (0.425, 0.736), (0.85, 0.0))
    hole = ((0.0, 0.45), (-0.39, 0.225), (-0.39, -0.225), (-0.0, -0.45), (0.39, -0.225), (0.39, 0.225))
    return band(outer, hole, 12, 0.08, 0.5)


def test_fill_sends_a_disk_that_covers_nothing_to_the_target():
    s = hex_frame()
    ends = {}
    for name in ("learned-hold", "learned-fill"):
        env, policy, _ = flown(s, name, 4)
        idle = ~exposed_points(env.world.positions(), s.coverage_radius, env.target).any(1)
        ends[name] = (env.metrics()["connected_coverage"] / coverage_limit(s, 12), int(idle.sum()), policy)
    assert isinstance(ends["learned-fill"][2], FilledPolicy)
    assert ends["learned-hold"][1] == 1 and ends["learned-hold"][0] < 0.93  # one disk wholly over the hole
    assert ends["learned-fill"][1] == 0 and ends["learned-fill"][0] >= 0.99  # it moved onto the band


def test_exposed_points_are_the_circle_points_on_the_target_under_no_other_disk():
    pos = np.array([[0.0, 0.0], [0.1, 0.0], [2.0, 2.0]])  # two overlapping disks on the box, one far off it
    e = exposed_points(pos, 0.08, BOX)
    assert e.shape == (3, POINTS) and not e[2].any()
    assert 0 < e[0].sum() < POINTS and e[0].sum() == e[1].sum()  # each hides the same arc of the other
    assert np.allclose(area_gradient(pos, 0.08, BOX)[:2].sum(0), 0.0, atol=1e-12)  # pushed apart, symmetrically
