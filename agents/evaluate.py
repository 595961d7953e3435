"""``eval``: run a policy over seeded episodes and report the paper's figures.

``python main.py eval SCENARIO [--policy learned|lloyd|random|idle]
[--actor PATH] [--episodes N] [--seed S] [--kill STEP:NAME,NAME] [--json]
[--fast]``. Episode ``e`` uses seed ``S + e``; the exact (shapely) reward
path is the default. :func:`evaluate` is the same thing as a function, for
training code and tests.

Figures (means and standard deviations over episodes, coverage as
fractions of the target area):

* connected coverage at the last step: the union of the largest connected
  component's disks over the target (the paper's objective);
* total coverage (all live UAVs, connected or not);
* connected fraction: UAVs in the largest component / live UAVs;
* collisions per step;
* with failures (``--kill`` or the scenario's ``[[events]]``): connected
  coverage just before the first failure;
* the limit ``min(1, N pi r^2 / area)`` and coverage as a share of it (for
  failures, the limit of the survivors).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Iterable
from typing import Any

import numpy as np

from sandbox.core.catalog import load, resolve_scenario
from sandbox.core.env import REWARD_PATHS, CoverageEnv
from sandbox.core.errors import UserError
from sandbox.core.scenario import Event, Scenario

from .policies import POLICIES, Policy, make_policy

Kill = tuple[int, tuple[str, ...]]


def coverage_limit(scenario: Scenario, count: int | None = None) -> float:
    """``min(1, N pi r^2 / area(T))``: the best any placement of ``count`` disks can do."""
    n = scenario.count if count is None else count
    area = scenario.target_polygon().area
    return min(1.0, n * math.pi * scenario.coverage_radius**2 / area)


def parse_kill(spec: str, scenario: Scenario) -> Kill:
    """``"75:uav_2,uav_5"`` (or ``"75:2,5"``) -> ``(75, ("uav_2", "uav_5"))``."""
    step_text, sep, names_text = spec.partition(":")
    if not sep or not names_text.strip():
        raise UserError(f"--kill: expected STEP:NAME[,NAME...] such as 75:uav_2,uav_5, got {spec!r}")
    try:
        step = int(step_text)
    except ValueError:
        raise UserError(f"--kill: step must be an integer, got {step_text!r} in {spec!r}") from None
    return validate_kill((step, tuple(n.strip() for n in names_text.split(","))), scenario, spec)


def validate_kill(kill: Kill, scenario: Scenario, spec: str | None = None) -> Kill:
    """Check a ``(step, names)`` pair against the scenario; bare numbers become ``uav_N``."""
    step, names = kill
    shown = repr(spec) if spec is not None else repr(f"{step}:{','.join(names)}")
    if isinstance(step, bool) or not isinstance(step, (int, np.integer)):
        raise UserError(f"--kill: step must be an integer, got {step!r}")
    if not 0 <= step < scenario.max_steps:
        raise UserError(
            f"--kill: step must be in 0..{scenario.max_steps - 1} (the episode length), got {step} in {shown}"
        )
    known = set(scenario.agent_names)
    out = []
    for name in names:
        full = f"uav_{name}" if name.isdigit() else name
        if full not in known:
            raise UserError(f"--kill: unknown agent {name!r} in {shown} (agents are uav_0 .. uav_{scenario.count - 1})")
        out.append(full)
    if not out:
        raise UserError(f"--kill: no agent named in {shown}")
    return int(step), tuple(out)


def _shown_path(path: os.PathLike[str] | str) -> str:
    """``path`` relative to the working directory when it lies below it."""
    rel = os.path.relpath(path)
    return str(path) if rel.startswith("..") else rel


def _build_policy(name: str, env: CoverageEnv, actor: str | None, seed: int) -> Policy:
    try:
        return make_policy(name, env, actor, seed=seed)
    except ModuleNotFoundError as exc:
        if name == "learned" and exc.name in ("agents.maddpg", "torch"):
            raise UserError(
                f"--policy learned: not available ({exc.name} cannot be imported); use lloyd, random or idle"
            ) from None
        raise


def _progress(total: int, desc: str, enabled: bool | None) -> Any:
    if enabled is None:
        enabled = total > 1 and sys.stderr.isatty()
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="ep", file=sys.stderr, leave=False)


def run_episode(env: CoverageEnv, policy: Policy, seed: int) -> dict[str, float]:
    """One seeded episode; the scenario's events (``--kill`` included) fire from the env's queue."""
    obs, _ = env.reset(seed=seed)
    policy.reset(env, seed=seed)
    s = env.scenario
    fail_steps = [e.step for e in s.events if e.step < s.max_steps]
    first_fail = min(fail_steps) if fail_steps else None
    collisions = 0
    for _ in range(s.max_steps):
        obs, *_ = env.step(policy.act(env, obs))
        collisions += env.metrics()["collisions"]
    # history[t] is the state after t steps, before that step's events fired
    before = env.history[first_fail]["connected_coverage"] if first_fail is not None else math.nan
    m = env.metrics()
    return {
        "coverage": m["connected_coverage"],
        "total_coverage": m["total_coverage"],
        "connected_fraction": m["largest_component"] / m["alive"] if m["alive"] else 0.0,
        "collisions": collisions / s.max_steps,  # at least 1 (scenario check)
        "alive": m["alive"],
        "components": m["components"],
        "coverage_before_kill": before,
    }


def evaluate(
    scenario: Scenario | str,
    policy_name: str,
    actor: str | None = None,
    episodes: int = 20,
    seed: int = 0,
    kills: Iterable[Kill | str] = (),
    reward_path: str = "exact",
    progress: bool | None = None,
) -> dict[str, Any]:
    """Mean/std figures of ``policy_name`` over ``episodes`` episodes seeded ``seed, seed+1, ...``.

    ``scenario`` is a :class:`Scenario`, a path or a shipped name; ``kills`` are
    ``(step, names)`` pairs or ``"STEP:NAME,NAME"`` strings. Coverage figures
    are fractions in [0, 1]. Raises :class:`UserError` on bad arguments.
    """
    source = None
    if not isinstance(scenario, Scenario):
        source = _shown_path(resolve_scenario(scenario))
        scenario = load(scenario)
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise UserError(f"--episodes: must be at least 1, got {episodes}")
    if reward_path not in REWARD_PATHS:
        raise UserError(f"reward_path: must be one of {', '.join(REWARD_PATHS)}, got {reward_path!r}")
    kill_list = [parse_kill(k, scenario) if isinstance(k, str) else validate_kill(k, scenario) for k in kills]
    doomed = {n for _, names in kill_list for n in names} | {n for ev in scenario.events for n in ev.kill}
    if kill_list and len(doomed) >= scenario.count:
        raise UserError(f"--kill: would kill all {scenario.count} UAVs; leave at least one alive")
    if kill_list:
        added = tuple(Event(step=step, kill=names) for step, names in kill_list)
        scenario = scenario.with_changes(events=tuple(sorted(scenario.events + added, key=lambda e: e.step)))
    env = CoverageEnv(scenario, reward_path=reward_path)
    policy = _build_policy(policy_name, env, actor, seed)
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

    dead = {n for ev in scenario.events for n in ev.kill if ev.step < scenario.max_steps}
    limit = coverage_limit(scenario)
    final_limit = coverage_limit(scenario, scenario.count - len(dead))
    cov = col("coverage")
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
        "coverage_of_limit": float(cov.mean()) / final_limit if final_limit > 0 else 0.0,
    }
    if kill_list or dead:
        before = col("coverage_before_kill")
        out["kills"] = [f"{ev.step}:{','.join(ev.kill)}" for ev in scenario.events if ev.step < scenario.max_steps]
        out["coverage_before_kill_mean"] = float(before.mean())
        out["coverage_before_kill_std"] = float(before.std())
        out["before_kill_of_limit"] = float(before.mean()) / limit if limit > 0 else 0.0
    return out


def format_report(r: dict[str, Any]) -> str:
    """The human-readable table ``eval`` prints."""
    pct = lambda x: f"{100 * x:6.1f}%"  # noqa: E731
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
        f"{pct(r['coverage_mean'] / lim if lim else 0.0):>10s}",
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
    return "\n".join(lines)


def configure_eval(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    p.add_argument("--policy", default="learned", help=f"{', '.join(POLICIES)} (default: learned)")
    p.add_argument("--actor", default=None, help="checkpoint for --policy learned (default: the bundled actor)")
    p.add_argument("--episodes", type=int, default=20, help="episodes to run (default: 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode; episode e uses seed+e")
    p.add_argument(
        "--kill",
        action="append",
        default=[],
        metavar="STEP:NAME,NAME",
        help="kill these UAVs before step STEP runs (repeatable), e.g. 75:uav_2,uav_5",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--fast", action="store_true", help="use the raster reward path instead of the exact one")


def run_eval(args: argparse.Namespace) -> int:
    result = evaluate(
        args.scenario if args.scenario is not None else "default",
        args.policy,
        actor=args.actor,
        episodes=args.episodes,
        seed=args.seed,
        kills=list(args.kill),
        reward_path="fast" if args.fast else "exact",
    )
    if args.json:
        print(json.dumps(result))
    else:
        print(format_report(result))
    return 0
