"""The diagnostics behind docs/training.md's "A westward drift" section.

python docs/scripts/drift.py over-time SCENARIO POLICY N [STEPS [FAULT]]  # share of the limit over time, peaks
python docs/scripts/drift.py ends-near SCENARIO POLICY N X,Y;X,Y... [TURN]  # UAVs nearest each point at the end

Both fly the default actor as POLICY on seeds 0..N-1, on the env's default (fast, raster) reward path, so
their shares are the raster's and their episodes are not ``eval``'s of the same seeds (``eval`` flies the exact
path). ``over-time`` prints the connected coverage's share
of the limit of the UAVs then alive at steps 30, 60, 100, 150, 200 and the last, and the episodes' mean
peak; STEPS replaces the scenario's episode length and FAULT (a ``--fault`` spec, such as
``add:step=75,at=0;0/0.08;0``) adds a fault, so a recovery can be flown on past step 150. ``ends-near`` counts, at the last step, how many live
UAVs are nearest each of the given points (the centres of a target's parts); with TURN (``quarter``: a quarter
turn counter-clockwise, ``mirror-x``: east and west swapped, ``mirror-y``: north and south swapped) the target
and the points are first so transformed, so a target that is the same after a half turn shows whether the swarm
prefers a direction.
"""

from __future__ import annotations

import sys

import numpy as np

from agents.evaluate import coverage_limit
from agents.policies import make_policy
from sandbox.cli.args import with_faults
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.scenario import Scenario

TURNS = {"quarter": np.array([[0, -1], [1, 0]]), "mirror-x": np.array([[-1, 0], [0, 1]]), "mirror-y": np.diag([1, -1])}


def turned(s: Scenario, m: np.ndarray) -> Scenario:
    """``s`` with its target and holes transformed by ``m`` (2x2) about the world's centre, the origin."""

    def ring(r):
        return tuple(tuple(float(v) for v in m @ np.asarray(p)) for p in r)

    return s.with_changes(target=ring(s.target), holes=tuple(ring(h) for h in s.holes))


def flights(s: Scenario, policy: str, n: int):
    """Per seed 0..n-1: (the connected coverage's share of the limit after each step, the live positions at the end)."""
    env = CoverageEnv(s)
    pol = make_policy(policy, env)  # built once (a checkpoint loads once); reset seeds it for each episode
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        pol.reset(env, seed=seed)
        shares = []
        for _ in range(s.max_steps):
            obs, *_ = env.step(pol.act(env, obs))
            m = env.metrics()
            shares.append(m["connected_coverage"] / coverage_limit(s, int(m["alive"])))
        yield np.array(shares), env.world.positions()[env.live_index]


def over_time(s: Scenario, policy: str, n: int) -> str:
    curves = np.array([c for c, _ in flights(s, policy, n)])
    steps = [t for t in (30, 60, 100, 150, 200) if t < s.max_steps] + [s.max_steps]
    at = " / ".join(f"{100 * curves[:, t - 1].mean():.1f}" for t in steps)
    peak, when = 100 * curves.max(axis=1).mean(), int(np.median(curves.argmax(axis=1))) + 1
    return f"{policy}: share of the limit at steps {'/'.join(map(str, steps))}: {at}%; peak {peak:.1f}% (median step {when})"


def counts_near(s: Scenario, policy: str, n: int, points: np.ndarray) -> np.ndarray:
    """The mean over seeds 0..n-1 of how many live UAVs are nearest each of ``points`` (k, 2) at the last step."""
    return np.mean(
        [
            np.bincount(np.argmin(((pos[:, None] - points[None]) ** 2).sum(-1), axis=1), minlength=len(points))
            for _, pos in flights(s, policy, n)
        ],
        axis=0,
    )


def ends_near(s: Scenario, policy: str, n: int, points: np.ndarray) -> str:
    where = ", ".join(f"({x:.2f}, {y:.2f}) {c:.1f}" for (x, y), c in zip(points, counts_near(s, policy, n, points)))
    return f"{policy}: UAVs nearest each point at step {s.max_steps}: {where}"


def main(argv: list[str]) -> int:
    if 4 <= len(argv) <= 6 and argv[0] == "over-time":
        s = load(argv[1])
        s = s.with_changes(max_steps=int(argv[4])) if len(argv) >= 5 else s
        print(over_time(with_faults(s, argv[5:]), argv[2], int(argv[3])))
        return 0
    if len(argv) in (5, 6) and argv[0] == "ends-near" and (len(argv) == 5 or argv[5] in TURNS):
        s, points = load(argv[1]), np.array([[float(v) for v in p.split(",")] for p in argv[4].split(";")])
        if len(argv) == 6:
            s, points = turned(s, TURNS[argv[5]]), points @ TURNS[argv[5]].T
        print(ends_near(s, argv[2], int(argv[3]), points))
        return 0
    print("\n".join(line for line in __doc__.splitlines() if line.startswith("python ")), file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
