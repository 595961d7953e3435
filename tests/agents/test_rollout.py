"""Training episodes in fixed slots: UAVs that join mid-episode take free slots and are flown and paid."""

import numpy as np

from agents.mappo import MAPPO
from agents.rollout import MAX_ADDED, Episode
from agents.vec_rollout import collect
from sandbox import CoverageEnv, load_scenario
from tests.helpers import ROOT

N4 = ROOT / "scenarios" / "paper-exp1-n4.toml"


def _rollout(slots, add_prob, seed=3, algo=None):
    rng = np.random.default_rng(seed)
    ep = Episode(CoverageEnv(load_scenario(N4)), rng, slots, 0.0, "eq9", add_prob)
    roll = collect([ep], (algo or MAPPO((8,), dist="categorical")).act, rng)
    return ep, roll


def test_added_uavs_take_the_free_slots_from_their_step_on():
    ep, roll = _rollout(4 + MAX_ADDED, 1.0)
    k, t = ep.add_count, ep.add_step
    assert 1 <= k <= MAX_ADDED and 20 <= t < 130
    live = roll.alive[:, 0].sum(-1)
    assert (live[:t] == 4).all() and (live[t:] == 4 + k).all()
    assert (roll.alive[t:, 0, 4 : 4 + k] == 1).all() and (roll.alive[:, 0, 4 + k :] == 0).all()
    assert (roll.rew[t:, 0, 4 : 4 + k] != 0).any()  # the newcomers are paid (Eq. 9) once they fly
    assert len(ep.env.possible_agents) == 4 + k


def test_no_free_slot_no_addition():
    ep, roll = _rollout(4, 1.0)
    assert ep.add_count == 0 and (roll.alive[:, 0].sum(-1) == 4).all()
    assert ep.env.possible_agents == [f"uav_{i}" for i in range(4)]


def test_keep_links_flies_the_asked_thrust_through_the_link_rule():
    """Weights that push 8 UAVs apart split them when flown as asked; with ``keep_links`` they stay one group,
    and a group that holds as asked is flown exactly as asked."""
    from agents.rollout import thrust_to_weights

    grid = tuple((0.15 * (k % 4) - 0.2, 0.15 * (k // 4)) for k in range(8))
    scenario = load_scenario(ROOT / "scenarios" / "default.toml").with_changes(spawn=grid)

    def fly(keep, outward):
        ep = Episode(CoverageEnv(scenario), np.random.default_rng(0), 8, 0.0, keep_links=keep)
        parts = []
        for _ in range(60):
            ep.observe()
            pos = ep.env.world.state()[0]
            away = pos - pos.mean(axis=0) if outward else np.tile([0.3, 0.0], (8, 1))
            away /= np.maximum(np.hypot(*away.T), 1e-9)[:, None] / (1.0 if outward else 0.3)
            ep.step(thrust_to_weights(away))
            parts.append(ep.env.metrics()["components"])
        return np.array(parts), ep.env.world.state()[0]

    assert fly(False, True)[0].max() > 1
    assert (fly(True, True)[0] == 1).all()
    plain, kept = fly(False, False), fly(True, False)  # all drift east together: nothing to keep
    assert np.array_equal(plain[1], kept[1])


def test_compact_keep_links_holds_each_link_within_3r_as_learned_compact_flies():
    from agents.lloyd import longest_link
    from agents.rollout import thrust_to_weights

    grid = tuple((0.15 * (k % 4) - 0.2, 0.15 * (k // 4)) for k in range(8))
    scenario = load_scenario(ROOT / "scenarios" / "default.toml").with_changes(spawn=grid)  # r 0.12, range 0.5

    def longest(compact):
        ep = Episode(CoverageEnv(scenario), np.random.default_rng(0), 8, 0.0, keep_links=True, compact=compact)
        out = []
        for _ in range(60):
            ep.observe()
            pos = ep.env.world.state()[0]
            away = pos - pos.mean(axis=0)
            ep.step(thrust_to_weights(away / np.maximum(np.hypot(*away.T), 1e-9)[:, None]))
            out.append(longest_link(ep.env.world.state()[0]))
        return np.array(out)

    assert longest(False)[-10:].min() > 0.45 and longest(True).max() <= 0.36 + 0.005


def test_compact_links_without_keep_links_is_refused_and_a_compact_run_says_so_in_its_meta(tmp_path, capsys):
    from agents.checkpoint import load_actor
    from sandbox.cli import main
    from tests.helpers import refused_train

    refused_train(tmp_path, capsys, ["--algo", "mappo", "--compact-links"], "--compact-links: holds the links")
    out = tmp_path / "run"
    argv = ["train", "paper-exp1-n4", "--algo", "mappo", "--episodes", "1", "--no-progress", "--out", str(out)]
    assert main([*argv, "--keep-links", "--compact-links"]) == 0
    _, meta = load_actor(out / "actor.pt")
    assert meta["mix"]["links_kept"] is True and meta["mix"]["links_compact"] is True
