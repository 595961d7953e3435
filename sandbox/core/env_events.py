"""The event queue and fault processes of :class:`~sandbox.core.env.CoverageEnv`.

One moment of a step for every event (a scenario's ``[[events]]``, ``--kill``,
a kill made between steps): see :meth:`EventsAndFaults._fire_due`. The fault
processes (:mod:`sandbox.core.faults`) act at three places of the step: the
thrust before physics, the comm links before the reachable sets are found,
the observations after they are built (see ``CoverageEnv.step``/``_evaluate``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .events import choose_victims, holds, parse_condition, random_victims
from .fault_effects import FaultEffects
from .faults import RANDOM_KINDS


class EventsAndFaults:
    """The part of the env that fires events and holds the episode's fault processes."""

    # provided by CoverageEnv
    scenario: Any
    world: Any
    agents: list[str]
    t: int
    _rng: np.random.Generator
    _metrics: dict[str, Any]
    _infos: dict[str, dict[str, Any]]
    _index_of: dict[str, int]
    _pending_dead: list[str]

    # -- events and faults -------------------------------------------------------
    def _start_faults(self) -> None:
        """This episode's event queue and fault processes; their random draws come from generators
        spawned off the env's own (so they do not shift the spawn and target draws)."""
        s = self.scenario
        self._events = list(s.events)
        self._conditions = {k: parse_condition(e.when, "when") for k, e in enumerate(s.events) if e.when is not None}
        self._fired_once: set[int] = set()
        self.event_log = []
        self.fired: list[tuple[int, str]] = []
        self._faults = FaultEffects(s.faults, s.comm_range)
        needs = any(e.kill_random for e in s.events) or any(f.kind in RANDOM_KINDS for f in s.faults)
        self._fault_rng, self._event_rng = self._rng.spawn(2) if needs else (None, None)

    def add_fault(self, fault: Any) -> None:
        """Start a fault process (:class:`~sandbox.core.faults.Fault`) now, in this episode only.

        Its ``start``/``end`` are steps of the episode; it acts from the next evaluation on."""
        self._faults.add(fault)
        if fault.kind in RANDOM_KINDS and self._fault_rng is None:
            self._fault_rng = self._rng.spawn(1)[0]

    def _fire_due(self) -> bool:
        """Fire the events due at step ``t`` (the one moment events happen); True if the swarm changed.

        An event with ``step = s`` fires once ``s`` steps have been taken: at the
        end of the step that brings ``t`` to ``s`` (in ``reset`` for ``s = 0``),
        after that step's rewards and before the next actions are chosen; one
        with ``when`` fires at the first such moment its condition holds. This
        is also when a kill made between steps (:meth:`kill_agents`) happens.
        The caller re-evaluates once if anything changed.
        """
        changed = False
        self._fired_now: list[str] = []
        for k, ev in enumerate(self._events):
            if ev.step is None:
                if k in self._fired_once or not holds(self._conditions[k], self._metrics):
                    continue
                self._fired_once.add(k)
            elif ev.step != self.t:
                continue
            changed |= self._apply_event(ev)
        return changed

    def _apply_event(self, ev: Any) -> bool:
        """Do what one event says (no evaluation); True if the swarm changed."""
        self.fired.append((self.t, ev.describe()))
        killed = self._kill(list(ev.kill) + self._victims(ev))
        self._fired_now += killed
        return bool(killed) | self._revive(ev.revive) | self._launch(ev.add)

    def fire_event(self, ev: Any) -> None:
        """Fire an :class:`~sandbox.core.events.Event` now, between steps (one evaluation; its
        ``step``/``when`` are ignored). Killed UAVs are reported terminated by the next step."""
        self._fired_now = []
        if self._apply_event(ev):
            self._evaluate_quiet()

    def _victims(self, ev: Any) -> list[str]:
        """The UAVs ``kill_random`` and ``kill_where`` pick, from the state at the event."""
        assert self.world is not None
        names: list[str] = []
        if ev.kill_random:
            live = np.flatnonzero(self.world.alive).tolist()
            names += [f"uav_{i}" for i in random_victims(ev.kill_random, live, self._event_rng)]
        if ev.kill_where:
            own = np.array([self._infos[f"uav_{g}"]["own_coverage"] for g in self.live_index.tolist()])
            rows = choose_victims(ev.kill_where, ev.count, len(self.live_index), self.graph.edges, own)
            names += [f"uav_{int(self.live_index[r])}" for r in rows]
        return names

    def _revive(self, names: tuple[str, ...]) -> bool:
        assert self.world is not None
        back = [n for n in names if self.world.revive(self._index_of[n])]
        self.agents += back
        return bool(back)

    def _launch(self, points: tuple[tuple[float, float], ...]) -> bool:
        for p in points:
            self._add(p)
        return bool(points)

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
