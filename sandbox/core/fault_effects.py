"""What active faults do to one step: failed links, changed thrust, altered observations.

:class:`FaultEffects` holds the faults of an episode and the state some of
them carry between steps (the Gilbert-Elliott link states, past
observations). UAVs are referred to by their index in the world (``uav_<i>``).
Draws come from the generator the env passes in, in a fixed order: the faults
in declaration order, and within a fault the links in the order given.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from .faults import LINK_KINDS, OBS_KINDS, THRUST_KINDS, Fault
from .observation import CELL_REACH, shortened


def _index(name: str) -> int:
    return int(name[4:])


class FaultEffects:
    """The fault processes of one episode; call :meth:`reset` at the start of each."""

    def __init__(self, faults: Sequence[Fault], comm_range: float) -> None:
        self.faults: tuple[Fault, ...] = ()
        self.comm_range = float(comm_range)
        self._touch: list[np.ndarray | None] = []
        self._zones: dict[int, Callable[[np.ndarray], np.ndarray]] = {}
        for f in faults:
            self._register(f)
        self.reset()

    def _register(self, f: Fault) -> None:
        k = len(self.faults)
        self.faults += (f,)
        self._touch.append(None if f.agents is None else np.array([_index(a) for a in f.agents]))
        if "polygon" in f.params:
            self._zones[k] = _prepared(f.params["polygon"])

    def add(self, f: Fault) -> None:
        """Start one more fault process in the running episode (its state starts fresh)."""
        self._register(f)
        if f.kind == "link_burst":
            self._down[len(self.faults) - 1] = set()
        if f.kind == "stale_obs" and f.params["delay"] + 1 > (self._past.maxlen or 0):
            self._past = deque(self._past, maxlen=f.params["delay"] + 1)

    def reset(self) -> None:
        self._down: dict[int, set[tuple[int, int]]] = {
            k: set() for k, f in enumerate(self.faults) if f.kind == "link_burst"
        }
        depth = max((f.params["delay"] for f in self.faults if f.kind == "stale_obs"), default=0)
        self._past: deque[tuple[int, dict[int, np.ndarray]]] = deque(maxlen=depth + 1)

    def active(self, t: int) -> list[Fault]:
        return [f for f in self.faults if f.active(t)]

    @property
    def has_links(self) -> bool:
        return any(f.kind in LINK_KINDS for f in self.faults)

    # -- links --------------------------------------------------------------------------------
    def failed_links(
        self, t: int, live: np.ndarray, pos: np.ndarray, edges: np.ndarray, rng: np.random.Generator
    ) -> np.ndarray:
        """Which comm links fail this step: a mask over ``edges`` ((E, 2) rows of live-row indices,
        i < j) given the live UAVs' world indices ``live`` and positions ``pos``."""
        failed = np.zeros(len(edges), dtype=bool)
        if not len(edges):
            return failed
        gi, gj = live[edges[:, 0]], live[edges[:, 1]]
        for k, f in enumerate(self.faults):
            if f.kind not in LINK_KINDS or not f.active(t):
                continue
            touch = np.ones(len(edges), dtype=bool)
            if self._touch[k] is not None:
                touch = np.isin(gi, self._touch[k]) | np.isin(gj, self._touch[k])
            p = f.params
            if f.kind == "link_dropout":
                hit = rng.random(len(edges)) < p["p"]
            elif f.kind == "link_distance":
                d = np.hypot(*(pos[edges[:, 0]] - pos[edges[:, 1]]).T)
                hit = rng.random(len(edges)) < p["p_at_range"] * np.minimum(d / self.comm_range, 1.0)
            elif f.kind == "jam_zone":
                inside = self._zones[k](pos)
                hit = inside[edges[:, 0]] | inside[edges[:, 1]]
            elif f.kind == "link_cut":
                cut = {tuple(sorted((_index(a), _index(b)))) for a, b in p["pairs"]}
                hit = np.array([(int(a), int(b)) in cut for a, b in zip(gi, gj, strict=True)], dtype=bool)
            else:  # link_burst
                hit = self._burst(k, gi, gj, rng)
            failed |= hit & touch
        return failed

    def _burst(self, k: int, gi: np.ndarray, gj: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Advance each in-range link's Gilbert-Elliott chain one step; True where it is down."""
        f = self.faults[k]
        down = self._down[k]
        u = rng.random(len(gi))
        out = np.zeros(len(gi), dtype=bool)
        up_again = 1.0 / f.params["mean_outage"]
        for m, key in enumerate(zip(gi.tolist(), gj.tolist(), strict=True)):
            if key in down:
                if u[m] < up_again:
                    down.discard(key)
                else:
                    out[m] = True
            elif u[m] < f.params["p_fail"]:
                down.add(key)
                out[m] = True
        return out

    # -- actuators -------------------------------------------------------------------------------
    @property
    def has_sensing(self) -> bool:
        return any(f.kind in OBS_KINDS for f in self.faults)

    @property
    def has_thrust(self) -> bool:
        return any(f.kind in THRUST_KINDS for f in self.faults)

    def thrust(self, t: int, thrust: np.ndarray, positions: Callable[[], np.ndarray]) -> np.ndarray:
        """The thrust ((N_total, 2), units of full thrust) after the actuator faults and wind;
        ``positions()`` gives every body's position (read only when a wind zone needs it)."""
        out = thrust
        for k, f in enumerate(self.faults):
            if f.kind not in THRUST_KINDS or not f.active(t):
                continue
            rows = np.arange(len(thrust)) if self._touch[k] is None else self._touch[k][self._touch[k] < len(thrust)]
            if out is thrust:
                out = thrust.copy()
            if f.kind == "weak_thrust":
                out[rows] *= f.params["factor"]
            elif f.kind == "stuck_action":
                from .world import ACTION_VECTORS

                out[rows] = ACTION_VECTORS[f.params["action"]]
            else:  # wind
                if k in self._zones:
                    rows = rows[self._zones[k](positions()[rows])]
                out[rows] += np.asarray(f.params["force"])
        return out

    # -- sensing -----------------------------------------------------------------------------
    def observe(
        self,
        t: int,
        live: np.ndarray,
        obs: np.ndarray,
        layout: Mapping[str, slice],
        world_half: np.ndarray,
        neighbours: int,
        rng: np.random.Generator,
    ) -> np.ndarray:
        """Observations ((n, OBS_SIZE) rows of the live UAVs) as the sensing faults leave them."""
        if not any(f.kind in OBS_KINDS for f in self.faults):
            return obs
        out = obs.copy()
        nb = out[:, layout["neighbours"]].reshape(len(out), neighbours, 5)
        for k, f in enumerate(self.faults):
            if f.kind not in OBS_KINDS or f.kind == "stale_obs" or not f.active(t):
                continue
            rows = self._rows(k, live)
            if f.kind == "blind":
                nb[rows] = 0.0
            else:  # position_noise: own position and each seen neighbour's, independently
                std = f.params["std"]
                own = rng.normal(0.0, std, size=(len(rows), 2))
                other = rng.normal(0.0, std, size=(len(rows), neighbours, 2))
                out[rows, layout["self_pos"]] += (own / world_half).astype(np.float32)
                out[rows, layout["target_centroid"]] -= own.astype(np.float32)
                out[rows, layout["meeting_point"]] -= own.astype(np.float32)
                out[rows, layout["target_box"]] -= np.tile(own, 2).astype(np.float32)
                cell, radius = layout["cell_centroid"], out[rows, layout["ranges"].start, None]
                held = out[rows, layout["cell_area"]] > 0  # an empty cell has no centroid to misplace
                moved = shortened(out[rows, cell] - own / radius, CELL_REACH)
                out[rows, cell] = np.where(held, moved, out[rows, cell]).astype(np.float32)
                seen = nb[rows, :, 4:5] > 0
                nb[rows, :, 0:2] += np.where(seen, other - own[:, None, :], 0.0).astype(np.float32)
        out[:, layout["neighbours"]] = nb.reshape(len(out), -1)
        return self._stale(t, live, out)

    def _stale(self, t: int, live: np.ndarray, obs: np.ndarray) -> np.ndarray:
        now = {int(g): row.copy() for g, row in zip(live.tolist(), obs, strict=True)}
        if self._past and self._past[-1][0] == t:  # evaluated again between steps: the same moment
            self._past[-1] = (t, now)
        else:
            self._past.append((t, now))
        for k, f in enumerate(self.faults):
            if f.kind != "stale_obs" or not f.active(t) or f.params["delay"] == 0:
                continue
            old = self._past[max(0, len(self._past) - 1 - f.params["delay"])][1]
            for r in self._rows(k, live).tolist():
                g = int(live[r])
                if g in old:
                    obs[r] = old[g]
        return obs

    def _rows(self, k: int, live: np.ndarray) -> np.ndarray:
        touch = self._touch[k]
        return np.arange(len(live)) if touch is None else np.flatnonzero(np.isin(live, touch))


def _prepared(polygon: Sequence[Sequence[float]]):  # noqa: ANN202 - returns a closure
    import shapely

    poly = shapely.Polygon(polygon)
    shapely.prepare(poly)

    def inside(pos: np.ndarray) -> np.ndarray:
        return shapely.contains_xy(poly, pos[:, 0], pos[:, 1]) if len(pos) else np.zeros(0, dtype=bool)

    return inside
