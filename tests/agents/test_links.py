"""``learned-links``: an actor's thrust kept within its spanning-tree links (agents/links.py)."""

import numpy as np

from agents.links import LinkKeptPolicy, keep_links
from agents.lloyd import link_margin, predicted, spanning_forest, step_model
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.graph import comm_graph

MODEL = step_model(0.1)


def test_kept_thrust_holds_every_tree_link_and_leaves_safe_ones_alone():
    rng = np.random.default_rng(3)
    rc = 0.5
    for _ in range(30):
        pos = np.cumsum(rng.uniform(-0.3, 0.3, (6, 2)), axis=0)  # a loose chain, some links near the range
        vel = rng.uniform(-0.3, 0.3, (6, 2))
        labels = comm_graph(pos, rc).labels
        order, parent = spanning_forest(pos, rc, labels)
        thrust = rng.uniform(-1, 1, (6, 2))
        kept = keep_links(pos, vel, labels, thrust, rc, MODEL)
        nxt, rest = predicted(pos, vel, kept, MODEL)
        own_n, own_r = predicted(pos, vel, thrust, MODEL)
        for i in order.tolist():
            j = parent[i]
            if j < 0:
                assert np.array_equal(kept[i], thrust[i])  # a root flies its own thrust
                continue
            held = max(np.hypot(*(own_n[i] - nxt[j])), np.hypot(*(own_r[i] - rest[j])))
            if held <= rc - link_margin(rc):
                assert np.array_equal(kept[i], thrust[i])  # its own thrust keeps the link: flown as asked
            before = np.hypot(*(pos[i] + MODEL[4] * vel[i] - pos[j] - MODEL[4] * vel[j]))
            if before <= rc - link_margin(rc):  # the link held at rest before the step: it holds after it
                assert np.hypot(*(nxt[i] - nxt[j])) <= rc - link_margin(rc) + 1e-9
                assert np.hypot(*(rest[i] - rest[j])) <= rc - link_margin(rc) + 1e-9


class Scatter:
    """Every UAV at full thrust away from the swarm's centroid: a swarm that falls apart on its own."""

    name = "scatter"

    def reset(self, env, seed=None):
        pass

    def act(self, env, obs):
        st = env.state_arrays()
        pos = st["positions"][st["live_index"]]
        away = pos - pos.mean(axis=0)
        away /= np.maximum(np.hypot(*away.T), 1e-9)[:, None]
        return {f"uav_{g}": away[k].astype(np.float32) for k, g in enumerate(st["live_index"].tolist())}


def test_a_swarm_that_scatters_on_its_own_stays_one_component_with_its_links_kept():
    def components(policy):
        grid = tuple((0.15 * (k % 4) - 0.2, 0.15 * (k // 4)) for k in range(8))  # 8 UAVs 0.15 apart
        env = CoverageEnv(load("default").with_changes(spawn=grid))
        obs, _ = env.reset(seed=0)
        policy.reset(env, seed=0)
        assert env.metrics()["components"] == 1
        out = []
        for _ in range(60):
            obs, *_ = env.step(policy.act(env, obs))
            out.append(env.metrics()["components"])
        return np.array(out)

    assert components(Scatter()).max() > 1  # left alone it splits
    assert (components(LinkKeptPolicy(Scatter())) == 1).all()  # kept, it stays one group every step
