"""The probes behind docs/training.md's "Finishing the placement by gradient ascent".

python docs/scripts/polish_probe.py ascent N     # learned-sym's 8 + 4 end states, then free gradient ascent
python docs/scripts/polish_probe.py added N C..  # the gradient times C added to learned-sym's thrust
python docs/scripts/polish_probe.py pulses N     # the gradient's goals flown by lloyd-fine's pulses from step 110/125
python docs/scripts/polish_probe.py rest N FILES...    # learned-sym's mean speed and asked-for thrust every 20 steps
python docs/scripts/polish_probe.py starts N FILES...  # learned-polish's share of the limit, and the step it polishes from

Each flies ``paper-exp1-n8`` with 4 UAVs added at step 75 (the README's 8 + 4 recovery) on seeds 0..N-1, on the
exact reward path as ``eval`` does (so its seeds are ``eval --seed 0``'s episodes), and
prints the final connected coverage's share of the limit per seed; ``rest`` and ``starts`` fly the 8 + 4 recovery
and then each of FILES. ``ascent`` then moves the end positions up
:func:`agents.polish.area_gradient` with no dynamics (a step of 0.05 grown by a fifth on each gain of area and
halved on each loss, until it is under 1e-4 or 400 steps) and prints the share the positions reach.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import shapely

from agents.evaluate import coverage_limit
from agents.learned import LearnedPolicy
from agents.links import LinkKeptPolicy
from agents.lloyd import LloydPolicy
from agents.policies import make_policy
from agents.polish import area_gradient
from agents.symmetric import SymmetricPolicy
from sandbox.cli.args import with_faults
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv

FAULT = "add:step=75,at=0;0/0.08;0/0;0.08/0.08;0.08"


def share(env: CoverageEnv, s) -> float:
    m = env.metrics()
    return m["connected_coverage"] / coverage_limit(s, int(m["alive"]))


def fly(s, policy, n: int):
    """Per seed: the env at the end of the flight (reused: read it before the next seed)."""
    env = CoverageEnv(s, reward_path="exact")
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        policy.reset(env, seed=seed)
        for _ in range(s.max_steps):
            obs, *_ = env.step(policy.act(env, obs))
        yield env


def covered(pos: np.ndarray, r: float, target) -> float:
    return shapely.union_all(shapely.buffer(shapely.points(pos), r, quad_segs=32)).intersection(target).area


def ascent(s, n: int) -> None:
    r = s.coverage_radius
    for seed, env in enumerate(fly(s, make_policy("learned-sym", CoverageEnv(s)), n)):
        pos, target = env.world.positions()[env.live_index], env.target
        best, step = covered(pos, r, target), 0.05
        for _ in range(400):
            trial = pos + step * area_gradient(pos, r, target)
            area = covered(trial, r, target)
            pos, best, step = (trial, area, step * 1.2) if area > best else (pos, best, step * 0.5)
            if step < 1e-4:
                break
        print(f"seed {seed}: flown {100 * share(env, s):.1f}%, ascent {100 * best / target.area:.1f}% of the limit")


class Added:
    """learned-sym's thrust plus ``c`` times the area gradient over r, capped at full thrust (links kept after)."""

    def __init__(self, c: float) -> None:
        self.c, self.sym = c, SymmetricPolicy(LearnedPolicy.from_checkpoint(None))

    def reset(self, env, seed=None):
        pass

    def act(self, env, obs):
        acts, r = self.sym.act(env, obs), env.scenario.coverage_radius
        grad = area_gradient(env.world.positions()[env.live_index], r, env.target) / r
        out = {}
        for k, g in enumerate(env.live_index.tolist()):
            if (a := f"uav_{g}") in acts:
                t = np.asarray(acts[a], float) + self.c * grad[k]
                out[a] = (t / max(1.0, np.linalg.norm(t))).astype(np.float32)
        return out


class Pulses(LloydPolicy):
    """lloyd-fine's pulses and link rule aimed at ``p + 0.3 dA/dp`` from step ``at`` on; learned-sym before."""

    def __init__(self, at: int, env: CoverageEnv) -> None:
        super().__init__(fine=True)
        self.at, self.sym = at, make_policy("learned-sym", env)

    def reset(self, env, seed=None):
        super().reset(env, seed)
        self.sym.reset(env, seed)
        self.t = 0

    def goals(self, env, st=None):
        st = st or env.state_arrays()
        pos = st["positions"][st["live_index"]]
        return pos + 0.3 * area_gradient(pos, env.scenario.coverage_radius, env.target), np.ones(len(pos), bool)

    def act(self, env, obs):
        self.t += 1
        return super().act(env, obs) if self.t > self.at else self.sym.act(env, obs)


def rest(s, n: int) -> list[str]:
    """Per seed, every 20 steps from step 20: the share of the limit, the live UAVs' mean speed and the mean
    thrust learned-sym's actor asks for (before its links are kept)."""
    env = CoverageEnv(s, reward_path="exact")
    policy = make_policy("learned-sym", env)
    lines = []
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        policy.reset(env, seed=seed)
        row = []
        for t in range(s.max_steps):
            if t and t % 20 == 0:
                asked = policy.inner.flown_thrust(np.stack([obs[a] for a in env.agents if a in obs]))
                speed = np.linalg.norm(env.world.state()[1][env.live_index], axis=1).mean()
                row.append(
                    f"{t}: {100 * share(env, s):.0f}% v {speed:.2f} u {np.linalg.norm(asked, axis=1).mean():.2f}"
                )
            obs, *_ = env.step(policy.act(env, obs))
        lines.append(f"seed {seed}: " + ", ".join(row))
    return lines


def starts(s, n: int) -> str:
    """learned-polish's mean share of the limit over seeds 0..n-1 and, per seed, the step it starts to polish."""
    env = CoverageEnv(s, reward_path="exact")
    policy, shares, first = make_policy("learned-polish", env), [], []
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        policy.reset(env, seed=seed)
        began = None
        for t in range(s.max_steps):
            obs, *_ = env.step(policy.act(env, obs))
            began = t if began is None and policy.polishing else began
        shares.append(share(env, s))
        first.append("-" if began is None else str(began))
    return f"{100 * np.mean(shares):.1f}%, polishing from steps {' '.join(first)}"


def main(argv: list[str]) -> int:
    s = with_faults(load("paper-exp1-n8"), [FAULT])
    if len(argv) >= 2 and argv[0] in ("rest", "starts"):
        for name, cell in [("8 + 4", s)] + [(Path(f).stem, load(f)) for f in argv[2:]]:
            if argv[0] == "rest":
                print("\n".join(f"{name} {line}" for line in rest(cell, int(argv[1]))))
            else:
                print(f"{name}: {starts(cell, int(argv[1]))}")
        return 0
    if len(argv) == 2 and argv[0] == "ascent":
        ascent(s, int(argv[1]))
        return 0
    if len(argv) >= 3 and argv[0] == "added":
        for c in map(float, argv[2:]):
            shares = [share(e, s) for e in fly(s, LinkKeptPolicy(Added(c), "learned-sym"), int(argv[1]))]
            print(f"added {c:g}: {100 * np.mean(shares):.1f}% ({' '.join(f'{100 * x:.1f}' for x in shares)})")
        return 0
    if len(argv) == 2 and argv[0] == "pulses":
        for at in (110, 125):
            shares = [share(e, s) for e in fly(s, Pulses(at, CoverageEnv(s)), int(argv[1]))]
            print(f"pulses from step {at}: {100 * np.mean(shares):.1f}% ({' '.join(f'{100 * x:.1f}' for x in shares)})")
        return 0
    print("\n".join(line for line in __doc__.splitlines() if line.startswith("python ")), file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
