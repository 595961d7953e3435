"""Fault processes: declared in a scenario's ``[[faults]]``, on the command line or from Python.

Each fault has a ``kind``, its parameters, and optionally ``start``/``end``
(steps; active while ``start <= t < end``) and ``agents`` (the UAVs it
touches; a link is touched when either end is). Kinds:

=================  =====================================  ==========================================
kind               parameters                             effect
=================  =====================================  ==========================================
``link_dropout``   ``p``                                  each link fails independently each step
``link_burst``     ``p_fail``, ``mean_outage`` (steps)    per link, a two-state Markov chain
                                                          (Gilbert-Elliott): up -> down with
                                                          ``p_fail``, down -> up with 1/mean_outage
``link_distance``  ``p_at_range``                         a link of length d fails with probability
                                                          ``p_at_range * d / comm_range``
``jam_zone``       ``polygon``                            links with an end inside the polygon fail
``link_cut``       ``pairs`` ([[name, name], ...])        these links fail
``position_noise`` ``std``                                Gaussian noise (plane units) on what a UAV
                                                          observes of its own and its neighbours'
                                                          positions
``blind``          (none)                                 a UAV observes no neighbours
``stale_obs``      ``delay`` (steps)                      a UAV acts on its observation of ``delay``
                                                          steps ago
``weak_thrust``    ``factor``                             thrust scaled by ``factor``
``stuck_action``   ``action`` (0..4)                      the UAV does this action whatever it chose
``wind``           ``force`` ([fx, fy]), ``polygon``      a constant force in units of full thrust
                   (optional)                             (inside the polygon only, if given)
=================  =====================================  ==========================================

Link faults remove edges from the one comm graph (Eq. 2) before the reachable
sets (Algorithm 1) are found, so the reward, the observations and the viewer
all see the same graph. Random draws come from the env's generator, in a fixed
order, so a seed gives the same faults on any engine.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .errors import UserError

#: kind -> {parameter: (required, checker name)}
KINDS: dict[str, dict[str, bool]] = {
    "link_dropout": {"p": True},
    "link_burst": {"p_fail": True, "mean_outage": True},
    "link_distance": {"p_at_range": True},
    "jam_zone": {"polygon": True},
    "link_cut": {"pairs": True},
    "position_noise": {"std": True},
    "blind": {},
    "stale_obs": {"delay": True},
    "weak_thrust": {"factor": True},
    "stuck_action": {"action": True},
    "wind": {"force": True, "polygon": False},
}
#: Kinds that draw random numbers every step.
RANDOM_KINDS = ("link_dropout", "link_burst", "link_distance", "position_noise")
LINK_KINDS = ("link_dropout", "link_burst", "link_distance", "jam_zone", "link_cut")
OBS_KINDS = ("position_noise", "blind", "stale_obs")
THRUST_KINDS = ("weak_thrust", "stuck_action", "wind")
COMMON = ("kind", "start", "end", "agents")
MAX_POLYGON = 1000
MAX_DELAY = 1000


@dataclass(frozen=True)
class Fault:
    """One fault process (see the module docstring); parameters already checked."""

    kind: str
    params: Mapping[str, Any] = field(default_factory=dict)
    start: int = 0
    end: int | None = None
    agents: tuple[str, ...] | None = None

    def active(self, t: int) -> bool:
        return self.start <= t and (self.end is None or t < self.end)

    def describe(self) -> str:
        """One short line for the HUD and reports."""
        shown = {k: v for k, v in self.params.items() if k not in ("polygon", "pairs")}
        bits = [f"{k}={_short(v)}" for k, v in shown.items()]
        if "polygon" in self.params:
            bits.append(f"polygon of {len(self.params['polygon'])}")
        if "pairs" in self.params:
            bits.append(f"{len(self.params['pairs'])} link(s)")
        if self.agents is not None:
            bits.append(f"{len(self.agents)} UAV(s)")
        window = f" steps {self.start}..{'' if self.end is None else self.end - 1}"
        return f"{self.kind}({', '.join(bits)}){window if self.start or self.end is not None else ''}"


def _short(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


# -- parsing ---------------------------------------------------------------------------------
def fault_from_table(table: Any, where: str, agent_names: Sequence[str]) -> Fault:
    """A fault from a ``[[faults]]`` table (or the dict a ``--fault`` spec gives); UserError naming ``where``."""
    if not isinstance(table, Mapping):
        raise UserError(f"{where}: must be a table with a 'kind'")
    kind = table.get("kind")
    if kind not in KINDS:
        raise UserError(f"{where}.kind: unknown fault kind {kind!r} (kinds: {', '.join(KINDS)})")
    spec = KINDS[kind]
    for key in table:
        if key not in COMMON and key not in spec:
            raise UserError(f"{where}.{key}: not a parameter of {kind} (parameters: {', '.join(spec) or 'none'})")
    for key, required in spec.items():
        if required and key not in table:
            raise UserError(f"{where}.{key}: {kind} needs it")
    params = {key: _check(kind, key, table[key], f"{where}.{key}", agent_names) for key in spec if key in table}
    start = _int(table.get("start", 0), f"{where}.start", 0)
    end = table.get("end")
    if end is not None:
        end = _int(end, f"{where}.end", 0)
        if end <= start:
            raise UserError(f"{where}.end: must be after start ({start}), got {end}")
    agents = table.get("agents")
    if agents is not None:
        if not isinstance(agents, list) or not agents:
            raise UserError(f"{where}.agents: must be a non-empty list of agent names")
        agents = tuple(_agent(a, f"{where}.agents", agent_names) for a in agents)
    return Fault(kind=kind, params=params, start=start, end=end, agents=agents)


def parse_fault_spec(spec: str, agent_names: Sequence[str], arg: str = "--fault") -> Fault:
    """``"link_dropout:p=0.1,start=50"`` -> a Fault. Values are numbers, ``a|b|c`` lists of names,
    ``x;y`` points, polygons as ``x;y/x;y/x;y`` and link pairs as ``uav_0-uav_1/uav_2-uav_3``."""
    kind, _, rest = (spec or "").partition(":")
    table: dict[str, Any] = {"kind": kind.strip()}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, sep, value = item.partition("=")
        if not sep:
            raise UserError(f"{arg}: expected KIND:key=value,... such as link_dropout:p=0.1, got {spec!r}")
        table[key.strip()] = _spec_value(key.strip(), value.strip())
    try:
        return fault_from_table(table, arg, agent_names)
    except UserError as exc:
        raise UserError(f"{exc} (in {spec!r})") from None


def _spec_value(key: str, text: str) -> Any:
    if key == "agents":
        return [s for s in text.split("|") if s]
    if key == "pairs":
        return [p.split("-", 1) for p in text.split("/") if p]
    if key == "polygon":
        return [[_num(c) for c in pt.split(";")] for pt in text.split("/") if pt]
    if key == "force":
        return [_num(c) for c in text.split(";")]
    return _num(text)


def _num(text: str) -> Any:
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def _check(kind: str, key: str, v: Any, where: str, agent_names: Sequence[str]) -> Any:
    if key in ("p", "p_fail", "p_at_range"):
        return _float(v, where, 0.0, 1.0)
    if key == "mean_outage":
        return _float(v, where, 1.0, 1e9)
    if key == "std":
        return _float(v, where, 0.0, 1e3)
    if key == "factor":
        return _float(v, where, 0.0, 10.0)
    if key == "delay":
        return _int(v, where, 0, MAX_DELAY)
    if key == "action":
        return _int(v, where, 0, 4)
    if key == "force":
        if not isinstance(v, list) or len(v) != 2:
            raise UserError(f"{where}: must be [fx, fy]")
        return tuple(_float(x, where, -100.0, 100.0) for x in v)
    if key == "polygon":
        return _polygon(v, where)
    if key == "pairs":
        if not isinstance(v, list) or not v:
            raise UserError(f"{where}: must be a non-empty list of [name, name] pairs")
        out = []
        for k, pair in enumerate(v):
            if not isinstance(pair, list) or len(pair) != 2:
                raise UserError(f"{where}[{k}]: must be [name, name]")
            a, b = (_agent(n, f"{where}[{k}]", agent_names) for n in pair)
            if a == b:
                raise UserError(f"{where}[{k}]: a link joins two different UAVs, got {a} twice")
            out.append((a, b))
        return tuple(out)
    raise AssertionError(key)


def _polygon(v: Any, where: str) -> tuple[tuple[float, float], ...]:
    import shapely

    if not isinstance(v, list) or not 3 <= len(v) <= MAX_POLYGON:
        raise UserError(f"{where}: must be a list of 3 to {MAX_POLYGON} [x, y] points")
    pts = []
    for k, p in enumerate(v):
        if not isinstance(p, list) or len(p) != 2:
            raise UserError(f"{where}[{k}]: must be [x, y]")
        pts.append((_float(p[0], f"{where}[{k}]", -1e6, 1e6), _float(p[1], f"{where}[{k}]", -1e6, 1e6)))
    poly = shapely.Polygon(pts)
    if not poly.is_valid or poly.area <= 0:
        raise UserError(f"{where}: not a valid polygon (it crosses itself or has no area)")
    return tuple(pts)


def _float(v: Any, where: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
        raise UserError(f"{where}: must be a number in [{lo:g}, {hi:g}], got {v!r}")
    return float(v)


def _int(v: Any, where: str, lo: int, hi: int = 10**9) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise UserError(f"{where}: must be a whole number in {lo}..{hi}, got {v!r}")
    return int(v)


def _agent(name: Any, where: str, agent_names: Sequence[str]) -> str:
    if not isinstance(name, str) or name not in agent_names:
        shown = f"{agent_names[0]} .. {agent_names[-1]}" if agent_names else "none"
        raise UserError(f"{where}: unknown agent {name!r} (agents are {shown})")
    return name
