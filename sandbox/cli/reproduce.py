"""``reproduce``: train and evaluate the paper's experiments 1-3 from scratch; write DIR/results.md and plots."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--episodes", type=int, default=None, help="training episodes per scenario and seed (default 2000)")
    p.add_argument("--seeds", type=int, default=None, help="training seeds per scenario (default 3)")
    p.add_argument("--eval-episodes", type=int, default=None, help="seeded evaluation episodes per actor (default 20)")
    p.add_argument("--out", type=Path, default=Path("reproduce"), help="output folder (default ./reproduce)")
    p.add_argument("--algo", choices=("mappo", "maddpg"), default="mappo", help="learner (default mappo)")
    p.add_argument(
        "--reward",
        choices=("eq9", "difference"),
        default="difference",
        help="MAPPO's training reward (default difference; the figures are always Eq. 9's coverage)",
    )
    p.add_argument(
        "--experiments", default="1,2,3", help="which of the paper's experiments, comma-separated (default 1,2,3)"
    )
    p.add_argument(
        "--workers", type=int, default=1, help="processes training at once, one (scenario, seed) each (default 1)"
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the runs already in DIR/runs: an interrupted one continues, a finished one is not retrained",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a few-minute smoke version (16 episodes, 1 seed, tiny networks, 2 evaluation episodes, fast path)",
    )


def run(args: argparse.Namespace) -> int:
    import signal
    from dataclasses import replace

    from agents.reproduce import EXPERIMENTS, Plan, Stopped
    from agents.reproduce import run as reproduce

    from ..core.errors import UserError

    plan = Plan.quick() if args.quick else Plan()
    given = {"episodes": args.episodes, "seeds": args.seeds, "eval_episodes": args.eval_episodes}
    for key, value in given.items():
        if value is not None and not 1 <= value <= 1_000_000:
            raise UserError(f"--{key.replace('_', '-')}: must be an integer in 1..1000000, got {value}")
    plan = replace(plan, algo=args.algo, reward=args.reward, **{k: v for k, v in given.items() if v is not None})
    try:
        exps = tuple(sorted({int(e) for e in args.experiments.split(",") if e.strip()}))
    except ValueError:
        raise UserError(f"--experiments: expected numbers from 1, 2, 3, got {args.experiments!r}") from None
    if not exps or any(e not in EXPERIMENTS for e in exps):
        raise UserError(f"--experiments: expected numbers from 1, 2, 3, got {args.experiments!r}")
    if not 1 <= args.workers <= 64:
        raise UserError(f"--workers: must be an integer in 1..64, got {args.workers}")
    try:
        reproduce(plan, args.out, exps, workers=args.workers, resume=args.resume)
    except Stopped as exc:
        signum, folder = exc.args
        name = signal.Signals(signum).name
        print(f"{name} stopped the run in {folder} (its state is saved); continue with --resume", file=sys.stderr)
        return 128 + signum
    print(f"wrote {args.out / 'results.md'}")
    return 0
