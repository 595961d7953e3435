"""Argument types shared by every command: sizes, kills, output paths, policies."""

from __future__ import annotations

import argparse
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..core.errors import UserError
from ..core.scenario import Event, Scenario

#: ``--seed`` range (numpy's and torch's generators both take it).
MAX_SEED = 2**32 - 1


def check_seed(seed: int, arg: str = "--seed") -> int:
    """``seed`` if it is in 0..MAX_SEED; else a UserError naming ``arg``."""
    if not 0 <= seed <= MAX_SEED:
        raise UserError(f"{arg}: must be in 0..{MAX_SEED}, got {seed}")
    return seed


def parse_size(text: str, arg: str = "--size") -> tuple[int, int]:
    """``"480x360"`` -> ``(480, 360)``; anything else is a UserError naming ``arg``."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text or "")
    if not m:
        raise UserError(f"{arg}: expected WIDTHxHEIGHT such as 480x480, got {text!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise UserError(f"{arg}: width and height must be 64..4096 pixels, got {w}x{h}")
    return w, h


def parse_kill(spec: str, scenario: Scenario, arg: str = "--kill") -> Event:
    """``"75:uav_2,uav_5"`` (or ``"75:2,5"``) -> an :class:`Event` killing those UAVs once 75 steps are taken.

    The one grammar of every command's ``--kill``; the event goes into the
    scenario's event queue, so it fires exactly like an ``[[events]]`` entry.
    """
    step_text, sep, names_text = (spec or "").partition(":")
    if not sep or not step_text.strip().isdigit():
        raise UserError(f"{arg}: expected STEP:NAME[,NAME...] such as 75:uav_2,uav_5, got {spec!r}")
    step = int(step_text)
    if step >= scenario.max_steps:
        raise UserError(
            f"{arg}: step must be in 0..{scenario.max_steps - 1} (the episode length), got {step} in {spec!r}"
        )
    names = [n.strip() for n in names_text.split(",") if n.strip()]
    if not names:
        raise UserError(f"{arg}: {spec!r} names no UAV (expected STEP:NAME[,NAME...])")
    known = set(scenario.agent_names)
    out = []
    for name in names:
        full = f"uav_{name}" if name.isdigit() else name
        if full not in known:
            raise UserError(f"{arg}: unknown agent {name!r} in {spec!r} (agents are uav_0 .. uav_{scenario.count - 1})")
        out.append(full)
    return Event(step=step, kill=tuple(out))


def with_kills(scenario: Scenario, specs: Sequence[str], arg: str = "--kill") -> Scenario:
    """The scenario with each ``--kill`` spec added to its ``[[events]]``."""
    if not specs:
        return scenario
    return scenario.with_changes(events=scenario.events + tuple(parse_kill(s, scenario, arg) for s in specs))


def with_faults(scenario: Scenario, specs: Sequence[str], arg: str = "--fault") -> Scenario:
    """The scenario with each ``--fault KIND:key=value,...`` added: a one-off event (kill, kill_random,
    kill_where, revive, add) to its ``[[events]]``, a fault process to its ``[[faults]]``."""
    if not specs:
        return scenario
    from ..core.events import EVENT_KINDS, parse_event_spec
    from ..core.faults import parse_fault_spec

    events, faults = list(scenario.events), list(scenario.faults)
    for spec in specs:
        if spec.partition(":")[0].strip() in EVENT_KINDS:
            events.append(parse_event_spec(spec, scenario.agent_names, scenario.max_steps, arg))
        else:
            faults.append(parse_fault_spec(spec, scenario.agent_names, arg))
    return scenario.with_changes(events=tuple(events), faults=tuple(faults))


def add_fault_args(p: argparse.ArgumentParser) -> None:
    """``--kill`` and ``--fault`` (both repeatable)."""
    p.add_argument(
        "--kill", action="append", default=[], metavar="STEP:NAME,NAME",
        help="fail these UAVs once STEP steps are taken (repeatable), e.g. 75:uav_2,uav_5",
    )  # fmt: skip
    p.add_argument(
        "--fault", action="append", default=[], metavar="KIND:key=value,...",
        help="add a fault (repeatable): link_dropout:p=0.1, link_burst:p_fail=0.05,mean_outage=10, "
        "jam_zone:polygon=x;y/x;y/x;y, kill_random:step=75,count=2, ... (docs/failure-injection.md)",
    )  # fmt: skip


def check_writable(path: str | os.PathLike[str], arg: str) -> Path:
    """The output path, if its folder exists and is writable; else a UserError naming ``arg``."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise UserError(f"{arg}: {str(p)!r} is a folder, not a file name")
    if not folder.is_dir():
        raise UserError(f"{arg}: cannot write {str(p)!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UserError(f"{arg}: cannot write {str(p)!r}: permission denied")
    return p


def add_policy_args(p: argparse.ArgumentParser, default: str | None = None) -> None:
    """``--policy`` and ``--actor``."""
    from agents.policies import ACTOR_POLICIES, POLICIES, default_policy

    shown = default or f"{default_policy()}, the default actor with the rules docs/training.md chose"
    p.add_argument("--policy", default=default, help=f"{', '.join(POLICIES)} (default: {shown})")
    flown = f"{', '.join(ACTOR_POLICIES[:-1])} or {ACTOR_POLICIES[-1]}"
    p.add_argument(
        "--actor", default=None, metavar="PATH", help=f"checkpoint for --policy {flown} (default: the bundled actor)"
    )


def policy_factory(name: str | None, actor: str | None = None, seed: int | None = None) -> Callable[[Any], Any]:
    """A function of the env that builds the named policy (what a Session takes); checked now."""
    from agents.policies import POLICIES, check_actor, default_policy, make_policy

    name = name or default_policy()
    if name not in POLICIES:
        raise UserError(f"--policy: unknown policy {name!r} (choose from {', '.join(POLICIES)})")
    check_actor([name], actor)

    def make(env: Any) -> Any:
        return make_policy(name, env, actor, seed=seed)

    make.policy_name = name  # type: ignore[attr-defined]
    return make
