"""How much an actor's flown thrust depends on one block of its observation: fly it, then zero the block.

python docs/scripts/ablate.py ACTOR SCENARIO [SEED]

Flies ACTOR as the ``learned`` policy does (its softmax read as a thrust, no noise) for one episode of
SCENARIO on the exact path, seed SEED (default 0), keeping every live UAV's observation of every step. For
each block of the observation the actor reads (``OBS_LAYOUT`` names), it prints the share of rows where the
block is not all zero and the mean length of the change in thrust when the block is zeroed, beside the
mean thrust length: what the actor does with that input on the states it flies into.
"""

from __future__ import annotations

import sys

import numpy as np
import torch

from agents.checkpoint import load_actor
from agents.learned import LearnedPolicy
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_LAYOUT, OBS_SLICES


def observations(actor, scenario: str, seed: int) -> np.ndarray:
    """(rows, OBS_SIZE) every live UAV's observation at every step of one episode flown by ``actor``."""
    env, policy = CoverageEnv(load(scenario), reward_path="exact"), LearnedPolicy(actor)
    obs, _ = env.reset(seed=seed)
    rows = []
    while env.agents:
        rows.append(np.stack([obs[a] for a in env.agents]).astype(np.float32))
        obs, *_ = env.step(policy.act(env, obs))
    return np.concatenate(rows)


def effects(actor, rows: np.ndarray) -> list[tuple[str, float, float]]:
    """(block, share of rows where it is not all zero, mean |thrust change| when it is zeroed) per block."""
    with torch.no_grad():
        base = actor.thrust(torch.from_numpy(rows))
        out = []
        for name, _ in OBS_LAYOUT:
            cols = OBS_SLICES[name]
            if cols.stop > actor.obs_size:
                break
            cut = rows.copy()
            cut[:, cols] = 0.0
            change = (actor.thrust(torch.from_numpy(cut)) - base).norm(dim=1).mean()
            out.append((name, float((rows[:, cols] != 0).any(axis=1).mean()), float(change)))
    return out


def main(argv: list[str]) -> int:
    if len(argv) not in (2, 3) or (len(argv) == 3 and not argv[2].isdigit()):
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    actor, _ = load_actor(argv[0])
    torch.set_num_threads(1)
    rows = observations(actor, argv[1], int(argv[2]) if len(argv) == 3 else 0)
    with torch.no_grad():
        mean = float(actor.thrust(torch.from_numpy(rows)).norm(dim=1).mean())
    print(f"{argv[0]} on {argv[1]}: {len(rows)} rows, mean thrust length {mean:.4f}")
    for name, share, change in effects(actor, rows):
        print(f"  {name:16s} non-zero in {100 * share:5.1f}% of rows; zeroed, the thrust moves {change:.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
