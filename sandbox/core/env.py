"""The DDMDAC coverage task as a PettingZoo ``ParallelEnv``.

``step()`` only wires together the pure pieces: the pymunk :class:`World`
moves the bodies, :mod:`sandbox.core.geometry` gives the comm graph (Eq. 2), the
reachable sets (Algorithm 1), the covered areas (Eqs. 3-6), the collision
penalty (Eqs. 7-8) and the reward (Eq. 9), and :func:`_fill_observations`
turns the state into one fixed-length vector per UAV.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import shapely
import shapely.affinity
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import geometry, kernel
from .scenario import Scenario
from .world import ACTION_VECTORS, STAY, World, top_speed

#: Neighbour slots in an observation (nearest reachable agents first).
NEIGHBOURS = 8
#: Target sensor: the UAV's centre plus 8 directions at r/2, r and 2r.
SENSOR_DIRS = 8
SENSOR_RINGS = (0.5, 1.0, 2.0)
OBS_LAYOUT: tuple[tuple[str, int], ...] = (
    ("self_pos", 2),  # position, world centre = 0, half-extent = 1
    ("self_vel", 2),  # velocity / top speed
    ("target_centroid", 2),  # centroid of the target minus own position
    ("target_box", 4),  # target's bounding box (xmin, ymin, xmax, ymax) minus own position
    ("target_sensor", 1 + len(SENSOR_RINGS) * SENSOR_DIRS),  # 1 where a sample point around the UAV lies in the target
    ("own_coverage", 1),  # mu(T & own disk) / disk area
    ("group_coverage", 1),  # mu(z_i) / mu(T): the coverage of the reachable set
    ("group_size", 1),  # (reachable agents - 1) / NEIGHBOURS
    ("ranges", 2),  # coverage radius, comm range
    ("neighbours", 5 * NEIGHBOURS),  # dx, dy, dvx, dvy, present, nearest first
)
OBS_SIZE = sum(n for _, n in OBS_LAYOUT)
OBS_LAYOUT_ID = "ddmdac-obs-v2:" + ",".join(f"{k}={n}" for k, n in OBS_LAYOUT)

REWARD_PATHS = ("fast", "exact")


def _sensor_offsets(radius: float) -> np.ndarray:
    ang = np.arange(SENSOR_DIRS) * 2 * math.pi / SENSOR_DIRS
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return np.concatenate([np.zeros((1, 2))] + [k * radius * ring for k in SENSOR_RINGS])


def nearest_reachable(pos: np.ndarray, labels: np.ndarray, k: int, search_radius: float) -> np.ndarray:
    """For each agent, up to ``k`` agents of its component, nearest first (-1 pads).

    Exact for small swarms; above :data:`geometry.DENSE_LIMIT` agents only
    reachable agents within ``search_radius`` are considered (STRtree).
    """
    n = len(pos)
    out = np.full((n, k), -1, dtype=np.int64)
    if n < 2:
        return out
    if n <= geometry.DENSE_LIMIT:
        return _nearest_dense(geometry.dense_sq_distances(pos), labels, k)
    pts = shapely.points(pos)
    i, j = shapely.STRtree(pts).query(pts, predicate="dwithin", distance=search_radius)
    keep = (i != j) & (labels[i] == labels[j])
    i, j = i[keep], j[keep]
    d = np.hypot(*(pos[i] - pos[j]).T)
    order = np.lexsort((j, d, i))
    i, j = i[order], j[order]
    starts = np.searchsorted(i, np.arange(n))
    rank = np.arange(len(i)) - starts[i]
    sel = rank < k
    out[i[sel], rank[sel]] = j[sel]
    return out


def _nearest_dense(d2: np.ndarray, labels: np.ndarray, k: int) -> np.ndarray:
    """:func:`nearest_reachable` from squared distances (modified in place)."""
    n = len(d2)
    out = np.full((n, k), -1, dtype=np.int64)
    if n < 2:
        return out
    if labels.any():  # more than one component
        d2[labels[:, None] != labels[None, :]] = np.inf
    np.fill_diagonal(d2, np.inf)
    order = np.argsort(d2, axis=1, kind="stable")[:, :k]
    ok = np.isfinite(np.take_along_axis(d2, order, axis=1))
    out[:, : order.shape[1]] = np.where(ok, order, -1)
    return out


_OBS_AT = {}
_at = 0
for _key, _width in OBS_LAYOUT:
    _OBS_AT[_key] = slice(_at, _at + _width)
    _at += _width
del _at, _key, _width


def _fill_observations(
    pos: np.ndarray,
    vel: np.ndarray,
    labels: np.ndarray,
    sensor: np.ndarray,
    own_cov: np.ndarray,
    group_cov: np.ndarray,
    centroid: np.ndarray,
    world_center: np.ndarray,
    world_half: np.ndarray,
    radius: float,
    comm_range: float,
    vmax: float,
    near: np.ndarray,
    box: np.ndarray | None = None,
    group_sizes: np.ndarray | None = None,
    pv: np.ndarray | None = None,
    head: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """One ``OBS_SIZE`` float32 vector per live agent (rows follow ``pos``), given the
    neighbour table ``near`` (:func:`nearest_reachable`).

    Only what the paper lets a UAV know: its own state, where the target is
    (Assumption 1), what its own coverage disk sees of the target, and the
    states of the agents it can reach through the comm graph (Section 2.4).

    Every value is computed in float64 and the whole table is cast to
    float32 once (the same values as casting block by block). ``head`` may
    hold :func:`_obs_head`'s constants for these arguments.
    """
    n = len(pos)
    out = np.empty((n, OBS_SIZE))
    present = near >= 0
    idx = np.where(present, near, 0)
    pm = present[..., None]
    nb = out[:, _NB_START:].reshape(n, NEIGHBOURS, 5)
    if pv is None:
        pv = np.concatenate([pos, vel], axis=1)
    diff = pv[idx] - pv[:, None, :]  # dx, dy, dvx, dvy
    # (dx, dy, dvx / vmax, dvy / vmax) where present, else (that value) * 0, as one division:
    # x / 1 == x and x / inf == x * 0 (both keep the sign of x)
    np.divide(diff, np.where(pm, np.array([1.0, 1.0, vmax, vmax]), _INF4), out=nb[:, :, 0:4])
    nb[:, :, 4] = present
    at = _OBS_AT
    if head is None:
        head = _obs_head(centroid, world_center, world_half, vmax, box)
    shift, scale, target6 = head
    # self_pos = (pos - world_center) / world_half and self_vel = (vel - 0) / vmax in one go
    np.divide(pv - shift, scale, out=out[:, 0:4])
    # target_centroid = centroid - pos, target_box = box - (pos, pos) in one go
    np.subtract(target6, pv[:, _XY3], out=out[:, 4:10])
    out[:, at["target_sensor"]] = sensor
    if group_sizes is None:
        group_sizes = np.bincount(labels)[labels].tolist()
    out[:, at["own_coverage"].start] = own_cov
    out[:, at["group_coverage"].start] = group_cov
    out[:, at["group_size"].start] = [(z - 1) / NEIGHBOURS for z in group_sizes]  # as (sizes - 1) / K in numpy
    out[:, at["ranges"]] = (radius, comm_range)
    return out.astype(np.float32)


def _obs_head(
    centroid: np.ndarray, world_center: np.ndarray, world_half: np.ndarray, vmax: float, box: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The per-episode constants of :func:`_fill_observations`: (shift and scale of the
    self_pos/self_vel columns, the target_centroid/target_box values before subtracting pos)."""
    if box is None:
        box = np.concatenate([centroid, centroid])
    return (
        np.array([world_center[0], world_center[1], 0.0, 0.0]),
        np.array([world_half[0], world_half[1], vmax, vmax]),
        np.concatenate([np.asarray(centroid, dtype=float), np.asarray(box, dtype=float)]),
    )


_NB_START = _OBS_AT["neighbours"].start
_INF4 = np.full(4, np.inf)
_INT_TYPE = {int}  # exactly int (not bool, not numpy integers)
_NO_PAIRS = np.zeros((0, 2), dtype=np.int64)  # never handed out
_N_ACTIONS = len(ACTION_VECTORS)
_XY3 = np.array([0, 1, 0, 1, 0, 1])  # pos columns under target_centroid and target_box
assert _OBS_AT["target_centroid"] == slice(4, 6) and _OBS_AT["target_box"] == slice(6, 10)
assert (
    _OBS_AT["neighbours"].stop == OBS_SIZE and _OBS_AT["self_vel"] == slice(2, 4) and _OBS_AT["self_pos"] == slice(0, 2)
)

#: Up to this many live agents, _evaluate does the pairwise bookkeeping (comm graph,
#: collisions, neighbour table) in plain Python on one distance matrix.
SMALL_SWARM = 24


def _small_tables_xy(
    xy: list, comm_range: float, body_radius: float, k: int
) -> tuple[list, list[int], int, list, list[list[int]]]:
    """Comm edges, labels, count, collision pairs and neighbour lists for a few agents, in plain Python
    from the positions as a list of (x, y) pairs.

    The same values as :func:`geometry.dense_pairs`, :func:`geometry.components`,
    :func:`geometry.dense_collision_pairs` and :func:`_nearest_dense` (same tests on
    the same floats, same orders), as plain lists. The squared distances are those of :func:`geometry.dense_sq_distances`
    (``dx * dx + dy * dy`` on the same differences); the neighbour lists are
    :func:`_nearest_dense`'s rows (a stable sort of each row by distance over the
    other members of the agent's component, cut at ``k``, padded with -1).
    """
    n = len(xy)
    cr2 = comm_range * comm_range
    r = float(body_radius)
    cb = 2 * r
    cb2 = cb * cb
    rr = r + r
    sqrt = math.sqrt
    D = [[0.0] * n for _ in range(n)]
    edges = []
    pairs = []
    for i in range(n):
        xi, yi = xy[i]
        row = D[i]
        for j in range(i + 1, n):
            xj, yj = xy[j]
            dx = xi - xj
            dy = yi - yj
            d = dx * dx + dy * dy
            row[j] = d
            D[j][i] = d
            if d <= cr2:
                edges.append((i, j))
            if d <= cb2 and rr > sqrt(d):
                pairs.append((i, j))
    labels, count = geometry.components_list(n, edges)
    pad = [-1] * k
    near = []
    if count == 1:
        every = range(n)
        for i in range(n):
            row = D[i]
            cand = [j for j in every if j != i]
            cand.sort(key=row.__getitem__)
            near.append((cand + pad)[:k])
    else:
        members: list[list[int]] = [[] for _ in range(count)]
        for i, c in enumerate(labels):
            members[c].append(i)
        for i in range(n):
            row = D[i]
            cand = [j for j in members[labels[i]] if j != i]
            cand.sort(key=row.__getitem__)
            near.append((cand + pad)[:k])
    return edges, labels, count, pairs, near


def _small_swarm_tables(
    pv: np.ndarray, comm_range: float, body_radius: float
) -> tuple[np.ndarray, np.ndarray, list[int], int, np.ndarray, list[tuple[int, int]], np.ndarray]:
    """(edges, labels, labels as a list, count, collision pairs, pairs as a list of tuples, neighbour
    table) for a small swarm: from the C kernel when it runs, else from :func:`_small_tables_xy`
    (the same values)."""
    if kernel.lib is not None:
        edges, labels, count, pairs, near = kernel.tables(pv, comm_range, body_radius, NEIGHBOURS)
        pair_list = list(map(tuple, pairs.tolist())) if len(pairs) else []
        return edges, labels, labels.tolist(), count, pairs, pair_list, near
    edge_list, label_list, count, pair_list, near_rows = _small_tables_xy(
        pv[:, 0:2].tolist(), comm_range, body_radius, NEIGHBOURS
    )
    return (
        np.array(edge_list, dtype=np.int64).reshape(-1, 2),
        np.array(label_list, dtype=np.int64),
        label_list,
        count,
        np.array(pair_list, dtype=np.int64).reshape(-1, 2) if pair_list else _NO_PAIRS,
        pair_list,
        np.array(near_rows, dtype=np.int64),
    )


class CoverageEnv(ParallelEnv):
    """N UAVs covering a target polygon (DDMDAC, PettingZoo parallel API).

    Actions: ``Discrete(5)`` = north, west, south, east, stay (or, with
    ``continuous=True``, a ``Box(-1, 1, (2,))`` thrust). Rewards: Eq. 9 per
    UAV. Infos per UAV: ``coverage`` (of its reachable set, 0..1),
    ``own_coverage``, ``components``, ``collisions``, ``component_size``.
    """

    metadata = {"name": "ddmdac_coverage_v1", "render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: Scenario,
        render_mode: str | None = None,
        reward_path: str = "fast",
        continuous: bool = False,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        if reward_path not in REWARD_PATHS:
            raise ValueError(f"reward_path must be one of {REWARD_PATHS}, got {reward_path!r}")
        self.scenario = scenario
        self.render_mode = render_mode
        self.reward_path = reward_path
        self.continuous = continuous
        self.possible_agents = list(scenario.agent_names)
        self.agents: list[str] = []
        self.vmax = top_speed(scenario.dt)
        xmin, ymin, xmax, ymax = scenario.bounds
        self.world_center = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])
        self.world_half = np.array([(xmax - xmin) / 2, (ymax - ymin) / 2])
        self._base_target = scenario.target_polygon()
        self._rng = np.random.default_rng()
        self._sensor = _sensor_offsets(scenario.coverage_radius)
        self._sensor_x = self._sensor[:, 0].copy()
        self._sensor_y = self._sensor[:, 1].copy()
        self._renderer: Any = None
        self._shape_key: Any = None
        self.world: World | None = None
        self.t = 0
        self.history: list[dict[str, float]] = []
        self._pending_dead: list[str] = []
        self._disk_area = math.pi * scenario.coverage_radius**2
        # different components are more than comm_range apart: past the coverage diameter, their disks never meet
        self._separated = scenario.comm_range > 2.0 * scenario.coverage_radius * (1.0 + 1e-9)
        self._name_cache: list[str] = []
        self._names_live: list[str] = []
        self._names_key: list[int] | None = None  # the live indices _names_live was made for

    # -- spaces (cached: PettingZoo requires the same object each call) ----
    @functools.cache  # noqa: B019 - PettingZoo wants the same space object each call
    def observation_space(self, agent: str) -> spaces.Box:
        return spaces.Box(-np.inf, np.inf, shape=(OBS_SIZE,), dtype=np.float32)

    @functools.cache  # noqa: B019 - PettingZoo wants the same space object each call
    def action_space(self, agent: str) -> spaces.Space:
        if self.continuous:
            return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        return spaces.Discrete(len(ACTION_VECTORS))

    # -- episode ------------------------------------------------------------
    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        """Start an episode. ``options`` may hold ``positions`` ((N, 2)),
        ``target_offset`` ((dx, dy)) and ``target_angle`` (degrees)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        s = self.scenario
        self._place_target(options)
        self.possible_agents = list(s.agent_names)
        self.world = World(s.bounds, s.body_radius, s.dt)
        self._index_cache: dict[str, int] = {}
        spawn = options.get("positions")
        if spawn is None:
            spawn = s.spawn if isinstance(s.spawn, tuple) else self._random_spawn(s.count)
        spawn = np.asarray(spawn, dtype=float)
        if spawn.shape != (s.count, 2):
            raise ValueError(f"options['positions'] must have shape ({s.count}, 2), got {spawn.shape}")
        for p in spawn:
            self.world.add_agent(tuple(p))
        self.agents = list(self.possible_agents)
        self.t = 0
        self._pending_dead: list[str] = []
        self._events = sorted(s.events, key=lambda e: e.step)
        self.event_log: list[tuple[int, tuple[str, ...]]] = []
        self.history = []
        obs = self._evaluate(set())
        if self._fire_due():
            obs = self._evaluate_quiet()
            self._pending_dead = []  # killed before the episode's first step: never reported
        infos = {a: self._infos[a] for a in self.agents}
        return {a: obs[a] for a in self.agents}, infos

    def _fire_due(self) -> list[str]:
        """Fire the scheduled events of step ``t`` (the one moment events happen).

        An event with ``step = s`` fires once ``s`` steps have been taken: at the
        end of the step that brings ``t`` to ``s`` (in ``reset`` for ``s = 0``),
        after that step's rewards and before the next actions are chosen. This
        is also when a kill made between steps (:meth:`kill_agents`) happens.
        Returns the UAVs killed; the caller re-evaluates once if any were.
        """
        names = [n for ev in self._events if ev.step == self.t for n in ev.kill]
        return self._kill(names)

    def _kill(self, names: list[str]) -> list[str]:
        """Remove these UAVs from the physics and ``agents`` (no evaluation); returns the live ones."""
        assert self.world is not None
        killed = []
        for name in names:
            idx = self._index(name)
            if idx is None:
                raise KeyError(f"unknown agent {name!r}")
            if name in self.agents and name not in killed:
                self.world.kill(idx)
                self.agents.remove(name)
                killed.append(name)
        if killed:
            self._pending_dead.extend(killed)
            self.event_log.append((self.t, tuple(killed)))
        return killed

    def _place_target(self, options: dict) -> None:
        s = self.scenario
        poly = self._base_target
        angle = options.get("target_angle")
        if angle is None and s.rotation == "random":
            angle = float(self._rng.uniform(0.0, 360.0))
        if angle:
            poly = shapely.affinity.rotate(poly, angle, origin="centroid")
        offset = options.get("target_offset")
        if offset is None and s.placement == "random":
            xmin, ymin, xmax, ymax = s.bounds
            bx0, by0, bx1, by1 = poly.bounds
            offset = (
                self._rng.uniform(xmin - bx0, max(xmax - bx1, xmin - bx0)),
                self._rng.uniform(ymin - by0, max(ymax - by1, ymin - by0)),
            )
        offset = (0.0, 0.0) if offset is None else (float(offset[0]), float(offset[1]))
        # Coverage helpers work in the (rotated) target's own frame; positions are shifted by -offset.
        key = (angle or 0.0, self.reward_path)
        if key != self._shape_key:
            self._local_target = poly
            self._rings: Any = None  # kernel.polygon_rings(poly), made on first use
            if self.reward_path == "exact":
                self._coverage: Any = geometry.ExactCoverage(poly, s.coverage_radius)
            else:
                self._coverage = geometry.RasterCoverage(poly, s.coverage_radius)
            self._shape_key = key
        self.target_offset = np.array(offset)
        self.target = shapely.affinity.translate(self._local_target, *offset)
        shapely.prepare(self.target)
        self.target_area = float(self.target.area)
        self.target_centroid = np.array(self.target.centroid.coords[0])
        self.target_box = np.array(self.target.bounds)
        self._obs_head = _obs_head(self.target_centroid, self.world_center, self.world_half, self.vmax, self.target_box)
        self._obs_head_flat = np.concatenate(self._obs_head)

    def _random_spawn(self, n: int) -> np.ndarray:
        s = self.scenario
        xmin, ymin, xmax, ymax = s.bounds
        r = s.body_radius
        lo, hi = np.array([xmin + r, ymin + r]), np.array([xmax - r, ymax - r])
        pts = np.zeros((0, 2))
        for _ in range(100):  # rejection sampling for non-overlapping bodies
            cand = self._rng.uniform(lo, hi, size=(n, 2))
            pts = np.concatenate([pts, cand])
            keep: list[int] = []
            kept = np.empty((n, 2))
            for i in range(len(pts)):
                m = len(keep)
                if m == 0 or bool(np.all(np.hypot(*(pts[i] - kept[:m]).T) >= 2.2 * r)):
                    kept[m] = pts[i]
                    keep.append(i)
                if len(keep) == n:
                    break
            pts = pts[keep]
            if len(pts) == n:
                break
        if len(pts) < n:  # too crowded to separate: let the physics push them apart
            pts = np.concatenate([pts, self._rng.uniform(lo, hi, size=(n - len(pts), 2))])
        return pts

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        assert self.world is not None, "call reset() first"
        dead_now, self._pending_dead = self._pending_dead, []
        n_total = self.world.size
        names = list(actions)
        acts = list(actions.values())
        contacts = None
        thrust = None
        if (
            not self.continuous
            and names == self._names_live
            and (not acts or (set(map(type, acts)) == _INT_TYPE and min(acts) >= 0 and max(acts) < _N_ACTIONS))
        ):  # the usual case: one action index per live agent, in order (what the loop below does)
            if acts:
                # every UAV alive and none grabbed: the world applies the actions itself (same forces)
                contacts = self.world.step_actions(acts)
                if contacts is None:
                    thrust = np.zeros((n_total, 2))
                    thrust[self.live_index] = ACTION_VECTORS[acts]
            actions = {}
        if contacts is None and thrust is None:
            thrust = np.zeros((n_total, 2))
        alive = self.world.alive
        cache = self._index_cache
        rows: list[int] = []
        acts = []
        for name, act in actions.items():
            idx = cache.get(name)
            if idx is None:
                idx = self._index(name)
                if idx is None:
                    continue
                cache[name] = idx
            if not alive[idx]:
                continue
            if type(act) is int and not self.continuous and 0 <= act < len(ACTION_VECTORS):
                rows.append(idx)  # plain action index: _thrust would return ACTION_VECTORS[act]
                acts.append(act)
            else:
                if rows:  # keep assignment order for mixed action kinds
                    thrust[rows] = ACTION_VECTORS[acts]
                    rows, acts = [], []
                thrust[idx] = self._thrust(act)
        if rows:
            thrust[rows] = ACTION_VECTORS[acts]
        if contacts is None:
            contacts = self.world.step(thrust)
        self.t += 1
        obs = self._evaluate(contacts)
        fired = self._fire_due()
        if fired:  # the step's rewards stand; observations show the survivors
            step_rewards, step_infos = self._rewards, self._infos
            obs = self._evaluate_quiet()
            self._pending_dead = []
            self._rewards = {**self._rewards, **{a: step_rewards[a] for a in fired}}
            self._infos = {**self._infos, **{a: step_infos[a] for a in fired}}
        truncated = self.t >= self.scenario.max_steps
        live = list(self.agents)
        if live == self._names_live:  # the usual case: the same keys in the same order
            out_obs = obs
            rewards = dict(self._rewards)
            infos = dict(self._infos)
        else:
            out_obs = {a: obs[a] for a in live}
            rewards = {a: self._rewards[a] for a in live}
            infos = {a: self._infos[a] for a in live}
        terms = dict.fromkeys(live, False)
        truncs = dict.fromkeys(live, truncated)
        for name in dead_now:
            out_obs[name] = np.zeros(OBS_SIZE, dtype=np.float32)
            rewards[name] = 0.0
            terms[name] = True
            truncs[name] = False
            infos[name] = {"killed": True}
        for name in fired:  # killed by an event at the end of this step: this step's reward, then gone
            out_obs[name] = np.zeros(OBS_SIZE, dtype=np.float32)
            rewards[name] = self._rewards[name]
            terms[name] = True
            truncs[name] = False
            infos[name] = {**self._infos[name], "killed": True}
        if truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return out_obs, rewards, terms, truncs, infos

    def _thrust(self, act: Any) -> np.ndarray:
        """An action index (Discrete mode) or, in either mode, a thrust 2-vector.

        The 2-vector is MPE's reading of a soft five-way action (east - west,
        north - south), clipped to unit length; the learned and Lloyd
        policies use it for fine positioning (the paper's actions are
        continuous too, Section 4)."""
        if self.continuous or np.ndim(act) > 0:
            v = np.clip(np.asarray(act, dtype=float).reshape(2), -1.0, 1.0)
            norm = float(np.hypot(*v))
            return v / norm if norm > 1.0 else v
        a = int(act)
        if not 0 <= a < len(ACTION_VECTORS):
            raise ValueError(f"action must be 0..{len(ACTION_VECTORS) - 1}, got {act!r}")
        return ACTION_VECTORS[a]

    def _index(self, name: str) -> int | None:
        if not name.startswith("uav_"):
            return None
        try:
            idx = int(name[4:])
        except ValueError:
            return None
        return idx if self.world is not None and 0 <= idx < self.world.size else None

    # -- the pure pipeline --------------------------------------------------
    def _evaluate(self, contacts: set[tuple[int, int]]) -> dict[str, np.ndarray]:
        """Graph, coverage, penalty, reward and observations for live agents."""
        s = self.scenario
        assert self.world is not None
        live, pv = self.world.live_records()
        pos, vel = pv[:, 0:2], pv[:, 2:4]
        n = len(live)
        local = pos - self.target_offset
        live_list = live.tolist()
        group_sizes = None
        pen_list = None
        if 2 <= n <= SMALL_SWARM:
            # one distance matrix for the comm graph, collisions and the neighbour table
            edges, labels, label_list, count, pairs, pair_list, near = _small_swarm_tables(
                pv, s.comm_range, s.body_radius
            )
            if contacts:
                where = {g: k for k, g in enumerate(live_list)}
                extra = [(where[i], where[j]) for i, j in contacts if i in where and j in where]
                if extra:
                    pair_list = sorted(set(pair_list).union(extra))
                    pairs = np.array(pair_list, dtype=np.int64).reshape(-1, 2)
            graph = geometry.Graph(edges, labels, count)
            size_list = [0] * count
            for c in label_list:
                size_list[c] += 1
            same = [0] * n
            hit_list = [0] * n
            for i, j in pair_list:
                hit_list[i] += 1
                hit_list[j] += 1
                if label_list[i] == label_list[j]:
                    same[i] += 1
                    same[j] += 1
            # Eq. 8's product: discount ** 0 is exactly 1, otherwise numpy's power as collision_penalty takes it
            pen_list = (
                np.power(float(s.collision_discount), np.array(same, dtype=np.int64)).tolist()
                if any(same)
                else [1.0] * n
            )
            group_sizes = [size_list[c] for c in label_list]
        else:
            if 2 <= n <= geometry.DENSE_LIMIT:
                # one distance matrix for the comm graph, the collision test and the neighbour table
                d2 = geometry.dense_sq_distances(pos)
                edges = geometry.dense_pairs(d2, s.comm_range)
                labels, count = geometry.components(n, edges)
                graph = geometry.Graph(edges, labels, count)
                pairs = geometry.dense_collision_pairs(pos, d2, s.body_radius)
                near = _nearest_dense(d2, labels, NEIGHBOURS)
            else:
                graph = geometry.comm_graph(pos, s.comm_range)
                pairs = geometry.collision_pairs(pos, s.body_radius)
                near = nearest_reachable(pos, graph.labels, NEIGHBOURS, 2.0 * s.comm_range)
            labels, count = graph.labels, graph.count
            label_list = labels.tolist()
            if contacts:
                where = {int(g): k for k, g in enumerate(live)}
                extra = [(where[i], where[j]) for i, j in contacts if i in where and j in where]
                if extra:
                    pairs = np.unique(np.concatenate([pairs, np.array(extra, dtype=np.int64)]), axis=0)
            penalty = geometry.collision_penalty(n, pairs, labels, s.collision_discount)
            if len(pairs):
                hit_list = (np.bincount(pairs[:, 0], minlength=n) + np.bincount(pairs[:, 1], minlength=n)).tolist()
            else:
                hit_list = [0] * n
            size_list = np.bincount(labels, minlength=count).tolist() if n else []
        areas, own, total = self._coverage.areas(local, labels, count, total=count > 1, separated=self._separated)
        t_area = self.target_area
        area_list = areas.tolist()
        if pen_list is not None:  # Eq. 9 per agent in plain floats: the same operations as coverage_reward
            group_list = [area_list[c] for c in label_list]
            reward_list = [100.0 * p * g / t_area for p, g in zip(pen_list, group_list)]
            group_cov: Any = [g / t_area for g in group_list]
            reward_sum = sum(reward_list)
        else:
            group_area = areas[labels] if n else np.zeros(0)
            reward = geometry.coverage_reward(penalty, group_area, t_area)
            group_list = group_area.tolist()
            reward_list = reward.tolist()
            group_cov = group_area / t_area
            reward_sum = float(reward.sum())
        sensor = self._sensor_hits(local)
        if n and kernel.lib is not None:
            obs = kernel.fill_obs(
                pv,
                near,
                sensor,
                own,
                self._disk_area,
                areas,
                labels,
                count,
                t_area,
                self._obs_head_flat,
                s.coverage_radius,
                s.comm_range,
                self.vmax,
                OBS_SIZE,
            )
        elif n:
            obs = _fill_observations(
                pos,
                vel,
                labels,
                sensor,
                own / self._disk_area,
                group_cov,
                self.target_centroid,
                self.world_center,
                self.world_half,
                s.coverage_radius,
                s.comm_range,
                self.vmax,
                near,
                self.target_box,
                group_sizes,
                pv,
                self._obs_head,
            )
        else:
            obs = np.zeros((0, OBS_SIZE), dtype=np.float32)
        if count == 0:
            big = -1
        elif count == 1:
            big = 0
        else:  # geometry.largest_component: most agents, ties by covered area, then lower id
            m1 = max(area_list) + 1.0
            keys = [sz + a / m1 * 0.5 for sz, a in zip(size_list, area_list)]
            big = keys.index(max(keys))
        self.graph, self.live_index, self.component_areas = graph, live, areas
        self.collision_pairs = live[pairs] if len(pairs) else np.zeros((0, 2), dtype=np.int64)
        if count <= 1:
            total = area_list[0] if n else 0.0
        self._metrics = {
            "step": self.t,
            "connected_coverage": area_list[big] / t_area if n else 0.0,
            "total_coverage": total / t_area,
            "components": count,
            "largest_component": size_list[big] if n else 0,
            "alive": n,
            "collisions": len(pairs),
            "mean_reward": reward_sum / n if n else 0.0,  # what reward.mean() computes
        }
        self.history.append(dict(self._metrics))
        if live_list == self._names_key:  # the same live agents as last time
            names = self._names_live
        else:
            names = self._names(live_list)
            self._names_key = live_list
        self._names_live = names
        self._rewards = dict(zip(names, reward_list))
        self._infos = {
            a: {
                "coverage": g / t_area,
                "own_coverage": o / t_area,
                "components": count,
                "component_size": size_list[c],
                "collisions": h,
            }
            for a, g, o, c, h in zip(names, group_list, own.tolist(), label_list, hit_list)
        }
        self._obs = dict(zip(names, obs))
        return dict(self._obs)

    def _sensor_hits(self, local: np.ndarray) -> np.ndarray:
        """(n, sensor points): which of each UAV's sample points lie in the target (``local``: the
        target's frame), by the C kernel when it runs, else shapely (the same answers)."""
        if kernel.lib is not None:
            if self._rings is None:
                self._rings = kernel.polygon_rings(self._local_target)
            return kernel.sensor(self._rings, local, self._sensor_x, self._sensor_y)
        # sample points local + offset as an (n, points) grid of x and one of y
        return shapely.contains_xy(self._local_target, local[:, 0:1] + self._sensor_x, local[:, 1:2] + self._sensor_y)

    def _names(self, live_list: list[int]) -> list[str]:
        cache = self._name_cache
        try:
            return [cache[g] for g in live_list]
        except IndexError:
            cache.extend(f"uav_{g}" for g in range(len(cache), max(live_list) + 1))
            return [cache[g] for g in live_list]

    # -- interaction between steps -----------------------------------------
    def kill(self, agent: str) -> None:
        """Fail a UAV now: it leaves ``agents`` and is reported terminated at the next step."""
        self.kill_agents([agent])

    def kill_agents(self, names: list[str]) -> list[str]:
        """Fail several UAVs now, with one evaluation; returns those that were alive.

        The same as a scheduled event at the current step (see :meth:`_fire_due`).
        """
        for name in names:
            if self._index(name) is None:
                raise KeyError(f"unknown agent {name!r}")
        killed = self._kill(list(names))
        if killed:
            self._evaluate_quiet()
        return killed

    def add_agent(self, pos: tuple[float, float]) -> str:
        """Launch a new UAV at ``pos``; returns its name (``uav_<next index>``)."""
        assert self.world is not None, "call reset() first"
        idx = self.world.add_agent(pos)
        name = f"uav_{idx}"
        if name not in self.possible_agents:
            self.possible_agents.append(name)
        self.agents.append(name)
        self._evaluate_quiet()
        return name

    def move_agent(self, agent: str, pos: tuple[float, float]) -> None:
        """Teleport a live UAV (stopped) to ``pos``."""
        idx = self._index(agent)
        if idx is None or agent not in self.agents:
            raise KeyError(f"no live agent {agent!r}")
        assert self.world is not None
        self.world.move_agent(idx, pos)
        self._evaluate_quiet()

    def observe_all(self) -> dict[str, np.ndarray]:
        """Current observations of the live agents (kept current by kills, adds and moves)."""
        return dict(self._obs)

    def _evaluate_quiet(self) -> dict[str, np.ndarray]:
        obs = self._evaluate(set())
        self.history.pop()
        return obs

    def metrics(self) -> dict[str, float]:
        """Swarm-level figures after the last step (coverage as fractions)."""
        return dict(self._metrics)

    def state_arrays(self) -> dict[str, Any]:
        """Everything a renderer needs, as plain arrays (no pymunk objects)."""
        assert self.world is not None
        pos, vel = self.world.state()
        return {
            "positions": pos,
            "velocities": vel,
            "alive": self.world.alive.copy(),
            "live_index": self.live_index,
            "labels": self.graph.labels,
            "edges": self.live_index[self.graph.edges] if len(self.graph.edges) else np.zeros((0, 2), dtype=np.int64),
            "target": self.target,
            "coverage_radius": self.scenario.coverage_radius,
            "comm_range": self.scenario.comm_range,
            "body_radius": self.scenario.body_radius,
            "bounds": self.scenario.bounds,
            "metrics": self.metrics(),
            "grabbed": self.world.grabbed,
            "component_areas": self.component_areas,
        }

    # -- rendering ----------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """A frame (``rgb_array``) or a window update (``human``), by the renderer :meth:`make_renderer` gives."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = self.make_renderer()
        return self._renderer.render_env(self)

    def make_renderer(self) -> Any:
        """The object that draws this env (``render_env(env)``, ``close()``).

        The simulation core does not draw: :class:`sandbox.pz_env.CoverageEnv` supplies the viewer's.
        """
        raise NotImplementedError("sandbox.core.env.CoverageEnv does not draw; use sandbox.CoverageEnv to render")

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def idle_actions(env: CoverageEnv) -> dict[str, int]:
    """Every live agent stays put."""
    return {a: STAY for a in env.agents}
