"""Classroom changes that make a new Session: another shipped scenario, another comm range or coverage radius.

Changing a range rebuilds the run on ``scenario.with_changes(...)``: a new
Session replays the old run's recorded actions and edits up to the current
step, so the swarm stands where it stood (the physics does not depend on
either range) and the new ranges hold from there on; the steps ahead of the
current one are dropped (a fork). Fault draws and condition-triggered
events see the new graph, so they can differ from the old run's. Policy
switches in the old log are not carried: the new run starts with the
policy flying now.

:func:`trained_ranges` reads what an actor was trained on from its
``meta`` (explicit ``comm_range``/``coverage_radius`` ranges, else the
ranges of the shipped scenarios it names), so the app can warn when the
sliders leave them.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

from ..core.catalog import load, shipped_names
from ..core.errors import UserError

#: Steps of the range keys and buttons (world units).
COMM_STEP = 0.05
RADIUS_STEP = 0.01


def rebuilt(session: Any, policy: Any, **changes: Any) -> Any:
    """A Session on ``session``'s scenario with ``changes``, at ``session.t``, flying ``policy``.

    Raises UserError (from the scenario's checks) if the changed scenario is invalid."""
    from ..session import Session

    scenario = session.scenario.with_changes(**changes)
    t = int(session.t)
    fresh = Session(scenario, policy=policy, seed=session.seed, reward_path=session.reward_path)
    fresh.actions = [dict(a) for a in session.actions[:t]]
    fresh.log = [dict(e) for e in session.log if e["t"] < t and e["kind"] != "policy"]
    fresh.seek(t)
    for e in session.log:  # the edits made at t itself, redone through the API (they are logged again)
        if e["t"] == t:
            _redo(fresh, e)
    return fresh


def _redo(session: Any, e: dict[str, Any]) -> None:
    kind = e["kind"]
    if kind == "kill":
        session.kill([n for n in e["names"] if n in session.env.agents])
    elif kind == "add":
        session.add(e["pos"])
    elif kind == "inject":
        session.inject(e["spec"])
    elif kind == "grab" and e["name"] in session.env.agents:
        session.drag(e["name"], e["pos"])
    elif kind == "drag":
        session.drag_to(e["pos"])
    elif kind == "release":
        session.release()


def next_scenario(current: str, direction: int, names: Sequence[str] | None = None) -> str:
    """The shipped scenario after (``direction=1``) or before (-1) ``current``, wrapping round."""
    names = list(names if names is not None else shipped_names())
    if not names:
        raise UserError("no shipped scenarios found")
    if current not in names:
        return names[0 if direction > 0 else -1]
    return names[(names.index(current) + direction) % len(names)]


def load_shipped(name: str) -> Any:
    return load(name)


@functools.lru_cache(maxsize=8)
def _ranges_of(names: tuple[str, ...]) -> dict[str, tuple[float, float]]:
    comm, radius = [], []
    for n in names:
        try:
            s = load(n.removesuffix(".toml"))
        except UserError:
            continue
        comm.append(float(s.comm_range))
        radius.append(float(s.coverage_radius))
    if not comm:
        return {}
    return {"comm_range": (min(comm), max(comm)), "coverage_radius": (min(radius), max(radius))}


def trained_ranges(policy: Any) -> dict[str, tuple[float, float]]:
    """``{"comm_range": (lo, hi), "coverage_radius": (lo, hi)}`` the policy's actor was trained on, or ``{}``
    (a policy without ``meta``, such as Lloyd, works for any range)."""
    meta = getattr(policy, "meta", None)
    if not isinstance(meta, dict):
        return {}
    out: dict[str, tuple[float, float]] = {}
    names = meta.get("scenarios")
    if isinstance(names, list) and all(isinstance(n, str) for n in names):
        out.update(_ranges_of(tuple(names)))
    for key in ("comm_range", "coverage_radius"):
        v = meta.get(key)
        if isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v):
            out[key] = (float(min(v)), float(max(v)))
    return out


def untrained_warning(policy: Any, scenario: Any) -> str | None:
    """A short warning when ``scenario``'s ranges lie outside what the policy was trained for."""
    ranges = trained_ranges(policy)
    bad = []
    for key, short in (("comm_range", "comm"), ("coverage_radius", "r")):
        if key in ranges:
            lo, hi = ranges[key]
            v = float(getattr(scenario, key))
            if not lo - 1e-9 <= v <= hi + 1e-9:
                span = f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"
                bad.append(f"{short} {v:g} (trained {span})")
    return f"actor not trained for {', '.join(bad)}" if bad else None
