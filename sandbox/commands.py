"""``check`` and ``run``: validate scenario files; run one headlessly."""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import UserError
from .scenario import Scenario, load_scenario

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"
DEFAULT_SCENARIO = SCENARIO_DIR / "default.toml"


def resolve_scenario(arg: str | None) -> Path:
    """A path, or a shipped scenario's name (``paper-exp1-n8``)."""
    if arg is None:
        return DEFAULT_SCENARIO
    p = Path(arg)
    if p.exists() or p.suffix == ".toml" or "/" in arg:
        return p
    named = SCENARIO_DIR / f"{arg}.toml"
    if named.exists():
        return named
    names = ", ".join(sorted(q.stem for q in SCENARIO_DIR.glob("*.toml")))
    raise UserError(f"{arg}: no such scenario file or shipped scenario (shipped: {names})")


def load(arg: str | None) -> Scenario:
    return load_scenario(resolve_scenario(arg))


def configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario TOML files (or shipped names)")


def run_check(args: argparse.Namespace) -> int:
    bad = 0
    for f in args.files:
        try:
            s = load(f)
        except UserError as exc:
            print(f"FAIL {exc}")
            bad += 1
        else:
            print(f"ok   {resolve_scenario(f)}: {s.summary()}")
    return 1 if bad else 0


def configure_run(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file or name (default: default)")
    p.add_argument("--policy", default="lloyd", help="learned, lloyd, random or idle (default: lloyd)")
    p.add_argument("--actor", default=None, help="checkpoint for --policy learned")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=None, help="steps to run (default: the scenario's max_steps)")
    p.add_argument("--exact", action="store_true", help="use the exact shapely reward path")


def run_run(args: argparse.Namespace) -> int:
    from agents.policies import make_policy

    from .env import CoverageEnv

    scenario = load(args.scenario)
    env = CoverageEnv(scenario, reward_path="exact" if args.exact else "fast")
    policy = make_policy(args.policy, env, args.actor, seed=args.seed)
    obs, _ = env.reset(seed=args.seed)
    policy.reset(env, seed=args.seed)
    steps = args.steps if args.steps is not None else scenario.max_steps
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    print(f"{scenario.name} | policy {policy.name} | seed {args.seed}")
    for t in range(steps):
        if not env.agents:
            obs, _ = env.reset()
        obs, *_ = env.step(policy.act(env, obs))
        m = env.metrics()
        if (t + 1) % 25 == 0 or t + 1 == steps:
            print(
                f"step {m['step']:4d}  connected coverage {100 * m['connected_coverage']:5.1f}%  "
                f"total {100 * m['total_coverage']:5.1f}%  components {m['components']}  "
                f"alive {m['alive']}  collisions {m['collisions']}"
            )
    return 0
