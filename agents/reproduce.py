"""``python main.py reproduce``: the paper's experiments 1-3 trained from scratch, evaluated, tabled beside the paper.

For every scenario of an experiment and every seed, an actor is trained from
scratch (MAPPO by default; no demonstrations, no teacher) on that scenario
alone, as the paper trains each setting, then flown deterministically over
seeded evaluation episodes; ``lloyd`` and ``lloyd-fine`` fly the same seeds.
``results.md`` puts the figures beside the paper's, ``results.json`` holds
them all, ``exp1.png`` .. ``exp3.png`` draw them and ``curves.png`` the
training curves.

How the paper's measures are read: experiment 1's "coverage rate" is the
connected coverage of the target at the end of an episode (17.1/24.2/32.3%
at 5k episodes lie below the limits of 36/54/72%). Experiments 2 and 3 report
a "max coverage rate" the paper does not define (90-96% for 6 UAVs whose
disks can cover at most 54% of the 0.5 x 1 target); we read it as the
connected coverage as a share of the coverage limit ``min(1, N pi r^2 / area)``
and print both figures for every row.
"""

from __future__ import annotations

import io
import json
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .config import TrainConfig

#: experiment -> (scenario, the paper's figure in percent, what that figure is)
EXPERIMENTS: dict[int, list[tuple[str, float]]] = {
    1: [("paper-exp1-n4", 17.1), ("paper-exp1-n6", 24.2), ("paper-exp1-n8", 32.3)],
    2: [("paper-exp2-0.5x1", 90.3), ("paper-exp2-0.75x1", 93.1), ("paper-exp2-1x1", 95.9)],
    3: [("paper-exp3-r0.35", 40.7), ("paper-exp3-r0.5", 49.1), ("paper-exp3-r1.0", 93.9)],
}
PAPER_MEASURE = {
    1: "coverage rate at 5k episodes (read: connected coverage of the target)",
    2: "max coverage rate at 3k episodes (read: connected coverage as a share of the limit)",
    3: "max coverage rate at 2k episodes (read: connected coverage as a share of the limit)",
}
BASELINES = ("lloyd", "lloyd-fine")


@dataclass
class Plan:
    """How much to train and evaluate."""

    episodes: int = 2000
    seeds: int = 3
    eval_episodes: int = 20
    reward_path: str = "exact"
    algo: str = "mappo"
    reward: str = "difference"
    hidden: tuple[int, ...] = (64, 64)
    envs: int = 8

    @classmethod
    def quick(cls) -> Plan:
        """A few-minute smoke version: tiny networks, a few episodes, the fast reward path."""
        return cls(episodes=16, seeds=1, eval_episodes=2, reward_path="fast", hidden=(16, 16), envs=4)


class Stopped(Exception):
    """A training run stopped on a signal (args: the signal's number, the run's folder); its state is saved
    there, so ``--resume`` continues it."""


class _Skipped(Exception):
    """A queued run that did not start because another had stopped."""


#: a pool worker's view of "a run has stopped": set by :func:`_init_worker` in each worker
_stop: Any = None


def _init_worker(event: Any) -> None:
    """A pool worker: it shares ``event``, and leaves the parent's process group, so that a signal meant for
    the command (Ctrl-C at the terminal, or one sent to the parent) reaches it once, forwarded by the parent;
    one that arrives outside a training loop is kept for the next loop (``checkpoint.EARLY_SIGNALS``)."""
    import os

    from .checkpoint import EARLY_SIGNALS

    global _stop
    _stop = event
    os.setpgrp()
    for signum in (signal.SIGINT, signal.SIGTERM):  # one that lands between runs: the next run stops at once
        signal.signal(signum, lambda s, frame: EARLY_SIGNALS.append(s))


def _forward_stop_signals(stop: Any) -> dict[int, Any]:
    """In the parent of a pool: SIGINT and SIGTERM set ``stop`` (no queued run starts) and reach every
    worker (each in a process group of its own, :func:`_init_worker`), whose training run then saves and
    stops as it does on its own signal. Returns the handlers to put back (none outside the main thread)."""
    import multiprocessing
    import os
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}

    def forward(signum: int, frame: Any) -> None:
        stop.set()
        for child in multiprocessing.active_children():
            os.kill(child.pid, signum)

    return {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}


def _train_one(plan: Plan, scenario: str, seed: int, out: Path, resume: bool) -> Path:
    """Train one actor into ``out``; with ``resume`` a run found there continues (a finished one is kept).
    Raises :class:`Stopped` when a signal stopped the run, so that no later run starts."""
    from .train import train
    from .train_mappo import train_mappo

    opts: dict[str, Any] = dict(scenarios=[scenario], episodes=plan.episodes, seed=seed, hidden=plan.hidden)
    opts |= dict(random_targets=0.0, failure_prob=0.0, snapshots=())
    again = dict(resume=resume and out.exists(), overwrite=not resume, progress=False)
    if plan.algo == "mappo":
        cfg = TrainConfig.for_algo("mappo", **opts, envs=plan.envs, reward=plan.reward)
        summary = train_mappo(cfg, out, **again)
    else:
        warm = min(10_000, plan.episodes * 150 // 4)
        cfg = TrainConfig.for_algo(
            "maddpg", **opts, warmup=warm, checkpoint_every=max(1, plan.episodes), reward=plan.reward
        )
        summary = train(cfg, out, **again)
    if summary["signal"]:
        if _stop is not None:
            _stop.set()
        raise Stopped(summary["signal"], str(out))
    return out / "actor.pt"


def _job(plan: Plan, scenario: str, seed: int, out: Path, resume: bool) -> dict[str, Any]:
    """One (scenario, seed): its actor trained and flown, and both baselines on the same seeds."""
    from .evaluate import evaluate

    if _stop is not None and _stop.is_set():  # queued before another run stopped: do not start
        raise _Skipped()

    actor = _train_one(plan, scenario, seed, out / "runs" / f"{scenario}-seed{seed}", resume)
    fly = dict(episodes=plan.eval_episodes, seed=1000 * seed, reward_path=plan.reward_path, progress=False)
    r = evaluate(scenario, "learned", actor=str(actor), **fly)
    row = {"seed": seed, "coverage": r["coverage_mean"], "of_limit": r["coverage_of_limit"],
           "collisions": r["collisions_mean"], "limit": r["limit"]}  # fmt: skip
    return row | {name: evaluate(scenario, name, **fly)["coverage_mean"] for name in BASELINES}


def _said(row: dict[str, Any], job: tuple, log: Any) -> dict[str, Any]:
    """``row``, after one line about it: which run, and its actor's share of the limit."""
    log(f"{job[1]} seed {job[2]}: {100 * row['of_limit']:.1f}% of the limit")
    return row


def run(
    plan: Plan,
    out: Path,
    experiments: tuple[int, ...] = (1, 2, 3),
    log: Any = print,
    workers: int = 1,
    resume: bool = False,
) -> dict[str, Any]:
    """Train, evaluate and write ``results.md``, ``results.json`` and the plots into ``out``.

    Every (scenario, seed) is its own seeded job, so ``workers`` processes give
    the figures one process does. ``resume`` keeps the runs already in
    ``out/runs`` (an interrupted one continues from its last checkpoint).
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from sandbox.files import atomic_write_bytes

    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, Any] = {"plan": {**plan.__dict__, "hidden": list(plan.hidden)}, "rows": []}
    cases = [(exp, scenario, paper) for exp in experiments for scenario, paper in EXPERIMENTS[exp]]
    jobs = [(plan, scenario, seed, out, resume) for _, scenario, _ in cases for seed in range(plan.seeds)]
    if workers <= 1:
        done = [_said(_job(*j), j, log) for j in jobs]
    else:
        stop = multiprocessing.get_context().Event()
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(stop,))
        handlers = _forward_stop_signals(stop)
        try:
            futures = {pool.submit(_job, *j): j for j in jobs}
            for f in as_completed(futures):  # each run's figure as it lands
                exc = f.exception()
                if exc is None:
                    _said(f.result(), futures[f], log)
                elif not isinstance(exc, _Skipped):
                    raise exc
            done = [f.result() for f in futures]
        except BaseException:  # a signal or a stopped run: no queued job starts
            stop.set()
            raise
        finally:
            for signum, handler in handlers.items():
                signal.signal(signum, handler)
            pool.shutdown(cancel_futures=True)
    for k, (exp, scenario, paper) in enumerate(cases):
        seeds = done[k * plan.seeds : (k + 1) * plan.seeds]
        row: dict[str, Any] = {"experiment": exp, "scenario": scenario, "paper": paper, "limit": seeds[0]["limit"]}
        row["seeds"] = [{key: s[key] for key in ("seed", "coverage", "of_limit", "collisions")} for s in seeds]
        row |= {name: float(np.mean([s[name] for s in seeds])) for name in BASELINES}
        cov = np.array([s["coverage"] for s in seeds])
        row["coverage_mean"], row["coverage_std"] = float(cov.mean()), float(cov.std())
        row["of_limit_mean"] = row["coverage_mean"] / row["limit"]
        results["rows"].append(row)
        log(f"exp {exp} {scenario}: {100 * row['coverage_mean']:.1f}% ({100 * row['of_limit_mean']:.1f}% of limit)")
    atomic_write_bytes(out / "results.json", json.dumps(results, indent=1).encode())
    _plots(results, out)
    atomic_write_bytes(out / "results.md", results_markdown(results).encode())
    return results


def results_markdown(results: dict[str, Any]) -> str:
    """The table of ours beside the baselines and the paper, one section per experiment."""
    p = results["plan"]
    lines = [
        "# The paper's experiments 1-3, trained from scratch",
        "",
        f"Learner: {p['algo'].upper()} from scratch (no demonstrations, no teacher), training reward `{p['reward']}`"
        f", {p['episodes']} episodes per scenario, hidden {p['hidden']}, "
        f"{p['seeds']} seed(s) (mean +- std over seeds); each actor flown deterministically over "
        f"{p['eval_episodes']} seeded episodes on the {p['reward_path']} reward path; `lloyd` and `lloyd-fine` "
        "on the same seeds. Coverage is the connected coverage of the target at the last step (Eq. 9's "
        'largest component), "of limit" that figure over `min(1, N pi r^2 / area)`.',
        "",
        "How the paper's figures are read: " + __doc__.split("How the paper's measures are read: ")[1].strip(),
        "",
    ]
    for exp in sorted({r["experiment"] for r in results["rows"]}):
        lines += [f"## Experiment {exp}", "", f"Paper: {PAPER_MEASURE[exp]}.", ""]
        lines += [
            "| scenario | limit | ours | ours, of limit | lloyd | lloyd-fine | paper |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
        ]
        for r in (r for r in results["rows"] if r["experiment"] == exp):
            lim = r["limit"]
            lines.append(
                f"| {r['scenario']} | {100 * lim:.1f}% | {100 * r['coverage_mean']:.1f} +- {100 * r['coverage_std']:.1f}%"
                f" | {100 * r['of_limit_mean']:.1f}% | {100 * r['lloyd']:.1f}% ({100 * r['lloyd'] / lim:.0f}% of limit)"
                f" | {100 * r['lloyd-fine']:.1f}% ({100 * r['lloyd-fine'] / lim:.0f}%) | {r['paper']:.1f}% |"
            )
        lines += ["", f"![experiment {exp}](exp{exp}.png)", ""]
    lines += ["## Training curves", "", "![curves](curves.png)", ""]
    return "\n".join(lines)


def _plots(results: dict[str, Any], out: Path) -> None:
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sandbox.files import atomic_write_bytes

    def save(fig: Any, name: str) -> None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        plt.close(fig)
        atomic_write_bytes(out / name, buf.getvalue())

    rows = results["rows"]
    for exp in sorted({r["experiment"] for r in rows}):
        sel = [r for r in rows if r["experiment"] == exp]
        x = np.arange(len(sel))
        fig, ax = plt.subplots(figsize=(7, 3.8), dpi=100)
        of_limit = exp != 1  # the paper's figure is compared on its own reading
        scale = [1.0 / r["limit"] if of_limit else 1.0 for r in sel]
        bars = [("ours", [r["coverage_mean"] for r in sel]), ("lloyd", [r["lloyd"] for r in sel]),
                ("lloyd-fine", [r["lloyd-fine"] for r in sel]), ("paper", [r["paper"] / 100 for r in sel])]  # fmt: skip
        for k, (name, vals) in enumerate(bars):
            v = [100 * val * (s if name != "paper" else 1.0) for val, s in zip(vals, scale)]
            ax.bar(x + (k - 1.5) * 0.2, v, 0.2, label=name)
        ax.set_xticks(x, [r["scenario"] for r in sel], fontsize=8)
        ax.set_ylabel("coverage, % of limit" if of_limit else "connected coverage, % of target")
        ax.set_title(f"Experiment {exp}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
        fig.tight_layout()
        save(fig, f"exp{exp}.png")
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    win = 1
    for r in rows:
        log = out / "runs" / f"{r['scenario']}-seed0" / "log.csv"
        if not log.exists():
            continue
        with open(log, newline="") as f:
            cov = np.array([float(x["final_coverage"]) for x in csv.DictReader(f)])
        win = max(1, min(100, len(cov) // 10))
        ax.plot(np.arange(win, len(cov) + 1), 100 * np.convolve(cov, np.ones(win) / win, "valid"), label=r["scenario"])
    ax.set_xlabel("episode")
    ax.set_ylabel(f"connected coverage (%), mean of {win} episodes")
    ax.set_title("Training curves (seed 0)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, "curves.png")
