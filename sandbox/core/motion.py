"""A moving target (dynamic area coverage): ``[target] motion`` in a scenario file.

Two kinds, both moving the target as a whole (its shape does not change):

* ``motion = { velocity = [vx, vy] }``: constant velocity in units per
  second; the target bounces off the world's bounds (the velocity component
  that would take it out is reversed), so it always stays inside;
* ``motion = { waypoints = [[x, y], ...], speed = s }``: the target's
  centroid travels from waypoint to waypoint at ``s`` units per second, and
  from the last one back to the first.

The env keeps the target's translation from where the file puts it
(``target_offset``); :func:`advance` moves it by one step.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import UserError
from .scenario_fields import ScenarioError

MAX_WAYPOINTS = 1000
MAX_SPEED = 100.0


@dataclass(frozen=True)
class Motion:
    """How the target moves: a ``velocity`` or a loop of ``waypoints`` at ``speed``."""

    velocity: tuple[float, float] | None = None
    waypoints: tuple[tuple[float, float], ...] = ()
    speed: float = 0.0


def motion_from_table(v: Any, where: str) -> Motion:
    """A Motion from the ``motion`` table; UserError naming the field."""
    if not isinstance(v, Mapping) or not v:
        raise UserError(f"{where}: must be a table with velocity, or waypoints and speed")
    unknown = set(v) - {"velocity", "waypoints", "speed"}
    if unknown:
        raise UserError(f"{where}.{sorted(unknown)[0]}: unknown key (allowed: velocity, waypoints, speed)")
    if ("velocity" in v) == ("waypoints" in v):
        raise UserError(f"{where}: give either velocity or waypoints")
    if "velocity" in v:
        if "speed" in v:
            raise UserError(f"{where}.speed: goes with waypoints, not velocity")
        return Motion(velocity=_point(v["velocity"], f"{where}.velocity", MAX_SPEED))
    pts = v["waypoints"]
    if not isinstance(pts, list) or not 2 <= len(pts) <= MAX_WAYPOINTS:
        raise UserError(f"{where}.waypoints: must be a list of 2 to {MAX_WAYPOINTS} [x, y] points")
    speed = v.get("speed")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0 < speed <= MAX_SPEED:
        raise UserError(f"{where}.speed: must be a number in (0, {MAX_SPEED:g}] (units per second), got {speed!r}")
    way = tuple(_point(p, f"{where}.waypoints[{k}]", 1e6) for k, p in enumerate(pts))
    return Motion(waypoints=way, speed=float(speed))


def _point(p: Any, where: str, most: float) -> tuple[float, float]:
    ok = isinstance(p, (list, tuple)) and len(p) == 2
    ok = ok and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in p)
    if not ok or max(abs(p[0]), abs(p[1])) > most:
        raise UserError(f"{where}: must be a finite [x, y] within +-{most:g}")
    return float(p[0]), float(p[1])


def read_motion(v: Any, source: str) -> Motion | None:
    """``[target] motion`` of a scenario file (None when absent); a ScenarioError naming the field."""
    if v is None:
        return None
    try:
        return motion_from_table(v, f"{source}: target.motion")
    except UserError as exc:
        raise ScenarioError(source, "", str(exc).removeprefix(f"{source}: ")) from None


def check_motion(m: Motion, target_bounds: Sequence[float], world: Sequence[float], source: str) -> None:
    """Waypoints must keep the whole target inside the world; a ScenarioError naming the waypoint."""
    bx0, by0, bx1, by1 = target_bounds
    cx, cy = (bx0 + bx1) / 2, (by0 + by1) / 2
    xmin, ymin, xmax, ymax = world
    for k, (x, y) in enumerate(m.waypoints):
        dx, dy = x - cx, y - cy
        if bx0 + dx < xmin or bx1 + dx > xmax or by0 + dy < ymin or by1 + dy > ymax:
            raise ScenarioError(
                source, f"target.motion.waypoints[{k}]", f"({x:g}, {y:g}) would put the target outside world.bounds"
            )


class MotionState:
    """Where a moving target is in its motion: the current velocity (bounces change it) or waypoint."""

    def __init__(self, m: Motion, centroid: Sequence[float]) -> None:
        self.m = m
        self.velocity = np.array(m.velocity if m.velocity is not None else (0.0, 0.0))
        self.next = 0
        self.home = np.asarray(centroid, dtype=float)  # the centroid where the file puts the target

    def advance(
        self, offset: np.ndarray, target_bounds: Sequence[float], world: Sequence[float], dt: float
    ) -> np.ndarray:
        """The offset one step of ``dt`` seconds later (``target_bounds``: the unmoved target's bounds)."""
        if self.m.velocity is not None:
            new = offset + self.velocity * dt
            lo = np.array(world[:2]) - np.array(target_bounds[:2])
            hi = np.array(world[2:]) - np.array(target_bounds[2:])
            for a in range(2):
                if new[a] < lo[a] or new[a] > hi[a]:
                    self.velocity[a] = -self.velocity[a]
                    new[a] = min(max(new[a], lo[a]), hi[a])
            return new
        left = self.m.speed * dt
        pos = self.home + offset
        for _ in range(len(self.m.waypoints) + 1):  # a step may pass several close waypoints
            if left <= 0:
                break
            goal = np.array(self.m.waypoints[self.next])
            gap = float(np.hypot(*(goal - pos)))
            if gap <= left:
                pos, left = goal, left - gap
                self.next = (self.next + 1) % len(self.m.waypoints)
            else:
                pos, left = pos + (goal - pos) * (left / gap), 0.0
        return pos - self.home
