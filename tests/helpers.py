"""What several test modules share: paths, the shipped scenarios, a session with a named policy, a tiny MAPPO run,
its CSV logs."""

import csv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))


def session(scenario="default", policy="lloyd", seed=0, actor=None, **kwargs):
    """A :class:`Session` flying ``agents.policies.make_policy(policy)`` (what the CLI wires in)."""
    from agents.policies import make_policy
    from sandbox.session import Session

    return Session.from_scenario(
        scenario, policy=lambda env: make_policy(policy, env, actor, seed=seed), seed=seed, **kwargs
    )


def mappo_cfg(episodes, **kw):
    """A tiny MAPPO :class:`TrainConfig` on ``paper-exp1-n4`` (16 x 16, 2 envs, failures and random targets)."""
    from agents.config import TrainConfig

    base = dict(scenarios=["paper-exp1-n4"], episodes=episodes, hidden=(16, 16), envs=2, epochs=2, minibatches=2)
    base.update(failure_prob=0.5, random_targets=0.5, snapshots=())
    return TrainConfig.for_algo("mappo", **{**base, **kw})


def read_log(path):
    """The rows of a run's CSV log (``log.csv``, ``updates.csv``, ``eval.csv``) as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def refused_train(tmp_path, capsys, extra, needle):
    """``train`` with options ``extra`` on a tiny run stops with status 2, one line starting with
    ``error: needle``, and leaves no output folder."""
    from sandbox.cli import main

    base = ["train", "paper-exp1-n4", "--episodes", "2", "--no-progress", "--out", str(tmp_path / "x")]
    rc = main([*base, *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith(f"error: {needle}") and "\n" not in err, err
    assert not (tmp_path / "x").exists()


def view_of_live_swarm(env, view):
    """``view`` (``gap_view`` or ``open_view``) of ``env``'s live swarm as the env holds it, and the env's
    observations of it, one row per live agent: (want, got)."""
    import numpy as np

    obs = env.observe_all()
    s = env.state_arrays()
    pos = s["positions"][s["live_index"]] - env.target_offset
    want = view(pos, env.graph.labels, env._gap_points, env.scenario.coverage_radius, env._gap_area)
    return want, np.stack([obs[a] for a in env.agents])


def pinched(poly, r):
    """Whether a disk of radius 1.05r cannot pass everywhere inside: the target shrunk by it is empty or in pieces."""
    core = poly.buffer(-1.05 * r)
    return core.is_empty or core.geom_type != "Polygon"
