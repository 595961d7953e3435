"""Scenario files: TOML read with ``tomllib`` into a frozen, validated dataclass.

Every problem is reported as a :class:`ScenarioError` whose message names the
file, the key and what is wrong, so the CLI can print one line and exit.
Unknown keys are errors, not warnings.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.validation import explain_validity

from .errors import UserError
from .events import Event, check_event, event_from_table
from .faults import Fault, fault_from_table
from .motion import Motion, check_motion, read_motion
from .raster import raster_shape
from .scenario_fields import (
    MAX_FILE_BYTES,
    MAX_HOLES,
    MAX_VERTICES,
    Point,
    Ring,
    ScenarioError,
    read_array,
    read_choice,
    read_holes,
    read_int,
    read_number,
    read_numbers,
    read_ring,
    read_str,
    read_text,
    read_toml,
    type_name,
)

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_HOLES",
    "MAX_VERTICES",
    "Event",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "parse_scenario",
    "scenario_from_dict",
    "validate",
]

#: Largest |coordinate| of world.bounds: beyond it pymunk and the distance
#: computations lose precision or overflow.
MAX_COORD = 1e6
#: Smallest radius / range, relative to the world's shorter side.
MIN_RELATIVE_SIZE = 1e-6
#: Most cells the fast reward path's raster of the target may need: 4 M cells
#: take about 2 s and 400 MB to build (a 1000-UAV swarm at the paper's density needs 2.5 M).
MAX_RASTER_CELLS = 4_000_000
#: Most ``[[events]]`` entries, and most ``[[faults]]``.
MAX_EVENTS = 10_000
MAX_FAULTS = 100
#: Most UAVs in a swarm.
MAX_AGENTS = 5_000
#: Longest episode a scenario file may ask for (``episode.max_steps``).
MAX_FILE_STEPS = 1_000_000
#: Longest episode at all: a :class:`~sandbox.session.Session` runs up to 10**9 steps.
MAX_STEPS = 10**9
#: Time step range in seconds: below 1e-4 an episode barely moves; above 1 the physics tunnels.
DT_RANGE = (1e-4, 1.0)
#: Largest share of the world's area the UAV bodies may cover together, so they have room to move.
MAX_BODY_SHARE = 0.30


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
    faults: tuple[Fault, ...] = ()
    motion: Motion | None = None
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
            f"{self.max_steps} steps, {len(self.events)} events, {len(self.faults)} faults"
        )


_SCHEMA: dict[str, set[str]] = {
    "": {"name", "description", "world", "agents", "target", "reward", "episode", "events", "faults"},
    "world": {"bounds", "dt"},
    "agents": {"count", "coverage_radius", "comm_range", "body_radius", "spawn"},
    "target": {"polygon", "holes", "placement", "rotation", "motion"},
    "reward": {"collision_discount"},
    "episode": {"max_steps"},
}
_REQUIRED: dict[str, set[str]] = {
    "": {"name", "world", "agents", "target"},
    "world": {"bounds"},
    "agents": {"count", "coverage_radius", "comm_range"},
    "target": {"polygon"},
}


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate one scenario file; raises :class:`ScenarioError`.

    Only regular files up to :data:`MAX_FILE_BYTES` are read: a FIFO, a
    device such as ``/dev/zero`` or a folder is refused without reading it.
    """
    source = str(path)
    return parse_scenario(read_text(path, source), source)


def parse_scenario(text: str, source: str = "<string>") -> Scenario:
    """Parse TOML text into a validated :class:`Scenario`."""
    data = read_toml(text, source)
    return scenario_from_dict(data, source)


def scenario_from_dict(data: dict[str, Any], source: str = "<dict>") -> Scenario:
    """Build a validated :class:`Scenario` from already-parsed TOML data."""
    _check_keys(data, "", source)
    for table in ("world", "agents", "target", "reward", "episode"):
        if table in data:
            if not isinstance(data[table], dict):
                raise ScenarioError(source, table, f"must be a table, got {type_name(data[table])}")
            _check_keys(data[table], table, source)
    world = data["world"]
    agents = data["agents"]
    target = data["target"]
    reward = data.get("reward", {})
    episode = data.get("episode", {})

    bounds = read_numbers(world["bounds"], "world.bounds", source, length=4)
    count = read_int(agents["count"], "agents.count", source)
    kwargs: dict[str, Any] = dict(
        name=read_str(data["name"], "name", source),
        description=read_str(data.get("description", ""), "description", source),
        bounds=tuple(bounds),
        dt=read_number(world.get("dt", 0.1), "world.dt", source),
        count=count,
        coverage_radius=read_number(agents["coverage_radius"], "agents.coverage_radius", source),
        comm_range=read_number(agents["comm_range"], "agents.comm_range", source),
        body_radius=read_number(agents.get("body_radius", 0.03), "agents.body_radius", source),
        target=read_ring(target["polygon"], "target.polygon", source),
        holes=read_holes(target.get("holes", []), target["polygon"], source),
        placement=read_choice(target.get("placement", "fixed"), "target.placement", source, ("fixed", "random")),
        rotation=read_choice(target.get("rotation", "fixed"), "target.rotation", source, ("fixed", "random")),
        motion=read_motion(target.get("motion"), source),
        collision_discount=read_number(reward.get("collision_discount", 0.99), "reward.collision_discount", source),
        max_steps=read_int(episode.get("max_steps", 150), "episode.max_steps", source),
        source=source,
    )
    if kwargs["max_steps"] > MAX_FILE_STEPS:
        raise ScenarioError(
            source, "episode.max_steps", f"at most {MAX_FILE_STEPS} steps supported, got {kwargs['max_steps']}"
        )
    spawn = agents.get("spawn", "random")
    if isinstance(spawn, str):
        kwargs["spawn"] = read_choice(spawn, "agents.spawn", source, ("random",))
    else:
        pts = read_array(spawn, "agents.spawn", source, most=MAX_AGENTS, what="positions")
        kwargs["spawn"] = tuple(
            tuple(read_numbers(p, f"agents.spawn[{i}]", source, length=2)) for i, p in enumerate(pts)
        )
    tables = read_array(data.get("events", []), "events", source, most=MAX_EVENTS, what="events")
    faults = read_array(data.get("faults", []), "faults", source, most=MAX_FAULTS, what="faults")
    base = Scenario(**kwargs)
    validate(base)  # the swarm and the episode first: events and faults are checked against them
    names, steps = base.agent_names, base.max_steps
    try:
        events = tuple(event_from_table(ev, f"{source}: events[{i}]", names, steps) for i, ev in enumerate(tables))
        faults = tuple(fault_from_table(f, f"{source}: faults[{i}]", names) for i, f in enumerate(faults))
    except UserError as exc:
        raise ScenarioError(source, "", str(exc).removeprefix(f"{source}: ")) from None
    scenario = Scenario(**{**kwargs, "events": events, "faults": faults})
    _check_events(scenario)  # the rest was validated with `base`
    return scenario


def validate(s: Scenario) -> None:
    """Check the semantic rules a scenario must obey (types already checked).

    Linear in the number of vertices, agents and events (numpy and shapely
    work on whole arrays), so a file at every size limit checks in well under
    a second.
    """
    src = s.source
    xmin, ymin, xmax, ymax = s.bounds
    width, height = xmax - xmin, ymax - ymin
    if not (xmin < xmax and ymin < ymax):
        raise ScenarioError(src, "world.bounds", f"need xmin < xmax and ymin < ymax, got {list(s.bounds)}")
    if max(abs(b) for b in s.bounds) > MAX_COORD:
        raise ScenarioError(src, "world.bounds", f"coordinates must lie within +-{MAX_COORD:g}, got {list(s.bounds)}")
    lo, hi = DT_RANGE
    if not lo <= s.dt <= hi:
        raise ScenarioError(src, "world.dt", f"must be in [{lo:g}, {hi:g}] seconds, got {s.dt:g}")
    if s.count < 1:
        raise ScenarioError(src, "agents.count", f"must be at least 1, got {s.count}")
    if s.count > MAX_AGENTS:
        raise ScenarioError(src, "agents.count", f"at most {MAX_AGENTS} supported, got {s.count}")
    for key, value in (
        ("agents.coverage_radius", s.coverage_radius),
        ("agents.comm_range", s.comm_range),
        ("agents.body_radius", s.body_radius),
    ):
        if not value > 0:
            raise ScenarioError(src, key, f"must be > 0, got {value}")
        if value < MIN_RELATIVE_SIZE * min(width, height):
            raise ScenarioError(src, key, f"{value:g} is too small for a world of this size")
    diagonal = math.hypot(width, height)
    if s.coverage_radius > diagonal:
        raise ScenarioError(
            src, "agents.coverage_radius", f"{s.coverage_radius:g} is larger than the world's diagonal {diagonal:g}"
        )
    if 2 * s.body_radius >= min(width, height):
        raise ScenarioError(src, "agents.body_radius", "a UAV body does not fit inside the bounds")
    share = s.count * math.pi * s.body_radius**2 / (width * height)
    if share > MAX_BODY_SHARE:
        raise ScenarioError(
            src,
            "agents.body_radius",
            f"{s.count} bodies of radius {s.body_radius:g} cover {100 * share:.3g}% of the world; "
            f"at most {100 * MAX_BODY_SHARE:g}% leaves them room to move",
        )
    if not 0 < s.collision_discount <= 1:
        raise ScenarioError(src, "reward.collision_discount", f"must be in (0, 1], got {s.collision_discount}")
    if s.max_steps < 1:
        raise ScenarioError(src, "episode.max_steps", f"must be at least 1, got {s.max_steps}")
    if s.max_steps > MAX_STEPS:
        raise ScenarioError(src, "episode.max_steps", f"at most {MAX_STEPS} steps supported, got {s.max_steps}")
    _check_target(s)
    if s.motion is not None:
        check_motion(s.motion, s.target_polygon().bounds, s.bounds, s.source)
    _check_spawn(s)
    _check_events(s)


def _check_target(s: Scenario) -> None:
    src = s.source
    xmin, ymin, xmax, ymax = s.bounds
    vertices = len(s.target) + sum(len(h) for h in s.holes)
    if vertices > MAX_VERTICES:
        raise ScenarioError(
            src, "target", f"has {vertices} vertices; at most {MAX_VERTICES} supported (polygon and holes together)"
        )
    if len(s.holes) > MAX_HOLES:
        raise ScenarioError(src, "target.holes", f"has {len(s.holes)} holes; at most {MAX_HOLES} supported")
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
    centre = np.asarray(poly.centroid.coords[0])
    reach = float(np.hypot(*(np.asarray(s.target, dtype=float) - centre).T).max())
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
        if not world.buffer(1e-9).contains(shapely.Point(centre).buffer(reach, quad_segs=32)):
            raise ScenarioError(src, "target.rotation", "a random rotation about the centroid would leave world.bounds")


def _check_spawn(s: Scenario) -> None:
    if not isinstance(s.spawn, tuple):
        return
    src = s.source
    if len(s.spawn) != s.count:
        raise ScenarioError(src, "agents.spawn", f"has {len(s.spawn)} positions but agents.count is {s.count}")
    xmin, ymin, xmax, ymax = s.bounds
    r = s.body_radius
    pts = np.asarray(s.spawn, dtype=float).reshape(-1, 2)
    inside = (pts[:, 0] >= xmin + r) & (pts[:, 0] <= xmax - r) & (pts[:, 1] >= ymin + r) & (pts[:, 1] <= ymax - r)
    if not inside.all():
        i = int(np.flatnonzero(~inside)[0])
        x, y = s.spawn[i]
        raise ScenarioError(src, f"agents.spawn[{i}]", f"({x}, {y}) is outside world.bounds")


def _check_events(s: Scenario) -> None:
    src = s.source
    if len(s.events) > MAX_EVENTS:
        raise ScenarioError(src, "events", f"has {len(s.events)} events; at most {MAX_EVENTS} supported")
    if len(s.faults) > MAX_FAULTS:
        raise ScenarioError(src, "faults", f"has {len(s.faults)} faults; at most {MAX_FAULTS} supported")
    names = s.agent_names
    try:
        for i, ev in enumerate(s.events):
            check_event(ev, f"{src}: events[{i}]", names, s.max_steps)
        for i, f in enumerate(s.faults):
            if f.agents is not None and not set(f.agents) <= set(names):
                bad = next(a for a in f.agents if a not in names)
                raise UserError(f"{src}: faults[{i}].agents: unknown agent {bad!r}")
    except UserError as exc:
        raise ScenarioError(src, "", str(exc).removeprefix(f"{src}: ")) from None


def _check_polygon(ring: Ring, key: str, src: str) -> shapely.Polygon:
    if len(ring) < 3:
        raise ScenarioError(src, key, f"needs at least 3 points, got {len(ring)}")
    pts = np.asarray(ring, dtype=float)
    far = np.abs(pts).max(axis=1) > MAX_COORD
    if far.any():
        i = int(np.flatnonzero(far)[0])
        x, y = ring[i]
        raise ScenarioError(src, f"{key}[{i}]", f"coordinates must lie within +-{MAX_COORD:g}, got ({x}, {y})")
    poly = shapely.Polygon(pts)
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
