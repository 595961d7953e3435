"""``drill``: a failure-injection campaign: N seeded trials of a scenario's faults, policies side by side.

``python main.py drill SCENARIO [--policy P[,P2,...]] [--fault SPEC ...]
[--kill STEP:NAMES ...] [--trials N] [--seed S] [--workers K]
[--engine local|ray] [--ray-address ADDR] [--recover-to 0.9] [--within 50]
[--json] [--out DIR]``

Trial ``i`` uses seed ``S + i`` for every policy; the same seed gives the same
figures whatever ``--workers`` and ``--engine``. ``--out`` writes
``trials.csv`` (one row per trial and policy), ``summary.json`` and
``recovery-times.png`` (histograms per policy). ``--bench`` runs the
campaign twice, in one process and on the chosen engine, and prints the wall
time and trials/s of both, their ratio, and whether the summaries agree.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import time
from pathlib import Path
from typing import Any

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_fault_args, check_seed, with_faults, with_kills

MAX_TRIALS = 1_000_000


def configure(p: argparse.ArgumentParser) -> None:
    from ..drill import ENGINES

    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    p.add_argument("--policy", default="lloyd", help="one policy or several, comma-separated (default: lloyd)")
    p.add_argument("--actor", default=None, metavar="PATH", help="checkpoint for the learned policy")
    add_fault_args(p)
    p.add_argument("--trials", type=int, default=100, help="trials per policy (default 100)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first trial; trial i uses seed + i")
    p.add_argument("--workers", type=int, default=None, help="processes of the local engine (default: CPU count)")
    p.add_argument("--engine", default="local", choices=ENGINES, help="local process pool (default) or Ray")
    p.add_argument("--ray-address", default=None, metavar="ADDR", help="join this Ray cluster (default: start one)")
    p.add_argument("--recover-to", type=float, default=0.9, help="fraction of the pre-fault level (default 0.9)")
    p.add_argument("--within", type=int, default=50, help="steps a trial has to recover to succeed (default 50)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--out", default=None, metavar="DIR", help="write trials.csv, summary.json and plots here")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--bench",
        action="store_true",
        help="speed: run the campaign in one process, then on the chosen engine and workers; print both and the ratio",
    )


def run(args: argparse.Namespace) -> int:
    from agents.policies import POLICIES, actor_for, check_actor, make_policy

    from ..drill import Trial, default_workers, format_table, has_faults, summarize

    scenario = with_kills(with_faults(load(args.scenario), args.fault), args.kill)
    policies = [p.strip() for p in args.policy.split(",") if p.strip()]
    for name in policies:
        if name not in POLICIES:
            raise UserError(f"--policy: unknown policy {name!r} (choose from {', '.join(POLICIES)})")
    if not policies or len(set(policies)) != len(policies):
        raise UserError(f"--policy: name each policy once, got {args.policy!r}")
    check_actor(policies, args.actor)
    if not 1 <= args.trials <= MAX_TRIALS:
        raise UserError(f"--trials: must be in 1..{MAX_TRIALS}, got {args.trials}")
    check_seed(args.seed)
    if args.seed + args.trials > 2**32:
        raise UserError(
            f"--seed: trials use seeds up to seed + trials - 1, which must stay below 2**32, got {args.seed}"
        )
    workers = default_workers() if args.workers is None else args.workers
    if not 1 <= workers <= 256:
        raise UserError(f"--workers: must be in 1..256, got {workers}")
    if not 0.0 < args.recover_to <= 1.0:
        raise UserError(f"--recover-to: must be in (0, 1], got {args.recover_to}")
    if not 1 <= args.within <= scenario.max_steps:
        raise UserError(f"--within: must be in 1..{scenario.max_steps} (the episode length), got {args.within}")
    if not has_faults(scenario):
        raise UserError(f"{scenario.source}: no fault to drill: add [[events]]/[[faults]], --fault or --kill")
    if args.bench and args.out is not None:
        raise UserError("--bench: measures speed and writes nothing; drop --out")
    out = _out_dir(args.out)
    if args.engine == "ray":
        _check_ray()

    trials = [
        Trial(scenario, name, actor_for(name, args.actor), args.seed + i, args.recover_to,
              args.within, make_policy, keep_series=i == 0)
        for i in range(args.trials)
        for name in policies
    ]  # fmt: skip
    quiet = args.quiet or args.json

    def summary_of(rows: list[dict[str, Any]]) -> dict[str, Any]:
        return {
            "scenario": scenario.name,
            "trials": args.trials,
            "seed": args.seed,
            "recover_to": args.recover_to,
            "within": args.within,
            "policies": summarize(rows, policies),
        }

    if args.bench:
        one = _campaign(trials, "local", 1, None, quiet, "1 process")
        many = _campaign(trials, args.engine, workers, args.ray_address, quiet, f"{args.engine}, {workers} workers")
        _speed_report(one, many, summary_of, args, workers)
        return 0
    rows, took = _campaign(trials, args.engine, workers, args.ray_address, quiet, "drill")
    summary = summary_of(rows)
    if out is not None:
        _write(out, rows, summary)
    if args.json:
        print(json.dumps(summary))
    else:
        title = (
            f"{scenario.name}: {args.trials} trials x {len(policies)} policies, seeds {args.seed}.."
            f"{args.seed + args.trials - 1}; success = back to {100 * args.recover_to:g}% within {args.within} steps"
        )
        print(format_table(summary["policies"], title))
        rate = len(trials) / took if took > 0 else float("inf")
        print(f"{len(trials)} trials in {took:.1f} s ({rate:.1f} trials/s, engine {args.engine}, {workers} workers)")
        if out is not None:
            print(f"wrote {out}/: trials.csv, summary.json, recovery-times.png, one trial's plot per policy")
    return 0


def _campaign(
    trials: list[Any], engine: str, workers: int, address: str | None, quiet: bool, label: str
) -> tuple[list[dict[str, Any]], float]:
    """Every trial's row, in order, and the wall time it took (engine start included)."""
    from tqdm import tqdm

    from ..drill import run_trials

    rows = []
    t0 = time.perf_counter()
    bar = tqdm(total=len(trials), desc=label, unit="trial", disable=quiet, leave=False)
    try:
        for row in run_trials(trials, engine, workers, address):
            rows.append(row)
            bar.update(1)
    finally:
        bar.close()
    return rows, time.perf_counter() - t0


def _speed_report(one: tuple, many: tuple, summary_of: Any, args: argparse.Namespace, workers: int) -> None:
    """``--bench``: both runs' wall time and trials/s, the ratio, and whether their summaries agree."""
    (rows1, t1), (rows_k, t_k) = one, many
    same = summary_of(rows1) == summary_of(rows_k)
    n = len(rows1)
    figures = {
        "trials": n,
        "one_process_s": t1,
        "one_process_trials_per_s": n / t1,
        "engine": args.engine,
        "workers": workers,
        "engine_s": t_k,
        "engine_trials_per_s": n / t_k,
        "speedup": t1 / t_k,
        "same_summary": same,
    }
    if args.json:
        print(json.dumps(figures))
        return
    print(f"{n} trials ({args.trials} per policy), {args.scenario or 'default'}, wall time:")
    for label, t in (("local, 1 process", t1), (f"{args.engine}, {workers} workers", t_k)):
        print(f"  {label:<24s}{t:8.1f} s  {n / t:6.2f} trials/s  {t1 / t:.2f}x")
    print(f"summaries identical: {'yes' if same else 'NO'}")


def _out_dir(arg: str | None) -> Path | None:
    if arg is None:
        return None
    out = Path(arg)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {arg!r} is a file, not a folder")
    parent = out if out.exists() else out.parent
    if not parent.is_dir():
        raise UserError(f"--out: folder {str(parent)!r} does not exist")
    return out


def _check_ray() -> None:
    import importlib.util

    if importlib.util.find_spec("ray") is None:
        raise UserError("--engine ray: Ray is not installed (make ray, or pip install -r requirements-ray.txt)")


def _write(out: Path, rows: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    from ..core.recovery import METRICS
    from ..files import atomic_write_bytes
    from ..plots import recovery_histograms, recovery_plot

    out.mkdir(exist_ok=True)
    buf = io.StringIO()
    cols = ["policy", "seed", "success", *METRICS, "collisions"]
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow(["" if r[c] is None else r[c] for c in cols])
    atomic_write_bytes(out / "trials.csv", buf.getvalue().encode())
    atomic_write_bytes(out / "summary.json", (json.dumps(summary, indent=2) + "\n").encode())
    recovery_histograms(out / "recovery-times.png", rows, list(summary["policies"]), summary["within"])
    for r in rows:  # the first trial of each policy, step by step
        if "coverage" in r:
            step, took = r["fault_step"], r["time_to_recover"]
            recovery_plot(
                out / f"trial-{r['policy']}-seed{r['seed']}.png", r["coverage"], r["lambda2"],
                marks=[(step, "first fault")] if step is not None else [],
                recovered_at=step + took if step is not None and took is not None else None,
                title=f"{summary['scenario']} | {r['policy']} | seed {r['seed']}",
            )  # fmt: skip
