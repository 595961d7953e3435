"""The DDMDAC coverage task as a PettingZoo ``ParallelEnv``.

:meth:`CoverageEnv.step` is the paper's loop: the actions become thrust, the
pymunk :class:`World` moves the bodies, then :meth:`CoverageEnv._evaluate`
computes the comm graph (Eq. 2) and reachable sets (Algorithm 1,
:mod:`sandbox.core.graph`), the covered areas (Eqs. 3-6, :mod:`sandbox.core.raster`
or :mod:`sandbox.core.coverage`), the collision penalty and reward (Eqs. 7-9,
:mod:`sandbox.core.reward`) and the observations (:mod:`sandbox.core.observation`);
last, the scenario's events due at this step fire. The hot computations run
on the backend chosen when the env is built (:mod:`sandbox.core.backend`).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from .backend import make_backend
from .coverage import ExactCoverage
from .env_events import EventsAndFaults
from .env_target import MovingTarget
from .graph import Graph, without_links
from .inputs import check_point, check_points, check_seed, thrust_table
from .motion import MotionState
from .observation import (
    GAP_POINTS,
    NEIGHBOURS,
    OBS_LAYOUT,
    OBS_LAYOUT_ID,
    OBS_SIZE,
    OBS_SLICES,
    grid_points,
    meeting_point,
    sensor_offsets,
)
from .placement import place_target, random_spawn, rotated
from .raster import RasterCoverage
from .scenario import Scenario
from .world import ACTION_VECTORS, STAY, World, top_speed

__all__ = ["CoverageEnv", "OBS_LAYOUT", "OBS_LAYOUT_ID", "OBS_SIZE", "REWARD_PATHS", "idle_actions"]

REWARD_PATHS = ("fast", "exact")


class CoverageEnv(EventsAndFaults, MovingTarget, ParallelEnv):
    """N UAVs covering a target polygon (DDMDAC, PettingZoo parallel API).

    Actions: ``Discrete(5)`` = north, west, south, east, stay (or, with
    ``continuous=True``, a ``Box(-1, 1, (2,))`` thrust). Rewards: Eq. 9 per
    UAV. Infos per UAV: ``coverage`` (of its reachable set, 0..1),
    ``own_coverage``, ``components``, ``collisions``, ``component_size``.
    ``reward_path`` picks the coverage computation (``"fast"``: raster,
    ``"exact"``: shapely); ``backend`` the hot loops (``"auto"``: the C
    kernel when it is built, else numpy).
    """

    metadata = {"name": "ddmdac_coverage_v1", "render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        scenario: Scenario,
        render_mode: str | None = None,
        reward_path: str = "fast",
        continuous: bool = False,
        backend: str = "auto",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        if reward_path not in REWARD_PATHS:
            raise ValueError(f"reward_path must be one of {REWARD_PATHS}, got {reward_path!r}")
        self.scenario = scenario
        self.render_mode = render_mode
        self.reward_path = reward_path
        self.continuous = continuous
        self.backend = make_backend(backend)
        self.possible_agents = list(scenario.agent_names)
        self.agents: list[str] = []
        self.vmax = top_speed(scenario.dt)
        xmin, ymin, xmax, ymax = scenario.bounds
        self.world_center = np.array([(xmin + xmax) / 2, (ymin + ymax) / 2])
        self.world_half = np.array([(xmax - xmin) / 2, (ymax - ymin) / 2])
        self._base_target = scenario.target_polygon()
        self._rng = np.random.default_rng()
        self._sensor = sensor_offsets(scenario.coverage_radius)
        self._disk_area = math.pi * scenario.coverage_radius**2
        self._coverage_for: dict[float, Any] = {}  # per target rotation: the coverage object in the target's frame
        self._coverage: Any = None
        self._renderer: Any = None
        self.world: World | None = None
        self.t = 0
        self.history: list[dict[str, float]] = []
        self.event_log: list[tuple[int, tuple[str, ...]]] = []
        self._pending_dead: list[str] = []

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
        seed = check_seed(seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        s = self.scenario
        spawn = options.get("positions")
        if spawn is not None:
            spawn = check_points("options['positions']", spawn, s.count)
        self._place_target(options)
        if spawn is None:
            spawn = (
                np.asarray(s.spawn, dtype=float) if isinstance(s.spawn, tuple) else random_spawn(s, self._rng, s.count)
            )
        self.world = World(s.bounds, s.body_radius, s.dt)
        for p in spawn:
            self.world.add_agent((float(p[0]), float(p[1])))
        self.possible_agents = list(s.agent_names)
        self._index_of = {f"uav_{i}": i for i in range(self.world.size)}
        self.agents = list(self.possible_agents)
        self.t = 0
        self._pending_dead = []
        self._start_faults()
        self.history = []
        self._evaluate(set())
        if self._fire_due():
            self._evaluate_quiet()
            self._pending_dead = []  # killed before the episode's first step: never reported
        return dict(self._obs), dict(self._infos)

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One step of the paper's loop, then the events scheduled for its end (see :meth:`_fire_due`)."""
        assert self.world is not None, "call reset() first"
        dead_before, self._pending_dead = self._pending_dead, []
        thrust = self._thrust(actions)  # actions
        if self._faults.has_thrust:  # actuator faults and wind
            thrust = self._faults.thrust(self.t, thrust, self.world.positions)
        contacts, records = self.world.step(thrust)  # physics
        if self._motion is not None:  # a moving target (dynamic area coverage)
            bounds = self._local_target.bounds
            self._set_offset(self._motion.advance(self.target_offset, bounds, self.scenario.bounds, self.scenario.dt))
        self.t += 1
        self._evaluate(contacts, records)  # comm graph, coverage, reward, observations
        step_rewards, step_infos = self._rewards, self._infos
        if self._fire_due():  # the scheduled events of this step
            self._evaluate_quiet()  # the step's rewards stand for the killed; observations show the survivors
            self._pending_dead = []
        return self._step_result(dead_before, self._fired_now, step_rewards, step_infos)

    def _step_result(
        self, dead_before: list[str], fired: list[str], step_rewards: dict, step_infos: dict
    ) -> tuple[dict, dict, dict, dict, dict]:
        """The five dicts of :meth:`step`: live agents, then those killed between steps, then those
        killed by this step's events (terminated, with this step's reward)."""
        truncated = self.t >= self.scenario.max_steps
        obs, rewards, infos = dict(self._obs), dict(self._rewards), dict(self._infos)
        terms = dict.fromkeys(self.agents, False)
        truncs = dict.fromkeys(self.agents, truncated)
        for name in dead_before + fired:
            obs[name] = np.zeros(OBS_SIZE, dtype=np.float32)
            rewards[name] = step_rewards[name] if name in fired else 0.0
            infos[name] = {**step_infos[name], "killed": True} if name in fired else {"killed": True}
            terms[name] = True
            truncs[name] = False
        if truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terms, truncs, infos

    def _index(self, name: Any) -> int | None:
        """The world index of agent ``name`` (None: no such agent); ValueError when not a string."""
        if not isinstance(name, str):
            raise ValueError(f"agent names must be strings such as 'uav_0', got {name!r}")
        return self._index_of.get(name)

    def _thrust(self, actions: dict[str, Any]) -> np.ndarray:
        """(N_total, 2) thrust: each live agent's action (:func:`sandbox.core.inputs.thrust_table`)."""
        assert self.world is not None
        return thrust_table(actions, self._index_of, self._index, self.world.alive, self.continuous)

    # -- the pure pipeline --------------------------------------------------
    def _evaluate(self, contacts: set[tuple[int, int]], records: tuple | None = None) -> None:
        """Graph, coverage, penalty, reward and observations of the live agents; appends to history.
        ``records``: the live UAVs' (indices, x y vx vy rows) when just read (else read here)."""
        s, b = self.scenario, self.backend
        assert self.world is not None
        live, pv = records if records is not None else self.world.live_records()
        pos, n = pv[:, 0:2], len(live)
        tab = b.tables(pos, s.comm_range, s.body_radius, NEIGHBOURS)  # Eq. 2, Algorithm 1, Eq. 8's test
        self.failed_links = np.zeros((0, 2), dtype=np.int64)
        if self._faults.has_links:  # failed links leave the one comm graph before the reachable sets are found
            failed = self._faults.failed_links(self.t, live, pos, tab.graph.edges, self._fault_rng)
            if failed.any():
                self.failed_links = live[tab.graph.edges[failed]]
                tab = without_links(tab, pos, failed, s.comm_range, s.body_radius, NEIGHBOURS)
        labels, count = tab.graph.labels, tab.graph.count
        pairs = self._with_contacts(tab.pairs, live, contacts)
        t_area = self.target_area
        scene = (self._coverage, self.target_offset, self._sensor, self._frame, self._disk_area, t_area)
        comp, own, total, sizes, obs, reward, hits, big = b.evaluate(  # Eqs. 3-9, the observations
            pv, tab, pairs, *scene, s.collision_discount, (self._gap_points, self._gap_area)
        )
        group = comp[labels]
        member_sizes = sizes[labels]
        if self._faults.has_sensing:  # what the UAVs observe, not what is
            obs = self._faults.observe(self.t, live, obs, OBS_SLICES, self.world_half, NEIGHBOURS, self._fault_rng)
        self.graph, self.live_index, self.component_areas = tab.graph, live, comp
        self.collision_pairs = live[pairs]
        self._metrics = {
            "step": self.t,
            "connected_coverage": float(comp[big]) / self.target_area if n else 0.0,
            "total_coverage": total / self.target_area,
            "components": count,
            "largest_component": int(sizes[big]) if n else 0,
            "alive": n,
            "collisions": len(pairs),
            "mean_reward": float(reward.sum()) / n if n else 0.0,
        }
        self.history.append(dict(self._metrics))
        names = [f"uav_{g}" for g in live.tolist()]
        self._obs = dict(zip(names, obs))
        self._rewards = dict(zip(names, reward.tolist()))
        self._infos = {
            a: {
                "coverage": g / t_area,
                "own_coverage": o / t_area,
                "components": count,
                "component_size": z,
                "collisions": h,
            }
            for a, g, o, z, h in zip(names, group.tolist(), own.tolist(), member_sizes.tolist(), hits.tolist())
        }

    @staticmethod
    def _with_contacts(pairs: np.ndarray, live: np.ndarray, contacts: set[tuple[int, int]]) -> np.ndarray:
        """Eq. 8's pairs (rows into ``live``) plus the live pairs pymunk saw touch during the step, sorted."""
        if not contacts:
            return pairs
        n = len(live)
        row = dict(zip(live.tolist(), range(n)))
        touched = [row[i] * n + row[j] for i, j in contacts if i in row and j in row]
        code = np.union1d(pairs[:, 0] * n + pairs[:, 1], touched)  # pair (i, j), i < j, as i * n + j
        return np.stack([code // n, code % n], axis=1)

    def _evaluate_quiet(self) -> None:
        """:meth:`_evaluate` between steps: the state changes, the history does not."""
        self._evaluate(set())
        self.history.pop()

    def _place_target(self, options: dict) -> None:
        s = self.scenario
        angle, offset = place_target(s, self._base_target, self._rng, options)
        if angle not in self._coverage_for:
            poly = rotated(self._base_target, angle)
            cov = ExactCoverage if self.reward_path == "exact" else RasterCoverage
            self._coverage_for = {angle: cov(poly, s.coverage_radius)}
        if self._coverage is not self._coverage_for[angle]:
            self._coverage = self._coverage_for[angle]
            self._gap_points = grid_points(self._coverage.target, GAP_POINTS)  # the gap view's, target frame
            self._gap_area = self._coverage.target.area / max(1, len(self._gap_points))
            self._local_meet = meeting_point(self._coverage.target)  # moves with the target, never recomputed
        self._local_target = self._coverage.target
        self._motion = MotionState(s.motion, self._local_target.centroid.coords[0]) if s.motion else None
        self._set_offset(offset)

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
        """Launch a new UAV at ``pos`` (clamped inside the walls); returns its name (``uav_<next index>``)."""
        assert self.world is not None, "call reset() first"
        name = self._add(check_point("pos", pos))
        self._evaluate_quiet()
        return name

    def _add(self, pos: tuple[float, float]) -> str:
        assert self.world is not None
        idx = self.world.add_agent(pos)
        name = f"uav_{idx}"
        self._index_of[name] = idx
        if name not in self.possible_agents:
            self.possible_agents.append(name)
        self.agents.append(name)
        return name

    def move_agent(self, agent: str, pos: tuple[float, float]) -> None:
        """Teleport a live UAV (stopped) to ``pos`` (clamped inside the walls)."""
        idx = self._index(agent)
        if idx is None or agent not in self.agents:
            raise KeyError(f"no live agent {agent!r}")
        assert self.world is not None
        self.world.move_agent(idx, check_point("pos", pos))
        self._evaluate_quiet()

    # -- reading the state ----------------------------------------------------
    def observe_all(self) -> dict[str, np.ndarray]:
        """Current observations of the live agents (kept current by kills, adds and moves)."""
        return dict(self._obs)

    def metrics(self) -> dict[str, float]:
        """Swarm-level figures after the last step (coverage as fractions)."""
        return dict(self._metrics)

    def state_arrays(self) -> dict[str, Any]:
        """Everything a renderer needs, as plain arrays (no pymunk objects)."""
        assert self.world is not None
        pos, vel = self.world.state()
        g: Graph = self.graph
        return {
            "positions": pos,
            "velocities": vel,
            "alive": self.world.alive.copy(),
            "live_index": self.live_index,
            "labels": g.labels,
            "edges": self.live_index[g.edges] if len(g.edges) else np.zeros((0, 2), dtype=np.int64),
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
