"""Scenario files: TOML read with ``tomllib`` into a frozen, validated dataclass.

Every problem is reported as a :class:`ScenarioError` whose message names the
file, the key and what is wrong, so the CLI can print one line and exit.
Unknown keys are errors, not warnings.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import shapely
from shapely.validation import explain_validity

from .errors import UserError
from .geometry import raster_shape

Point = tuple[float, float]
Ring = tuple[Point, ...]

#: Largest |coordinate| of world.bounds: beyond it pymunk and the distance
#: computations lose precision or overflow.
MAX_COORD = 1e6
#: Smallest radius / range, relative to the world's shorter side.
MIN_RELATIVE_SIZE = 1e-6
#: Most cells the fast reward path's raster of the target may need.
MAX_RASTER_CELLS = 25_000_000


class ScenarioError(UserError, ValueError):
    """A scenario file is unreadable or invalid; ``str()`` is one line."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        where = f"{source}: {key}: " if key else f"{source}: "
        super().__init__(where + problem)


@dataclass(frozen=True)
class Event:
    """Scripted failure injection: kill these agents before the given step."""

    step: int
    kill: tuple[str, ...]


@dataclass(frozen=True)
class Scenario:
    """One coverage task: world, swarm, target and episode settings.

    Distances are in the paper's plane units (Section 3.1: each quadrant is
    one unit, so the default bounds are [-1, 1] x [-1, 1]).
    """

    name: str
    bounds: tuple[float, float, float, float]
    count: int
    coverage_radius: float
    comm_range: float
    target: Ring
    description: str = ""
    dt: float = 0.1
    body_radius: float = 0.03
    spawn: str | tuple[Point, ...] = "random"
    holes: tuple[Ring, ...] = ()
    placement: str = "fixed"
    rotation: str = "fixed"
    collision_discount: float = 0.99
    max_steps: int = 150
    events: tuple[Event, ...] = ()
    source: str = field(default="<memory>", compare=False)

    @property
    def agent_names(self) -> list[str]:
        return [f"uav_{i}" for i in range(self.count)]

    def target_polygon(self) -> shapely.Polygon:
        """The target as a shapely polygon, in scenario coordinates."""
        return shapely.Polygon(self.target, self.holes)

    def with_changes(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced and re-validated."""
        data = {f: getattr(self, f) for f in self.__dataclass_fields__}
        data.update(changes)
        scenario = Scenario(**data)
        validate(scenario)
        return scenario

    def summary(self) -> str:
        poly = self.target_polygon()
        w = self.bounds[2] - self.bounds[0]
        h = self.bounds[3] - self.bounds[1]
        return (
            f"{self.name}: {self.count} UAVs, r={self.coverage_radius:g}, "
            f"comm={self.comm_range:g}, target area {poly.area:.3f} "
            f"({len(self.holes)} holes, {self.placement}), world {w:g}x{h:g}, "
            f"{self.max_steps} steps, {len(self.events)} events"
        )


_SCHEMA: dict[str, set[str]] = {
    "": {"name", "description", "world", "agents", "target", "reward", "episode", "events"},
    "world": {"bounds", "dt"},
    "agents": {"count", "coverage_radius", "comm_range", "body_radius", "spawn"},
    "target": {"polygon", "holes", "placement", "rotation"},
    "reward": {"collision_discount"},
    "episode": {"max_steps"},
    "events": {"step", "kill"},
}
_REQUIRED: dict[str, set[str]] = {
    "": {"name", "world", "agents", "target"},
    "world": {"bounds"},
    "agents": {"count", "coverage_radius", "comm_range"},
    "target": {"polygon"},
    "events": {"step", "kill"},
}


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate one scenario file; raises :class:`ScenarioError`."""
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ScenarioError(source, "", f"cannot read file ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(source, "", f"not UTF-8 text (byte {exc.start})") from None
    return parse_scenario(text, source)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Parse TOML text into a validated :class:`Scenario`."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, "", f"invalid TOML ({exc})") from None
    return scenario_from_dict(data, source)


def scenario_from_dict(data: dict[str, Any], source: str = "<dict>") -> Scenario:
    """Build a validated :class:`Scenario` from already-parsed TOML data."""
    _check_keys(data, "", source)
    for table in ("world", "agents", "target", "reward", "episode"):
        if table in data:
            if not isinstance(data[table], dict):
                raise ScenarioError(source, table, f"must be a table, got {_tname(data[table])}")
            _check_keys(data[table], table, source)
    world = data["world"]
    agents = data["agents"]
    target = data["target"]
    reward = data.get("reward", {})
    episode = data.get("episode", {})

    bounds = _floats(world["bounds"], "world.bounds", source, length=4)
    count = _int(agents["count"], "agents.count", source)
    kwargs: dict[str, Any] = dict(
        name=_str(data["name"], "name", source),
        description=_str(data.get("description", ""), "description", source),
        bounds=tuple(bounds),
        dt=_float(world.get("dt", 0.1), "world.dt", source),
        count=count,
        coverage_radius=_float(agents["coverage_radius"], "agents.coverage_radius", source),
        comm_range=_float(agents["comm_range"], "agents.comm_range", source),
        body_radius=_float(agents.get("body_radius", 0.03), "agents.body_radius", source),
        target=_ring(target["polygon"], "target.polygon", source),
        holes=tuple(
            _ring(h, f"target.holes[{i}]", source)
            for i, h in enumerate(_list(target.get("holes", []), "target.holes", source))
        ),
        placement=_choice(target.get("placement", "fixed"), "target.placement", source, ("fixed", "random")),
        rotation=_choice(target.get("rotation", "fixed"), "target.rotation", source, ("fixed", "random")),
        collision_discount=_float(reward.get("collision_discount", 0.99), "reward.collision_discount", source),
        max_steps=_int(episode.get("max_steps", 150), "episode.max_steps", source),
        source=source,
    )
    spawn = agents.get("spawn", "random")
    if isinstance(spawn, str):
        kwargs["spawn"] = _choice(spawn, "agents.spawn", source, ("random",))
    else:
        pts = _list(spawn, "agents.spawn", source)
        kwargs["spawn"] = tuple(tuple(_floats(p, f"agents.spawn[{i}]", source, length=2)) for i, p in enumerate(pts))
    events = []
    for i, ev in enumerate(_list(data.get("events", []), "events", source)):
        key = f"events[{i}]"
        if not isinstance(ev, dict):
            raise ScenarioError(source, key, f"must be a table, got {_tname(ev)}")
        _check_keys(ev, "events", source, shown=key)
        names = _list(ev["kill"], f"{key}.kill", source)
        events.append(
            Event(
                step=_int(ev["step"], f"{key}.step", source),
                kill=tuple(_str(n, f"{key}.kill[{j}]", source) for j, n in enumerate(names)),
            )
        )
    kwargs["events"] = tuple(events)
    scenario = Scenario(**kwargs)
    validate(scenario)
    return scenario


def validate(s: Scenario) -> None:
    """Check the semantic rules a scenario must obey (types already checked)."""
    src = s.source
    xmin, ymin, xmax, ymax = s.bounds
    if not (xmin < xmax and ymin < ymax):
        raise ScenarioError(src, "world.bounds", f"need xmin < xmax and ymin < ymax, got {list(s.bounds)}")
    if max(abs(b) for b in s.bounds) > MAX_COORD:
        raise ScenarioError(src, "world.bounds", f"coordinates must lie within +-{MAX_COORD:g}, got {list(s.bounds)}")
    if not 0 < s.dt <= 1.0:
        raise ScenarioError(src, "world.dt", f"must be in (0, 1] seconds, got {s.dt}")
    if s.count < 1:
        raise ScenarioError(src, "agents.count", f"must be at least 1, got {s.count}")
    if s.count > 5000:
        raise ScenarioError(src, "agents.count", f"at most 5000 supported, got {s.count}")
    for key, value in (
        ("agents.coverage_radius", s.coverage_radius),
        ("agents.comm_range", s.comm_range),
        ("agents.body_radius", s.body_radius),
    ):
        if not value > 0:
            raise ScenarioError(src, key, f"must be > 0, got {value}")
        if value < MIN_RELATIVE_SIZE * min(xmax - xmin, ymax - ymin):
            raise ScenarioError(src, key, f"{value:g} is too small for a world of this size")
    diagonal = math.hypot(xmax - xmin, ymax - ymin)
    if s.coverage_radius > diagonal:
        raise ScenarioError(
            src, "agents.coverage_radius", f"{s.coverage_radius:g} is larger than the world's diagonal {diagonal:g}"
        )
    if 2 * s.body_radius >= min(xmax - xmin, ymax - ymin):
        raise ScenarioError(src, "agents.body_radius", "a UAV body does not fit inside the bounds")
    if not 0 < s.collision_discount <= 1:
        raise ScenarioError(src, "reward.collision_discount", f"must be in (0, 1], got {s.collision_discount}")
    if s.max_steps < 1:
        raise ScenarioError(src, "episode.max_steps", f"must be at least 1, got {s.max_steps}")

    poly = _check_polygon(s.target, "target.polygon", src)
    world = shapely.box(xmin, ymin, xmax, ymax)
    for i, ring in enumerate(s.holes):
        key = f"target.holes[{i}]"
        hole = _check_polygon(ring, key, src)
        if not poly.contains(hole):
            raise ScenarioError(src, key, "hole is not strictly inside target.polygon")
    full = s.target_polygon()
    if not full.is_valid:
        raise ScenarioError(src, "target.holes", f"holes make the target invalid ({explain_validity(full)})")
    if full.area <= 1e-9:
        raise ScenarioError(src, "target.holes", "holes leave the target with zero area")
    minx, miny, maxx, maxy = poly.bounds
    rows, cols = raster_shape(poly.bounds, s.coverage_radius)
    cells = rows * cols
    if cells > MAX_RASTER_CELLS:
        raise ScenarioError(
            src,
            "agents.coverage_radius",
            f"too small for this target: the fast reward path would need {cells:.3g} raster cells "
            f"(at most {MAX_RASTER_CELLS:.3g})",
        )
    # how far the polygon reaches from its centroid: what a rotation about the centroid sweeps
    reach = max(math.dist(poly.centroid.coords[0], c) for c in poly.exterior.coords)
    if s.placement == "random" and s.rotation == "random":
        if 2 * reach > min(xmax - xmin, ymax - ymin) + 1e-9:
            raise ScenarioError(
                src, "target.polygon", "too large to be rotated and placed at random inside world.bounds"
            )
    elif s.placement == "random":
        if maxx - minx > xmax - xmin + 1e-9 or maxy - miny > ymax - ymin + 1e-9:
            raise ScenarioError(src, "target.polygon", "larger than world.bounds, cannot be placed at random")
    elif not world.buffer(1e-9).contains(poly):
        raise ScenarioError(src, "target.polygon", f"extends outside world.bounds {list(s.bounds)}")
    elif s.rotation == "random":  # rotated about its centroid at a fixed place: the swept disk must fit
        if not world.buffer(1e-9).contains(poly.centroid.buffer(reach, quad_segs=32)):
            raise ScenarioError(src, "target.rotation", "a random rotation about the centroid would leave world.bounds")

    if isinstance(s.spawn, tuple):
        if len(s.spawn) != s.count:
            raise ScenarioError(src, "agents.spawn", f"has {len(s.spawn)} positions but agents.count is {s.count}")
        for i, (x, y) in enumerate(s.spawn):
            r = s.body_radius
            if not (xmin + r <= x <= xmax - r and ymin + r <= y <= ymax - r):
                raise ScenarioError(src, f"agents.spawn[{i}]", f"({x}, {y}) is outside world.bounds")
    names = set(s.agent_names)
    for i, ev in enumerate(s.events):
        if ev.step < 0:
            raise ScenarioError(src, f"events[{i}].step", f"must be >= 0, got {ev.step}")
        for name in ev.kill:
            if name not in names:
                raise ScenarioError(
                    src, f"events[{i}].kill", f"unknown agent '{name}' (agents are uav_0 .. uav_{s.count - 1})"
                )


def _check_polygon(ring: Ring, key: str, src: str) -> shapely.Polygon:
    if len(ring) < 3:
        raise ScenarioError(src, key, f"needs at least 3 points, got {len(ring)}")
    for i, (x, y) in enumerate(ring):
        if max(abs(x), abs(y)) > MAX_COORD:
            raise ScenarioError(src, f"{key}[{i}]", f"coordinates must lie within +-{MAX_COORD:g}, got ({x}, {y})")
    poly = shapely.Polygon(ring)
    if not poly.is_valid:
        raise ScenarioError(src, key, f"invalid polygon: {explain_validity(poly)}")
    if poly.area <= 1e-9:
        raise ScenarioError(src, key, "polygon has zero area")
    return poly


def _check_keys(table: dict[str, Any], schema: str, src: str, shown: str | None = None) -> None:
    prefix = shown if shown is not None else schema
    dot = prefix + "." if prefix else ""
    unknown = sorted(set(table) - _SCHEMA[schema])
    if unknown:
        allowed = ", ".join(sorted(_SCHEMA[schema]))
        raise ScenarioError(src, dot + unknown[0], f"unknown key (allowed here: {allowed})")
    missing = sorted(_REQUIRED.get(schema, set()) - set(table))
    if missing:
        raise ScenarioError(src, dot + missing[0], "required key is missing")


def _tname(v: Any) -> str:
    return {dict: "table", list: "array", str: "string", bool: "boolean", int: "integer", float: "float"}.get(
        type(v), type(v).__name__
    )


def _str(v: Any, key: str, src: str) -> str:
    if not isinstance(v, str):
        raise ScenarioError(src, key, f"must be a string, got {_tname(v)}")
    return v


def _int(v: Any, key: str, src: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ScenarioError(src, key, f"must be an integer, got {_tname(v)}")
    return v


def _float(v: Any, key: str, src: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(src, key, f"must be a number, got {_tname(v)}")
    if not math.isfinite(v):
        raise ScenarioError(src, key, f"must be finite, got {v}")
    return float(v)


def _list(v: Any, key: str, src: str) -> list[Any]:
    if not isinstance(v, list):
        raise ScenarioError(src, key, f"must be an array, got {_tname(v)}")
    return v


def _floats(v: Any, key: str, src: str, length: int) -> list[float]:
    items = _list(v, key, src)
    if len(items) != length:
        raise ScenarioError(src, key, f"must have {length} numbers, got {len(items)}")
    return [_float(x, f"{key}[{i}]", src) for i, x in enumerate(items)]


def _ring(v: Any, key: str, src: str) -> Ring:
    pts = _list(v, key, src)
    ring = tuple(tuple(_floats(p, f"{key}[{i}]", src, length=2)) for i, p in enumerate(pts))
    if len(ring) > 1 and ring[0] == ring[-1]:
        ring = ring[:-1]
    return ring  # type: ignore[return-value]


def _choice(v: Any, key: str, src: str, options: tuple[str, ...]) -> str:
    s = _str(v, key, src)
    if s not in options:
        raise ScenarioError(src, key, f"must be one of {', '.join(repr(o) for o in options)}, got {s!r}")
    return s
