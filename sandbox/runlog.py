"""A run as data: its scenario, seed, policy, the actions taken and the edits made, in a small JSON file.

The file is human-readable and versioned (``format``/``version``)::

    {"format": "ddmdac-run", "version": 1,
     "scenario": {...every Scenario field...}, "seed": 0, "reward_path": "exact",
     "policy": "lloyd",
     "actions": [{"uav_0": 3, "uav_1": [0.25, -1.0], ...}, ...],   # one dict per step
     "log": [{"t": 60, "kind": "kill", "names": ["uav_2"]},        # edits between steps
             {"t": 61, "kind": "add", "pos": [0.1, 0.2]},
             {"t": 62, "kind": "grab", "name": "uav_1", "pos": [0.0, 0.0]},
             {"t": 62, "kind": "drag", "pos": [0.3, 0.1]},
             {"t": 70, "kind": "release"},
             {"t": 80, "kind": "policy", "name": "random"}]}

An edit logged at ``t`` was made once ``t`` steps had been taken, before
step ``t + 1``. Replaying the actions and edits from ``reset(seed)`` gives
the run again bit for bit (the env is deterministic). Bad files are refused
with one line naming the file, the field and the problem.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .core.errors import UserError
from .core.scenario import Event, Scenario, validate
from .files import atomic_write_bytes

FORMAT = "ddmdac-run"
VERSION = 1
#: Largest run file read (bytes) and longest run (steps).
MAX_BYTES = 64 * 1024 * 1024
MAX_STEPS = 1_000_000
KINDS = {
    "kill": ("names",),
    "add": ("pos",),
    "grab": ("name", "pos"),
    "drag": ("pos",),
    "release": (),
    "policy": ("name",),
    "inject": ("spec",),
    "target": ("pos",),
}


def scenario_to_dict(s: Scenario) -> dict[str, Any]:
    """Every field of the scenario as plain JSON values."""
    d = dataclasses.asdict(s)
    d.pop("source", None)
    return d


def scenario_from_dict(d: Any, where: str) -> Scenario:
    """The inverse of :func:`scenario_to_dict`, checked as a scenario file is."""
    if not isinstance(d, dict):
        raise UserError(f"{where}: scenario: must be an object")
    names = {f.name for f in dataclasses.fields(Scenario)} - {"source"}
    unknown = set(d) - names
    if unknown:
        raise UserError(f"{where}: scenario: unknown field {sorted(unknown)[0]!r}")
    try:
        kw = dict(d)
        kw["bounds"] = tuple(float(v) for v in kw["bounds"])
        kw["target"] = tuple(tuple(float(v) for v in p) for p in kw["target"])
        kw["holes"] = tuple(tuple(tuple(float(v) for v in p) for p in h) for h in kw.get("holes", ()))
        if not isinstance(kw.get("spawn", "random"), str):
            kw["spawn"] = tuple(tuple(float(v) for v in p) for p in kw["spawn"])
        kw["events"] = tuple(
            Event(step=int(e["step"]), kill=tuple(str(n) for n in e["kill"])) for e in kw.get("events", ())
        )
        s = Scenario(**kw, source=f"{where}:scenario")
    except (KeyError, TypeError, ValueError) as exc:
        raise UserError(f"{where}: scenario: malformed ({type(exc).__name__}: {exc})") from None
    validate(s)
    return s


def action_to_json(a: Any) -> int | list[float]:
    """An action as the env took it: a discrete index, or a thrust 2-vector."""
    arr = np.asarray(a)
    return int(arr) if arr.ndim == 0 else [float(v) for v in arr.reshape(-1)]


def save(path: str | os.PathLike[str], run: dict[str, Any]) -> Path:
    """Write a run (the dict :meth:`Session.to_run` makes) atomically."""
    data = {"format": FORMAT, "version": VERSION, **run}
    return atomic_write_bytes(path, (json.dumps(data, separators=(",", ":")) + "\n").encode())


def load(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read and check a run file; every problem is one UserError line naming the file and the field."""
    p = Path(path)
    where = str(p)
    if not p.is_file():
        raise UserError(f"{where}: no such run file" if not p.exists() else f"{where}: not a regular file")
    if p.stat().st_size > MAX_BYTES:
        raise UserError(f"{where}: larger than {MAX_BYTES // 2**20} MB; not a run file")
    try:
        data = json.loads(p.read_bytes())
    except (ValueError, RecursionError) as exc:
        raise UserError(f"{where}: not valid JSON ({str(exc).splitlines()[0][:120]})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise UserError(f"{where}: format: not a {FORMAT} file")
    if data.get("version") != VERSION:
        raise UserError(f"{where}: version: {data.get('version')!r} is not supported (this build reads {VERSION})")
    scenario = scenario_from_dict(data.get("scenario"), where)
    seed = data.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"{where}: seed: must be a whole number >= 0, got {seed!r}")
    if data.get("reward_path") not in ("exact", "fast"):
        raise UserError(f"{where}: reward_path: must be 'exact' or 'fast', got {data.get('reward_path')!r}")
    if not isinstance(data.get("policy"), str):
        raise UserError(f"{where}: policy: must be a policy name")
    actions = data.get("actions")
    if not isinstance(actions, list) or len(actions) > MAX_STEPS:
        raise UserError(f"{where}: actions: must be a list of at most {MAX_STEPS} steps")
    for k, step in enumerate(actions):
        _check_actions(step, f"{where}: actions[{k}]")
    log = data.get("log")
    if not isinstance(log, list):
        raise UserError(f"{where}: log: must be a list")
    last = 0
    for k, entry in enumerate(log):
        _check_entry(entry, f"{where}: log[{k}]", len(actions))
        if entry["t"] < last:
            raise UserError(f"{where}: log[{k}].t: entries must be in step order")
        last = entry["t"]
    return {**data, "scenario": scenario}


def _check_actions(step: Any, where: str) -> None:
    if not isinstance(step, dict):
        raise UserError(f"{where}: must be an object of agent -> action")
    for name, a in step.items():
        ok = (isinstance(a, int) and not isinstance(a, bool) and 0 <= a <= 4) or (
            isinstance(a, list) and len(a) == 2 and all(_finite(v) for v in a)
        )
        if not ok or not name.startswith("uav_"):
            raise UserError(f"{where}.{name}: must be an action 0..4 or a finite [fx, fy]")


def _check_entry(entry: Any, where: str, steps: int) -> None:
    if not isinstance(entry, dict) or entry.get("kind") not in KINDS:
        raise UserError(f"{where}.kind: must be one of {', '.join(KINDS)}")
    t = entry.get("t")
    if isinstance(t, bool) or not isinstance(t, int) or not 0 <= t <= steps:
        raise UserError(f"{where}.t: must be a step in 0..{steps}, got {t!r}")
    for key in KINDS[entry["kind"]]:
        v = entry.get(key)
        if key == "pos" and not (isinstance(v, list) and len(v) == 2 and all(_finite(x) for x in v)):
            raise UserError(f"{where}.pos: must be a finite [x, y]")
        if key in ("name", "spec") and not isinstance(v, str):
            raise UserError(f"{where}.{key}: must be a string")
        if key == "names" and not (isinstance(v, list) and v and all(isinstance(n, str) for n in v)):
            raise UserError(f"{where}.names: must be a non-empty list of agent names")


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
