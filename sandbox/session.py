"""The scripting API: one scenario, one policy, one env; step it, break it, rewind it, watch it.

The policy is passed in (any object with ``name``, ``reset(env, seed)`` and
``act(env, obs)``, or a function of the env that builds one, such as
``lambda env: agents.policies.make_policy("lloyd", env)``); this module
never imports ``agents``. Example: kill three UAVs at step 60, plot coverage::

    from agents.policies import make_policy
    from sandbox.session import Session

    sb = Session.from_scenario("default", policy=lambda env: make_policy("lloyd", env), seed=0)
    sb.run(60)
    sb.kill(["uav_1", "uav_4", "uav_6"])
    sb.run(90)
    sb.plot("coverage.png")

A run is data (:mod:`sandbox.runlog`): the scenario, the seed, the actions
taken at each step and the edits made between steps (kills, adds, drags,
policy switches). :meth:`Session.seek` goes to any step of the run by
replaying it from the start, so the state after ``seek(t)`` is the state the
run first reached at step ``t``, bit for bit; an edit made there forks the
run (the later part of the old branch is dropped), while :meth:`step`
follows the recorded branch as long as there is one.

The episode is not cut at the scenario's ``max_steps``: a lesson runs for as
many steps as it asks for. Scenario ``[[events]]`` fire on schedule, at the
same moment of a step as :meth:`Session.kill`, and both are logged in
:attr:`Session.kills`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import runlog
from .core.catalog import load
from .core.errors import UserError
from .core.scenario import Scenario
from .pz_env import CoverageEnv
from .session_view import SessionView

#: Steps a lesson may run regardless of the scenario's ``max_steps``.
ENDLESS = 10**9
#: Largest swarm whose lambda_2 is kept in the history (an eigenvalue per step costs more above it).
LAMBDA2_LIMIT = 64

#: A policy object, or a function of the env that builds one.
PolicyArg = Any | Callable[[CoverageEnv], Any]


class Session(SessionView):
    """One scenario, one policy, one env, and the run so far as data."""

    def __init__(self, scenario: Scenario, policy: PolicyArg, seed: int = 0, reward_path: str = "exact") -> None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: must be a whole number >= 0, got {seed!r}")
        self.scenario = scenario
        self.seed = int(seed)
        self.reward_path = reward_path
        self.env = CoverageEnv(
            scenario.with_changes(max_steps=max(scenario.max_steps, ENDLESS)), reward_path=reward_path
        )
        self.obs, _ = self.env.reset(seed=self.seed)
        self.policy = self._build(policy)
        self.policy.reset(self.env, seed=self.seed)
        self._policies = {self.policy_name: self.policy}
        self._first_policy = self.policy_name
        self.actions: list[dict[str, Any]] = []  # the branch: what was done at each step
        self.log: list[dict[str, Any]] = []  # edits between steps, in order
        self.history: list[dict[str, float]] = [self._metrics()]
        self._grabbed: str | None = None
        self._here: list[dict[str, Any]] = []  # edits made at the current step on this visit
        self._edits_at: set[int] = set()  # steps at which kills, adds or faults were made here
        self._drag_pos: list[float] | None = None
        self._renderers: dict[tuple[int, int], Any] = {}

    @classmethod
    def from_scenario(
        cls,
        path_or_name: str | os.PathLike[str] | Scenario | None,
        policy: PolicyArg,
        seed: int = 0,
        reward_path: str = "exact",
    ) -> Session:
        """Load a scenario file or shipped name (``"failure-drill"``) and start an episode."""
        return cls(load(path_or_name), policy=policy, seed=seed, reward_path=reward_path)

    def _build(self, policy: PolicyArg) -> Any:
        return policy if hasattr(policy, "act") else policy(self.env)

    @property
    def policy_name(self) -> str:
        return str(self.policy.name)

    @property
    def kills(self) -> list[tuple[int, tuple[str, ...]]]:
        """Every failure so far, scheduled or made with :meth:`kill`: (step, names)."""
        return list(self.env.event_log)

    # -- running ----------------------------------------------------------------
    @property
    def t(self) -> int:
        """Steps taken since the start of the run."""
        return self.env.t

    @property
    def length(self) -> int:
        """Steps in the recorded branch (``t`` can be anywhere in 0..length)."""
        return len(self.actions)

    def step(self) -> dict[str, float]:
        """One step: the recorded one if the branch goes on from here, else a policy decision."""
        t = self.env.t
        self._apply_log(t)
        if t < len(self.actions):
            actions = self.actions[t]
        else:
            actions = {a: runlog.action_to_json(v) for a, v in self.policy.act(self.env, self.obs).items()}
            self.actions.append(actions)
        self._advance(actions)
        return self.history[-1]

    def _advance(self, actions: dict[str, Any]) -> None:
        obs, *_ = self.env.step(actions)
        self.obs = {a: obs[a] for a in self.env.agents}
        self._here = []
        del self.history[self.env.t :]
        self.history.append(self._metrics())

    def _metrics(self) -> dict[str, float]:
        """``env.metrics()`` plus ``lambda2``, the comm graph's algebraic connectivity (NaN above
        :data:`LAMBDA2_LIMIT` UAVs, where the eigenvalue costs more than the step)."""
        from .core.recovery import algebraic_connectivity

        m = self.env.metrics()
        g = self.env.graph
        n = len(g.labels)
        if g.count > 1:
            m["lambda2"] = 0.0  # a disconnected graph's, exactly
        else:
            m["lambda2"] = algebraic_connectivity(n, g.edges) if n <= LAMBDA2_LIMIT else float("nan")
        return m

    def run(self, steps: int) -> list[dict[str, float]]:
        """``steps`` steps; returns their metrics."""
        return [self.step() for _ in range(int(steps))]

    def run_until(self, condition: Callable[[dict[str, float]], bool], within: int) -> int | None:
        """Step until ``condition(metrics)`` holds, at most ``within`` steps; the steps it took, or None."""
        if condition(self.metrics()):
            return 0
        for k in range(1, int(within) + 1):
            if condition(self.step()):
                return k
        return None

    def reset(self, seed: int | None = None) -> None:
        """A fresh run (same seed unless given): the recorded branch and edits are dropped."""
        if seed is not None:
            self.seed = int(seed)
        self.actions, self.log = [], []
        self.policy = self._policies[self._first_policy]
        self._restart()

    def _restart(self) -> None:
        self.obs, _ = self.env.reset(seed=self.seed)
        self.policy.reset(self.env, seed=self.seed)
        self._grabbed = None
        self._drag_pos = None
        self._here = []
        self._edits_at = set()
        self.history = [self._metrics()]

    def set_policy(self, policy: PolicyArg) -> None:
        """Swap the policy from the next step on (an edit: it forks the run here)."""
        built = self._build(policy)
        built.reset(self.env, seed=self.seed)
        self._policies[str(built.name)] = built
        self._edit({"kind": "policy", "name": str(built.name)})
        self.policy = built

    # -- the timeline -----------------------------------------------------------
    def seek(self, t: int) -> None:
        """Go to step ``t`` of the recorded branch (0..length): the state the run first reached there."""
        if isinstance(t, bool) or not isinstance(t, (int, np.integer)) or not 0 <= t <= len(self.actions):
            raise ValueError(f"t: must be a step in 0..{len(self.actions)}, got {t!r}")
        t = int(t)
        if t < self.env.t:
            self.policy = self._policies[self._first_policy]
            self._restart()
        while self.env.t < t:
            k = self.env.t
            self._apply_log(k)
            self._advance(self.actions[k])

    def _apply_log(self, t: int) -> None:
        """Replay the edits logged at step ``t`` (the ones made before step ``t + 1``)."""
        for entry in self.log:
            if entry["t"] == t and not any(entry is e for e in self._here):
                self._do(entry)
                self._here.append(entry)

    def _edit(self, entry: dict[str, Any]) -> None:
        """Record an edit made now and apply it; if the branch went on past here, this forks it."""
        t = self.env.t
        ahead = t < len(self.actions) or any(
            e["t"] > t or (e["t"] == t and not any(e is h for h in self._here)) for e in self.log
        )
        if ahead:  # the old branch's future is dropped; what was done here on this visit stays
            self.actions = self.actions[:t]
            self.log = [e for e in self.log if e["t"] < t] + self._here
        last = self._here[-1] if self._here else None
        if entry["kind"] in ("drag", "target") and last is not None and last["kind"] == entry["kind"]:
            last["pos"] = entry["pos"]  # only the last mouse position before a step matters
            self._do(last)
            return
        entry = {"t": t, **entry}
        self.log.append(entry)
        self._here.append(entry)
        self._do(entry)

    def _do(self, entry: dict[str, Any]) -> None:
        world = self.env.world
        assert world is not None
        kind = entry["kind"]
        if kind == "kill":
            if self.env.kill_agents(list(entry["names"])):
                self.obs = self.env.observe_all()
        elif kind == "add":
            self.env.add_agent((float(entry["pos"][0]), float(entry["pos"][1])))
            self.obs = self.env.observe_all()
        elif kind == "grab":
            world.grab(int(entry["name"][4:]), (float(entry["pos"][0]), float(entry["pos"][1])))
            self._grabbed = entry["name"] if world.grabbed is not None else None
        elif kind == "drag":
            world.drag_to((float(entry["pos"][0]), float(entry["pos"][1])))
        elif kind == "release":
            world.release()
            self._grabbed = self._drag_pos = None
        elif kind == "policy":
            self.policy = self._policies[entry["name"]]
        elif kind == "inject":
            self._inject(entry["spec"])
        elif kind == "target":
            self.env.move_target((float(entry["pos"][0]), float(entry["pos"][1])))
            self.obs = self.env.observe_all()
        if kind in ("kill", "add", "inject"):
            self._edits_at.add(self.env.t)

    # -- failure injection and interaction --------------------------------------
    def kill(self, names: str | Iterable[str]) -> list[str]:
        """Fail UAVs now (before the next step); returns the ones that were alive."""
        names = [names] if isinstance(names, str) else list(names)
        for n in names:
            if n not in self.env.possible_agents:
                raise KeyError(f"unknown agent {n!r} (agents are {', '.join(self.env.possible_agents)})")
        live = [n for n in names if n in self.env.agents]
        if live:
            self._edit({"kind": "kill", "names": live})
        return live

    def inject(self, spec: str) -> None:
        """A fault now, as ``--fault`` writes it: an event (``kill_random:count=2``,
        ``kill_where:rule=articulation_point``, ``revive:agents=uav_1``, ``add:at=0.1;0.2``) fires at
        once; a process (``link_dropout:p=0.1``, ``wind:force=0.5;0``) acts from the next step."""
        self._parse(spec)  # refuse a bad spec before it enters the run
        self._edit({"kind": "inject", "spec": spec})

    def _parse(self, spec: str) -> Any:
        from .core.events import EVENT_KINDS, parse_event_spec
        from .core.faults import parse_fault_spec

        names, kind = self.env.possible_agents, spec.partition(":")[0].strip()
        if kind in EVENT_KINDS:
            full = spec if ("step=" in spec or "when=" in spec) else f"{spec}{',' if ':' in spec else ':'}step=0"
            return parse_event_spec(full, names, ENDLESS, arg="spec")
        return parse_fault_spec(spec, names, arg="spec")

    def _inject(self, spec: str) -> None:
        made = self._parse(spec)
        if hasattr(made, "kind"):
            self.env.add_fault(made)
        else:
            self.env.fire_event(made)
        self.obs = self.env.observe_all()

    def move_target(self, offset: Sequence[float]) -> None:
        """Move the whole target to ``offset`` (its translation from the scenario's place); the swarm
        follows it (dynamic area coverage). ValueError if it would leave the world."""
        dx, dy = self.env.check_target_offset((offset[0], offset[1]))  # refused before it enters the run
        self._edit({"kind": "target", "pos": [dx, dy]})

    def add(self, pos: Sequence[float]) -> str:
        """Launch a UAV at ``pos``; returns its name."""
        x, y = float(pos[0]), float(pos[1])
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ValueError(f"pos: must be finite, got {tuple(pos)!r}")
        self._edit({"kind": "add", "pos": [x, y]})
        return self.env.possible_agents[-1]

    def drag(self, name: str, point: Sequence[float]) -> None:
        """Hold UAV ``name`` at ``point`` as the mouse does (it follows through a joint, still colliding),
        until :meth:`release`."""
        if name not in self.env.agents:
            raise KeyError(f"no live agent {name!r}")
        pos = [float(point[0]), float(point[1])]
        if not all(np.isfinite(pos)):
            raise ValueError(f"point: must be finite, got {tuple(point)!r}")
        if self._grabbed != name:
            self._edit({"kind": "grab", "name": name, "pos": pos})
        elif pos != self._drag_pos:
            self._edit({"kind": "drag", "pos": pos})
        self._drag_pos = pos

    def release(self, name: str | None = None) -> None:
        """Let go of the dragged UAV (``name``, if given, must be the one held)."""
        if self._grabbed is None or (name is not None and name != self._grabbed):
            return
        self._edit({"kind": "release"})

    # The app's mouse: grab under the cursor, move, let go.
    def grab(self, name: str, point: Sequence[float]) -> None:
        self.drag(name, point)

    def drag_to(self, point: Sequence[float]) -> None:
        if self._grabbed is not None:
            self.drag(self._grabbed, point)

    def uav_at(self, point: Sequence[float], max_dist: float) -> str | None:
        """The live UAV nearest ``point`` within ``max_dist``, if any."""
        assert self.env.world is not None
        idx = self.env.world.nearest((float(point[0]), float(point[1])), max_dist)
        return None if idx is None else f"uav_{idx}"

    # -- saving -------------------------------------------------------------------
    def to_run(self) -> dict[str, Any]:
        """The run as plain data (what :func:`sandbox.runlog.save` writes)."""
        return {
            "scenario": runlog.scenario_to_dict(self.scenario),
            "seed": self.seed,
            "reward_path": self.reward_path,
            "policy": self._first_policy,
            "actions": self.actions,
            "log": [dict(e) for e in self.log],
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the run to a small JSON file (atomically)."""
        return runlog.save(path, self.to_run())

    @classmethod
    def load(cls, path: str | os.PathLike[str], policies: Callable[[str], PolicyArg]) -> Session:
        """A saved run at its last step. ``policies(name)`` builds each policy the run names."""
        data = runlog.load(path)
        names = [data["policy"]] + [e["name"] for e in data["log"] if e["kind"] == "policy"]
        try:
            made = {n: policies(n) for n in dict.fromkeys(names)}
        except UserError as exc:
            raise UserError(f"{path}: policy: {exc}") from None
        sb = cls(data["scenario"], policy=made[data["policy"]], seed=data["seed"], reward_path=data["reward_path"])
        for n, p in made.items():
            if n != sb.policy_name:
                built = sb._build(p)
                built.reset(sb.env, seed=sb.seed)
                sb._policies[n] = built
        sb.actions = data["actions"]
        sb.log = data["log"]
        try:
            sb.seek(len(sb.actions))
            sb._apply_log(len(sb.actions))  # edits made after the last step, before saving
        except (KeyError, ValueError) as exc:
            raise UserError(f"{path}: log: does not replay on this scenario ({exc})") from None
        return sb

    # -- looking --------------------------------------------------------------------
    def metrics(self) -> dict[str, float]:
        """``env.metrics()``: coverage fractions, components, alive, step."""
        return self.env.metrics()

    def positions(self) -> np.ndarray:
        """(N, 2) positions in ``possible_agents`` order; NaN for dead UAVs."""
        assert self.env.world is not None
        pos = self.env.world.positions().copy()
        pos[~self.env.world.alive] = np.nan
        return pos

    def body_positions(self) -> np.ndarray:
        """(N, 2) positions of every body ever launched, wrecks where they fell (what is drawn)."""
        assert self.env.world is not None
        return self.env.world.positions()
