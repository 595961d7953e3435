"""Writing a :class:`~sandbox.core.scenario.Scenario` back to TOML text.

The inverse of :func:`~sandbox.core.scenario.parse_scenario` for this
schema: ``parse_scenario(scenario_to_toml(s)) == s`` for every valid
scenario. Every field is written, defaults included, so a saved file says
everything it means. Floats are written with ``repr`` (the shortest text
that reads back to the same double), so no coordinate moves by a bit.
The layout follows ``scenarios/default.toml``: top-level ``name`` and
``description``, then ``[world]``, ``[agents]``, ``[target]``, ``[reward]``,
``[episode]``, one ``[[events]]`` table per event and one ``[[faults]]``
table per fault. No TOML writer package is needed for so small a schema.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from .events import Event
from .faults import Fault
from .motion import Motion
from .scenario import Scenario

__all__ = ["scenario_to_toml", "toml_value"]

#: The characters a TOML basic string writes with a short escape.
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:  # other control characters are not allowed raw
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _float(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x))  # "0.5", "1e-05", "1.5e+16": all valid TOML floats


def toml_value(v: Any) -> str:
    """One value as TOML: booleans, integers, floats, strings, arrays (lists and tuples), inline tables."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return _float(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        if not v:
            return "{}"
        return "{ " + ", ".join(f"{_key(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, Sequence):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {type(v).__name__}")


def _key(k: str) -> str:
    """A bare key when TOML allows one, else a quoted key."""
    if k and all(c.isascii() and (c.isalnum() or c in "-_") for c in k):
        return k
    return _string(k)


def _motion(m: Motion) -> dict[str, Any]:
    if m.velocity is not None:
        return {"velocity": list(m.velocity)}
    return {"waypoints": [list(p) for p in m.waypoints], "speed": m.speed}


def _event(ev: Event) -> dict[str, Any]:
    """An event's table, with only the keys that say something (the parser rejects the rest)."""
    table: dict[str, Any] = {}
    if ev.step is not None:
        table["step"] = ev.step
    if ev.when is not None:
        table["when"] = ev.when
    if ev.kill:
        table["kill"] = list(ev.kill)
    if ev.kill_random:
        table["kill_random"] = ev.kill_random
    if ev.kill_where is not None:
        table["kill_where"] = ev.kill_where
        table["count"] = ev.count  # count only goes with kill_where
    if ev.revive:
        table["revive"] = list(ev.revive)
    if ev.add:
        table["add"] = [list(p) for p in ev.add]
    return table


def _fault(f: Fault) -> dict[str, Any]:
    table: dict[str, Any] = {"kind": f.kind, **dict(f.params), "start": f.start}
    if f.end is not None:
        table["end"] = f.end
    if f.agents is not None:
        table["agents"] = list(f.agents)
    return table


def _table(lines: list[str], header: str, table: Mapping[str, Any]) -> None:
    lines.append("")
    lines.append(header)
    lines.extend(f"{_key(k)} = {toml_value(v)}" for k, v in table.items())


def scenario_to_toml(s: Scenario) -> str:
    """The TOML text of ``s``; :func:`~sandbox.core.scenario.parse_scenario` reads it back equal to ``s``."""
    lines = [f"name = {toml_value(s.name)}", f"description = {toml_value(s.description)}"]
    _table(lines, "[world]", {"bounds": list(s.bounds), "dt": s.dt})
    spawn: Any = s.spawn if isinstance(s.spawn, str) else [list(p) for p in s.spawn]
    _table(
        lines,
        "[agents]",
        {
            "count": s.count,
            "coverage_radius": s.coverage_radius,
            "comm_range": s.comm_range,
            "body_radius": s.body_radius,
            "spawn": spawn,
        },
    )
    target: dict[str, Any] = {
        "polygon": [list(p) for p in s.target],
        "holes": [[list(p) for p in ring] for ring in s.holes],
        "placement": s.placement,
        "rotation": s.rotation,
    }
    if s.motion is not None:
        target["motion"] = _motion(s.motion)
    _table(lines, "[target]", target)
    _table(lines, "[reward]", {"collision_discount": s.collision_discount})
    _table(lines, "[episode]", {"max_steps": s.max_steps})
    for ev in s.events:
        _table(lines, "[[events]]", _event(ev))
    for f in s.faults:
        _table(lines, "[[faults]]", _fault(f))
    return "\n".join(lines) + "\n"
