"""``run``: a headless run of one episode that prints coverage every 25 steps."""

from __future__ import annotations

import argparse

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_fault_args, add_policy_args, policy_factory, with_faults, with_kills


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file or name (default: default)")
    add_policy_args(p, default="lloyd")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=None, help="steps to run (default and most: the scenario's max_steps)")
    add_fault_args(p)
    p.add_argument("--exact", action="store_true", help="use the exact shapely reward path")


def run(args: argparse.Namespace) -> int:
    from ..core.env import CoverageEnv

    scenario = with_kills(with_faults(load(args.scenario), args.fault), args.kill)
    steps = args.steps if args.steps is not None else scenario.max_steps
    if not 1 <= steps <= scenario.max_steps:
        raise UserError(f"--steps: must be in 1..{scenario.max_steps} (the episode length), got {steps}")
    env = CoverageEnv(scenario, reward_path="exact" if args.exact else "fast")
    make = policy_factory(args.policy, args.actor, seed=args.seed)
    obs, _ = env.reset(seed=args.seed)
    policy = make(env)
    policy.reset(env, seed=args.seed)
    print(f"{scenario.name} | policy {policy.name} | seed {args.seed}")
    for t in range(steps):
        obs, *_ = env.step(policy.act(env, obs))
        m = env.metrics()
        if (t + 1) % 25 == 0 or t + 1 == steps or not env.agents:
            print(
                f"step {m['step']:4d}  connected coverage {100 * m['connected_coverage']:5.1f}%  "
                f"total {100 * m['total_coverage']:5.1f}%  components {m['components']}  "
                f"alive {m['alive']}  collisions {m['collisions']}"
            )
        if not env.agents:
            print("episode over: " + ("every UAV is dead" if m["alive"] == 0 else f"{m['step']} steps"))
            break
    return 0
