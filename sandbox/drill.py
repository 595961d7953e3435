"""Drill campaigns: many seeded trials of a scenario's faults, every policy on the same seeds.

A trial is one episode (``max_steps`` steps) of the scenario with its
``[[events]]`` and ``[[faults]]``; trial ``i`` uses seed ``seed + i``, so
random victims and link failures differ between trials but not between
policies or engines. Each trial gives the recovery figures of
:mod:`sandbox.core.recovery` for its first fault. Trials run on an engine:

* ``local``: a process pool of ``workers`` processes (1: in this process);
* ``ray``: Ray tasks, on a cluster (``address``) or a local Ray started here.

The policy is built in the worker by ``make_policy(name, env, actor, seed)``,
a module-level function the caller passes in (the CLI passes
``agents.policies.make_policy``), so this module imports no ``agents``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from .core.recovery import METRICS, algebraic_connectivity, coverage_limit, recovery
from .core.scenario import Scenario

ENGINES = ("local", "ray")
#: Most trials handed to a worker at once (fewer round trips, still a smooth progress bar).
CHUNK = 8


@dataclass(frozen=True)
class Trial:
    """What one worker needs to run one trial."""

    scenario: Scenario
    policy: str
    actor: str | None
    seed: int
    recover_to: float
    within: int
    make_policy: Callable[..., Any]
    keep_series: bool = False  # keep the per-step coverage and lambda_2 (for one trial's plot)


def has_faults(scenario: Scenario) -> bool:
    return bool(scenario.events or scenario.faults)


def first_fault(env: Any) -> int | None:
    """The step recovery is measured from: the first event that fired (a kill, an addition...); with
    none, the first fault process's start (a process running from step 0 is the background the
    events happen in, not a moment)."""
    if env.fired:
        return min(t for t, _ in env.fired)
    starts = [f.start for f in env.scenario.faults if f.start <= env.t]
    return min(starts) if starts else None


def run_trial(trial: Trial) -> dict[str, Any]:
    """One episode; its recovery figures and success flag (and, if asked, per-step coverage and lambda_2)."""
    from .core.env import CoverageEnv

    s = trial.scenario
    env = CoverageEnv(s, reward_path="exact")
    obs, _ = env.reset(seed=trial.seed)
    policy = trial.make_policy(trial.policy, env, trial.actor, seed=trial.seed)
    policy.reset(env, seed=trial.seed)
    coverage = [env.metrics()["connected_coverage"]]
    components = [env.metrics()["components"]]
    lam = [_lambda2(env)]
    collisions = 0
    while env.agents:
        obs, *_ = env.step(policy.act(env, obs))
        m = env.metrics()
        coverage.append(m["connected_coverage"])
        components.append(m["components"])
        lam.append(_lambda2(env))
        collisions += m["collisions"]
    step = first_fault(env)
    row: dict[str, Any] = {"seed": trial.seed, "policy": trial.policy, "collisions": collisions}
    if step is None or step > env.t:
        row.update({k: None for k in METRICS})
        row["success"] = None
    else:
        before = env.history[step]["connected_coverage"] if step < len(env.history) else coverage[step]
        alive_after = env.history[-1]["alive"] if env.history else 0
        limit = coverage_limit(alive_after, s.coverage_radius, env.target_area)
        r = recovery(coverage, components, step, before, limit, trial.recover_to)
        row.update({k: r[k] for k in METRICS})
        t_rec = r["time_to_recover"]
        row["success"] = t_rec is not None and t_rec <= trial.within
    row["fault_step"] = step
    if trial.keep_series:
        row["coverage"], row["lambda2"] = coverage, lam
    return row


def _lambda2(env: Any) -> float:
    g = env.graph
    return algebraic_connectivity(len(g.labels), g.edges)


def _chunk(trials: Sequence[Trial]) -> list[dict[str, Any]]:
    return [run_trial(t) for t in trials]


def run_trials(
    trials: Sequence[Trial], engine: str = "local", workers: int = 1, address: str | None = None
) -> Iterator[dict[str, Any]]:
    """Run the trials on an engine; yields each trial's row in the order of ``trials``."""
    size = max(1, min(CHUNK, math.ceil(len(trials) / (4 * max(1, workers)))))  # keep every worker busy
    chunks = [list(trials[i : i + size]) for i in range(0, len(trials), size)]
    if engine == "ray":
        yield from _ray(chunks, address)
    elif workers <= 1:
        for c in chunks:
            yield from _chunk(c)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for rows in pool.map(_chunk, chunks):
                yield from rows


def _ray(chunks: list[list[Trial]], address: str | None) -> Iterator[dict[str, Any]]:
    import ray

    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False)
    task = ray.remote(_chunk)
    pending = [task.remote(c) for c in chunks]
    for ref in pending:  # in order: the same rows as the local engine
        yield from ray.get(ref)


def summarize(rows: Sequence[dict[str, Any]], policies: Sequence[str]) -> dict[str, Any]:
    """Per policy: success rate and median / p10 / p90 / mean of each recovery metric.

    A trial that never recovers is a failure and stays out of the time percentiles.
    """
    out: dict[str, Any] = {}
    for name in policies:
        mine = [r for r in rows if r["policy"] == name]
        judged = [r for r in mine if r["success"] is not None]
        metrics = {}
        for key in METRICS:
            vals = np.array([r[key] for r in mine if r[key] is not None], dtype=float)
            metrics[key] = _stats(vals)
        out[name] = {
            "success_rate": (sum(bool(r["success"]) for r in judged) / len(judged)) if judged else None,
            "trials": len(mine),
            "metrics": metrics,
        }
    return out


def _stats(vals: np.ndarray) -> dict[str, float | None]:
    if not len(vals):
        return {"median": None, "p10": None, "p90": None, "mean": None}
    p10, med, p90 = np.percentile(vals, [10, 50, 90])
    return {"median": float(med), "p10": float(p10), "p90": float(p90), "mean": float(vals.mean())}


def default_workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))


def format_table(summary: dict[str, Any], title: str) -> str:
    """The side-by-side table ``drill`` prints: one column per policy."""
    names = list(summary)
    width = max(12, *(len(n) + 2 for n in names))
    lines = [title, f"{'':28s}" + "".join(f"{n:>{width}s}" for n in names)]
    rate = [summary[n]["success_rate"] for n in names]
    lines.append(f"{'success rate':28s}" + "".join(f"{_pct(v):>{width}s}" for v in rate))
    for key in METRICS:
        for stat in ("median", "p10", "p90"):
            vals = [summary[n]["metrics"][key][stat] for n in names]
            shown = [_fmt(key, v) for v in vals]
            lines.append(f"{key + ' ' + stat:28s}" + "".join(f"{v:>{width}s}" for v in shown))
    return "\n".join(lines)


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}%"


def _fmt(key: str, v: float | None) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if key.startswith("time_"):
        return f"{v:.0f} st"
    if key == "area_time_lost":
        return f"{v:.2f}"
    return f"{100 * v:.1f}%"
