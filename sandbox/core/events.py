"""One-off events of a scenario's ``[[events]]``: what fires, when, and whom it hits.

An event fires at a ``step`` (once that many steps are taken) or on a
condition ``when`` (the first time it holds, checked at the same moment):
the end of a step, after its rewards, before the next actions (see
``CoverageEnv._fire_due``). What it does, in this order:

* ``kill = [names]``: fail these UAVs;
* ``kill_random = K``: fail K live UAVs drawn with the env's event generator;
* ``kill_where = "highest_degree" | "articulation_point" | "most_coverage"``
  with ``count``: fail the ``count`` live UAVs that rank first: most comm
  links; cut vertices of the comm graph (their loss splits a component),
  most links first; most own coverage of the target. Ties go to the lower
  index;
* ``revive = [names]``: bring dead UAVs back where they fell;
* ``add = [[x, y], ...]``: launch new UAVs there.
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import UserError

WHERE = ("highest_degree", "articulation_point", "most_coverage")
#: Metrics a ``when`` condition may name (keys of ``CoverageEnv.metrics()``).
CONDITION_METRICS = ("connected_coverage", "total_coverage", "components", "largest_component", "alive", "collisions")
_OPS: dict[str, Callable[[float, float], bool]] = {
    ">=": operator.ge,
    "<=": operator.le,
    ">": operator.gt,
    "<": operator.lt,
    "==": operator.eq,
    "!=": operator.ne,
}
_CONDITION = re.compile(r"\s*([a-z_]+)\s*(>=|<=|==|!=|>|<)\s*([-+0-9.eE]+)\s*")


@dataclass(frozen=True)
class Event:
    """One scheduled event: at ``step`` or on the condition ``when`` (exactly one of them)."""

    step: int | None = None
    kill: tuple[str, ...] = ()
    kill_random: int = 0
    kill_where: str | None = None
    count: int = 1
    revive: tuple[str, ...] = ()
    add: tuple[tuple[float, float], ...] = ()
    when: str | None = None

    def describe(self) -> str:
        """A short label for plots and reports, e.g. ``"75: kill uav_2,uav_5"``."""
        parts = []
        if self.kill:
            parts.append("kill " + ",".join(self.kill))
        if self.kill_random:
            parts.append(f"kill {self.kill_random} random")
        if self.kill_where:
            parts.append(f"kill {self.count} {self.kill_where.replace('_', ' ')}")
        if self.revive:
            parts.append("revive " + ",".join(self.revive))
        if self.add:
            parts.append(f"add {len(self.add)}")
        at = f"when {self.when}" if self.when is not None else str(self.step)
        return f"{at}: {'; '.join(parts)}"


EVENT_KEYS = ("step", "when", "kill", "kill_random", "kill_where", "count", "revive", "add")


def event_from_table(table: Any, where: str, agent_names: Sequence[str], max_steps: int) -> Event:
    """An :class:`Event` from an ``[[events]]`` table; every problem is a UserError naming the field."""
    if not isinstance(table, Mapping):
        raise UserError(f"{where}: must be a table, got {_tname(table)}")
    for key in table:
        if key not in EVENT_KEYS:
            raise UserError(f"{where}.{key}: unknown key (allowed: {', '.join(EVENT_KEYS)})")
    if ("step" in table) == ("when" in table):
        raise UserError(f"{where}: give exactly one of 'step' and 'when'")
    kw: dict[str, Any] = {}
    if "step" in table:
        kw["step"] = _whole(table["step"], f"{where}.step", -(10**18), 10**18)
    else:
        parse_condition(table["when"], f"{where}.when")
        kw["when"] = table["when"].strip()
    for key in ("kill", "revive"):
        if key in table:
            kw[key] = tuple(_names(table[key], f"{where}.{key}", agent_names))
    if "kill_random" in table:
        kw["kill_random"] = _whole(table["kill_random"], f"{where}.kill_random", 1, len(agent_names))
    if "kill_where" in table:
        rule = table["kill_where"]
        if rule not in WHERE:
            raise UserError(f"{where}.kill_where: must be one of {', '.join(WHERE)}, got {rule!r}")
        kw["kill_where"] = rule
    if "count" in table:
        if "kill_where" not in table:
            raise UserError(f"{where}.count: goes with kill_where")
        kw["count"] = _whole(table["count"], f"{where}.count", 1, len(agent_names))
    if "add" in table:
        pts = table["add"]
        if not isinstance(pts, list) or not pts or len(pts) > 1000:
            raise UserError(f"{where}.add: must be a list of 1 to 1000 [x, y] points")
        out = []
        for k, p in enumerate(pts):
            ok = isinstance(p, list) and len(p) == 2
            ok = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in p)
            if not ok:
                raise UserError(f"{where}.add[{k}]: must be a finite [x, y]")
            out.append((float(p[0]), float(p[1])))
        kw["add"] = tuple(out)
    event = Event(**kw)
    check_event(event, where, agent_names, max_steps)
    return event


def check_event(ev: Event, where: str, agent_names: Sequence[str], max_steps: int) -> None:
    """The rules an event obeys whoever built it (a file, ``--kill``, Python); UserError naming the field."""
    if (ev.step is None) == (ev.when is None):
        raise UserError(f"{where}: give exactly one of 'step' and 'when'")
    if ev.step is not None and not 0 <= ev.step < max_steps:
        raise UserError(
            f"{where}.step: step {ev.step} is after the episode's last step (episode.max_steps is {max_steps}, "
            f"so events may fire at steps 0..{max_steps - 1})"
            if ev.step >= max_steps
            else f"{where}.step: must be >= 0, got {ev.step}"
        )
    if ev.when is not None:
        parse_condition(ev.when, f"{where}.when")
    known = set(agent_names)
    for key in ("kill", "revive"):
        for name in getattr(ev, key):
            if name not in known:
                shown = f"{agent_names[0]} .. {agent_names[-1]}" if agent_names else "none"
                raise UserError(f"{where}.{key}: unknown agent {name!r} (agents are {shown})")
    if not 0 <= ev.kill_random <= len(agent_names):
        raise UserError(f"{where}.kill_random: must be in 1..{len(agent_names)} (the swarm), got {ev.kill_random}")
    if ev.kill_where is not None and ev.kill_where not in WHERE:
        raise UserError(f"{where}.kill_where: must be one of {', '.join(WHERE)}, got {ev.kill_where!r}")
    if not (ev.kill or ev.kill_random or ev.kill_where or ev.revive or ev.add):
        raise UserError(f"{where}: does nothing (give kill, kill_random, kill_where, revive or add)")


def _whole(v: Any, where: str, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise UserError(f"{where}: must be a whole number in {lo}..{hi}, got {v!r}")
    return int(v)


def _names(v: Any, where: str, agent_names: Sequence[str]) -> list[str]:
    if not isinstance(v, list):
        raise UserError(f"{where}: must be an array, got {_tname(v)}")
    if not v:
        raise UserError(f"{where}: names no agent")
    for k, name in enumerate(v):
        if not isinstance(name, str):
            raise UserError(f"{where}[{k}]: must be a string, got {_tname(name)}")
    return list(v)


def _tname(v: Any) -> str:
    """The TOML name of a value's type, for messages."""
    for kind, name in ((bool, "boolean"), (int, "integer"), (float, "float"), (str, "string")):
        if isinstance(v, kind):
            return name
    return "array" if isinstance(v, list) else "table" if isinstance(v, Mapping) else type(v).__name__


def parse_condition(text: Any, where: str) -> tuple[str, str, float]:
    """``"connected_coverage >= 0.6"`` -> ``("connected_coverage", ">=", 0.6)``; UserError naming ``where``."""
    m = _CONDITION.fullmatch(text) if isinstance(text, str) else None
    if m is None:
        raise UserError(f"{where}: expected 'METRIC OP NUMBER' such as 'connected_coverage >= 0.6', got {text!r}")
    metric, op, num = m.groups()
    if metric not in CONDITION_METRICS:
        raise UserError(f"{where}: unknown metric {metric!r} (one of {', '.join(CONDITION_METRICS)})")
    try:
        value = float(num)
    except ValueError:
        raise UserError(f"{where}: {num!r} is not a number") from None
    if not math.isfinite(value):
        raise UserError(f"{where}: the threshold must be finite, got {num!r}")
    return metric, op, value


def holds(condition: tuple[str, str, float], metrics: Mapping[str, float]) -> bool:
    metric, op, value = condition
    return bool(_OPS[op](float(metrics[metric]), value))


def degrees(n: int, edges: np.ndarray) -> np.ndarray:
    """Links per live UAV in the comm graph."""
    deg = np.zeros(n, dtype=np.int64)
    if len(edges):
        np.add.at(deg, edges[:, 0], 1)
        np.add.at(deg, edges[:, 1], 1)
    return deg


def articulation_points(n: int, edges: np.ndarray) -> np.ndarray:
    """Cut vertices of the graph (Hopcroft-Tarjan low-link, iterative), as a sorted index array."""
    adj: list[list[int]] = [[] for _ in range(n)]
    for a, b in np.asarray(edges, dtype=np.int64).reshape(-1, 2).tolist():
        adj[a].append(b)
        adj[b].append(a)
    disc = [-1] * n
    low = [0] * n
    cut = set()
    clock = 0
    for root in range(n):
        if disc[root] != -1:
            continue
        disc[root] = low[root] = clock
        clock += 1
        children = 0
        stack = [(root, -1, iter(adj[root]))]
        while stack:
            node, parent, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                stack.pop()
                if parent != -1:
                    low[parent] = min(low[parent], low[node])
                    if stack[-1][1] != -1 and low[node] >= disc[parent]:
                        cut.add(parent)
                continue
            if disc[nxt] == -1:
                disc[nxt] = low[nxt] = clock
                clock += 1
                if node == root:
                    children += 1
                stack.append((nxt, node, iter(adj[nxt])))
            elif nxt != parent:
                low[node] = min(low[node], disc[nxt])
        if children > 1:
            cut.add(root)
    return np.array(sorted(cut), dtype=np.int64)


def choose_victims(rule: str, count: int, n: int, edges: np.ndarray, own_area: np.ndarray) -> list[int]:
    """Live-row indices of the ``count`` UAVs a ``kill_where`` rule hits (fewer if fewer qualify)."""
    deg = degrees(n, edges)
    if rule == "highest_degree":
        order = np.lexsort((np.arange(n), -deg))
    elif rule == "most_coverage":
        order = np.lexsort((np.arange(n), -np.asarray(own_area, dtype=float)))
    else:  # articulation_point
        cut = articulation_points(n, edges)
        order = cut[np.lexsort((cut, -deg[cut]))] if len(cut) else cut
    return [int(i) for i in order[:count]]


def random_victims(k: int, live: Sequence[int], rng: np.random.Generator) -> list[int]:
    """``k`` of the ``live`` world indices, drawn without replacement (all of them if fewer)."""
    live = list(live)
    if k >= len(live):
        return live
    return sorted(int(i) for i in rng.choice(np.array(live), size=k, replace=False))


#: ``--fault`` kinds that are one-off events (the others are fault processes, :mod:`sandbox.core.faults`).
EVENT_KINDS = ("kill", "kill_random", "kill_where", "revive", "add")


def parse_event_spec(spec: str, agent_names: Sequence[str], max_steps: int, arg: str = "--fault") -> Event:
    """A one-off event from the command line, e.g. ``kill_random:step=75,count=2``,
    ``kill_where:when=connected_coverage>=0.6,rule=articulation_point,count=1``,
    ``kill:step=75,agents=uav_2|uav_5``, ``revive:step=100,agents=uav_2``, ``add:step=90,at=0.1;0.2/0.3;0.4``."""
    kind, _, rest = (spec or "").partition(":")
    kind = kind.strip()
    table: dict[str, Any] = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise UserError(f"{arg}: expected KIND:key=value,... such as kill_random:step=75,count=2, got {spec!r}")
        table[key.strip()] = value.strip()
    allowed = {"step", "when"} | {
        "kill": {"agents"},
        "revive": {"agents"},
        "kill_random": {"count"},
        "kill_where": {"rule", "count"},
        "add": {"at"},
    }[kind]
    for key in table:
        if key not in allowed:
            raise UserError(f"{arg}: {key}: not a parameter of {kind} (parameters: {', '.join(sorted(allowed))})")
    out: dict[str, Any] = {}
    if "step" in table:
        out["step"] = _spec_int(table["step"], f"{arg}: step")
    if "when" in table:
        out["when"] = table["when"]
    if kind in ("kill", "revive"):
        out[kind] = [n for n in table.get("agents", "").split("|") if n]
    elif kind == "kill_random":
        out["kill_random"] = _spec_int(table.get("count", "1"), f"{arg}: count")
    elif kind == "kill_where":
        out["kill_where"] = table.get("rule")
        out["count"] = _spec_int(table.get("count", "1"), f"{arg}: count")
    else:
        try:
            out["add"] = [[float(c) for c in p.split(";")] for p in table.get("at", "").split("/") if p]
        except ValueError:
            raise UserError(f"{arg}: at: expected points x;y/x;y, got {table.get('at')!r}") from None
    try:
        return event_from_table(out, arg, agent_names, max_steps)
    except UserError as exc:
        raise UserError(f"{exc} (in {spec!r})") from None


def _spec_int(text: str, where: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise UserError(f"{where}: must be a whole number, got {text!r}") from None
