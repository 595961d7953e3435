"""``eval``: run a policy over seeded episodes and print the paper's figures (``agents.evaluate``)."""

from __future__ import annotations

import argparse

from .args import add_fault_args, add_policy_args


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    add_policy_args(p)
    p.add_argument("--episodes", type=int, default=20, help="episodes to run, 1..10000 (default: 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (>= 0); episode e uses seed+e")
    add_fault_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--fast", action="store_true", help="use the raster reward path instead of the exact one")


def run(args: argparse.Namespace) -> int:
    import json

    from agents.evaluate import evaluate, format_report, shown_path

    from ..core.catalog import load, resolve_scenario
    from .args import with_faults, with_kills

    name = args.scenario if args.scenario is not None else "default"
    scenario = with_kills(with_faults(load(name), args.fault), args.kill)
    from agents.policies import default_policy

    result = evaluate(
        scenario,
        args.policy or default_policy(),
        actor=args.actor,
        episodes=args.episodes,
        seed=args.seed,
        reward_path="fast" if args.fast else "exact",
        source=shown_path(resolve_scenario(name)),
    )
    print(json.dumps(result) if args.json else format_report(result))
    return 0
