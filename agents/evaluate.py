"""Run a policy over seeded episodes and report the paper's figures (``python main.py eval``).

Episode ``e`` uses seed ``seed + e``; the exact (shapely) reward path is the
default. Failures are the scenario's ``[[events]]``: the ``eval`` command adds
its ``--kill`` options to them (``sandbox.cli.args.with_kills``), and the
env's event queue fires them.

Figures (means and standard deviations over episodes, coverage as
fractions of the target area):

* connected coverage at the last step: the union of the largest connected
  component's disks over the target (the paper's objective);
* total coverage (all live UAVs, connected or not);
* connected fraction: UAVs in the largest component / live UAVs;
* collisions per step;
* with failures (``--kill`` or the scenario's ``[[events]]``): connected
  coverage just before the first failure;
* the limit ``min(1, N pi r^2 / area)`` and coverage as a share of it,
  episode by episode with the UAVs alive at the end (after kills and
  additions, the limit of that swarm);
* the share of episodes that end as one component, at 90% of that limit or
  more, and both (the recovery check: one component at 90% of the limit).
"""

from __future__ import annotations

import math
import os
import sys
from typing import Any

import numpy as np

from sandbox.core.catalog import load, resolve_scenario
from sandbox.core.env import REWARD_PATHS, CoverageEnv
from sandbox.core.errors import UserError
from sandbox.core.recovery import coverage_limit as disk_limit
from sandbox.core.recovery import recovery
from sandbox.core.scenario import Scenario

from .policies import Policy, make_policy

#: the most episodes one evaluation may run
MAX_EPISODES = 10_000


def coverage_limit(scenario: Scenario, count: int | None = None) -> float:
    """``min(1, N pi r^2 / area(T))`` for ``scenario``'s target and ``count`` disks (default: its swarm);
    :func:`sandbox.core.recovery.coverage_limit` of the scenario's numbers."""
    n = scenario.count if count is None else count
    return disk_limit(n, scenario.coverage_radius, scenario.target_polygon().area)


def shown_path(path: os.PathLike[str] | str) -> str:
    """``path`` relative to the working directory when it lies below it."""
    rel = os.path.relpath(path)
    return str(path) if rel.startswith("..") else rel


def _progress(total: int, desc: str, enabled: bool | None) -> Any:
    if enabled is None:
        enabled = total > 1 and sys.stderr.isatty()
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="ep", file=sys.stderr, leave=False)


#: Recovery is judged against this fraction of the level before the first fault (sandbox.core.recovery).
RECOVER_TO = 0.9


def run_episode(env: CoverageEnv, policy: Policy, seed: int) -> dict[str, float]:
    """One seeded episode; the scenario's events and faults (``--kill``/``--fault`` included) come from the env."""
    obs, _ = env.reset(seed=seed)
    policy.reset(env, seed=seed)
    s = env.scenario
    coverage, components = [env.metrics()["connected_coverage"]], [env.metrics()["components"]]
    collisions = 0
    for _ in range(s.max_steps):
        if not env.agents:
            break
        obs, *_ = env.step(policy.act(env, obs))
        m = env.metrics()
        coverage.append(m["connected_coverage"])
        components.append(m["components"])
        collisions += m["collisions"]
    m = env.metrics()
    rec = _recovery(env, coverage, components)
    return {
        "coverage": m["connected_coverage"],
        "total_coverage": m["total_coverage"],
        "connected_fraction": m["largest_component"] / m["alive"] if m["alive"] else 0.0,
        "collisions": collisions / s.max_steps,  # at least 1 (scenario check)
        "alive": m["alive"],
        "components": m["components"],
        "final_limit": coverage_limit(s, m["alive"]),
        **rec,
    }


def _recovery(env: CoverageEnv, coverage: list[float], components: list[int]) -> dict[str, float]:
    """The recovery figures of the episode's first fault (NaN when none happened)."""
    events = [t for t, _ in env.fired]
    starts = [] if events else [f.start for f in env.scenario.faults if f.start <= env.t]  # events first
    if not events and not starts:
        return {k: math.nan for k in ("coverage_before_kill", "dip", "time_to_reconnect", "time_to_recover")} | {
            "area_time_lost": math.nan
        }
    # history[t] is the state after t steps before that step's events; a process starting at s acts from s on
    step = min(events + starts)
    before_at = step if step in events or step == 0 else step - 1
    before = env.history[before_at]["connected_coverage"]
    limit = coverage_limit(env.scenario, env.metrics()["alive"])
    r = recovery(coverage, components, step, before, limit, RECOVER_TO)
    nan = lambda v: math.nan if v is None else float(v)  # noqa: E731
    return {
        "coverage_before_kill": before,
        "dip": r["dip"],
        "time_to_reconnect": nan(r["time_to_reconnect"]),
        "time_to_recover": nan(r["time_to_recover"]),
        "area_time_lost": r["area_time_lost"],
    }


def evaluate(
    scenario: Scenario | str,
    policy_name: str,
    actor: str | None = None,
    episodes: int = 20,
    seed: int = 0,
    reward_path: str = "exact",
    progress: bool | None = None,
    source: str | None = None,
) -> dict[str, Any]:
    """Mean/std figures of ``policy_name`` over ``episodes`` episodes seeded ``seed, seed+1, ...``.

    ``scenario`` is a :class:`Scenario` (its ``[[events]]`` are the failures),
    a path or a shipped name; ``source`` is how the report names it. Coverage
    figures are fractions in [0, 1]. Raises :class:`UserError` on bad arguments.
    """
    if not isinstance(scenario, Scenario):
        source = source or shown_path(resolve_scenario(scenario))
        scenario = load(scenario)
    if isinstance(episodes, bool) or not isinstance(episodes, int) or not 1 <= episodes <= MAX_EPISODES:
        raise UserError(f"--episodes: must be an integer in 1..{MAX_EPISODES}, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= 2**31 - 1 - episodes:
        raise UserError(
            f"--seed: must be an integer in 0..{2**31 - 1 - episodes} (for {episodes} episodes), got {seed!r}"
        )
    if reward_path not in REWARD_PATHS:
        raise UserError(f"reward_path: must be one of {', '.join(REWARD_PATHS)}, got {reward_path!r}")
    doomed = {n for ev in scenario.events for n in ev.kill}
    if len(doomed) >= scenario.count:
        raise UserError(f"--kill: the failures would kill all {scenario.count} UAVs; leave at least one alive")
    env = CoverageEnv(scenario, reward_path=reward_path)
    policy = make_policy(policy_name, env, actor, seed=seed)
    rows = []
    bar = _progress(episodes, f"eval {policy_name}", progress)
    try:
        for e in range(episodes):
            rows.append(run_episode(env, policy, seed + e))
            if bar is not None:
                bar.update(1)
                bar.set_postfix(coverage=f"{100 * np.mean([r['coverage'] for r in rows]):.1f}%")
    finally:
        if bar is not None:
            bar.close()
        env.close()

    def col(key: str) -> np.ndarray:
        return np.array([r[key] for r in rows], dtype=float)

    limit = coverage_limit(scenario)
    cov, limits = col("coverage"), col("final_limit")  # the limit of the UAVs alive at the end, per episode
    final_limit = float(limits.mean())
    share = np.divide(cov, limits, out=np.zeros_like(cov), where=limits > 0)
    out: dict[str, Any] = {
        "scenario": scenario.name,
        "source": source if source is not None else scenario.source,
        "policy": policy.name,
        "episodes": episodes,
        "seed": seed,
        "reward_path": reward_path,
        "coverage_mean": float(cov.mean()),
        "coverage_std": float(cov.std()),
        "total_coverage_mean": float(col("total_coverage").mean()),
        "total_coverage_std": float(col("total_coverage").std()),
        "connected_fraction_mean": float(col("connected_fraction").mean()),
        "collisions_mean": float(col("collisions").mean()),
        "limit": limit,
        "final_limit": final_limit,
        "coverage_of_limit": float(share.mean()),
        # the episodes that end as one component, at RECOVER_TO of that limit or more, and both at once
        "one_component_fraction": float((col("components") == 1).mean()),
        "at_recover_to_of_limit_fraction": float((share >= RECOVER_TO - 1e-12).mean()),
        "one_component_at_recover_to_fraction": float(
            ((col("components") == 1) & (share >= RECOVER_TO - 1e-12)).mean()
        ),
    }
    if scenario.events or scenario.faults:
        before = col("coverage_before_kill")
        out["kills"] = [ev.describe() for ev in scenario.events] + [f.describe() for f in scenario.faults]
        b = _mean(before)
        out["coverage_before_kill_mean"] = b
        out["coverage_before_kill_std"] = float(np.nanstd(before)) if b is not None else None
        out["before_kill_of_limit"] = b / limit if b is not None and limit > 0 else None
        for key in ("dip", "time_to_reconnect", "time_to_recover", "area_time_lost"):
            out[f"{key}_mean"] = _mean(col(key))  # over the episodes where it happened
        rec = col("time_to_recover")
        out["recovered_fraction"] = float(np.isfinite(rec).mean())
        out["recover_to"] = RECOVER_TO
    return out


def _mean(values: np.ndarray) -> float | None:
    """Mean of the finite values; None when there are none (JSON has no NaN)."""
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if len(finite) else None


def format_report(r: dict[str, Any]) -> str:
    """The human-readable table ``eval`` prints."""
    pct = lambda x: "-" if x is None else f"{100 * x:6.1f}%"  # noqa: E731
    steps = lambda x: "-" if x is None else f"{x:5.1f} st"  # noqa: E731
    lim = r["final_limit"]
    lines = [
        f"{r['scenario']}  ({r['source']})",
        f"policy {r['policy']} | {r['episodes']} episode{'s' if r['episodes'] != 1 else ''}, "
        f"seeds {r['seed']}..{r['seed'] + r['episodes'] - 1} | {r['reward_path']} reward path",
        f"limit min(1, N pi r^2 / area) = {100 * r['limit']:.1f}%"
        + (f", {100 * lim:.1f}% for the survivors" if "kills" in r else ""),
        "",
        f"{'':24s}{'mean':>8s}{'std':>8s}{'of limit':>10s}",
        f"{'connected coverage':24s}{pct(r['coverage_mean']):>8s}{pct(r['coverage_std']):>8s}"
        f"{pct(r['coverage_of_limit']):>10s}",
        f"{'total coverage':24s}{pct(r['total_coverage_mean']):>8s}{pct(r['total_coverage_std']):>8s}",
        f"{'connected fraction':24s}{pct(r['connected_fraction_mean']):>8s}",
        f"{'collisions per step':24s}{r['collisions_mean']:8.3f}",
    ]
    if "kills" in r:
        lines.insert(3, "failures: " + "; ".join(r["kills"]))
        lines.append(
            f"{'before first failure':24s}{pct(r['coverage_before_kill_mean']):>8s}"
            f"{pct(r['coverage_before_kill_std']):>8s}{pct(r['before_kill_of_limit']):>10s}"
        )
        lines += [
            f"{'dip after it':24s}{pct(r['dip_mean']):>8s}",
            f"{'steps to reconnect':24s}{steps(r['time_to_reconnect_mean']):>8s}",
            f"{'steps to recover':24s}{steps(r['time_to_recover_mean']):>8s}  (to {r['recover_to']:g} x the level "
            f"before, or of the survivors' limit; {pct(r['recovered_fraction']).strip()} of episodes recovered)",
            f"{'area-time lost':24s}{r['area_time_lost_mean'] or 0.0:8.2f}  (summed coverage deficit x steps)",
            f"{'at the last step':24s}one component in {pct(r['one_component_fraction']).strip()} of episodes, "
            f"at {r['recover_to']:g} x the limit or more in {pct(r['at_recover_to_of_limit_fraction']).strip()}, "
            f"both in {pct(r['one_component_at_recover_to_fraction']).strip()}",
        ]
    return "\n".join(lines)
