"""The scripting API: one scenario, one policy, one env; step it, break it, watch it.

The policy is passed in (any object with ``name``, ``reset(env, seed)`` and
``act(env, obs)``, such as ``agents.policies.make_policy(...)``); this module
never imports ``agents``. Example: kill three UAVs at step 60, plot coverage::

    from agents.policies import make_policy
    from sandbox.session import Session

    sb = Session.from_scenario("default", policy=lambda env: make_policy("lloyd", env), seed=0)
    sb.run(60)
    sb.kill(["uav_1", "uav_4", "uav_6"])
    sb.run(90)
    sb.plot("coverage.png")

The episode is not cut at the scenario's ``max_steps``: a lesson runs for
as many steps as it asks for. Scenario ``[[events]]`` fire on schedule, at the
same moment of a step as :meth:`Session.kill` (``CoverageEnv._fire_due``), and
both are logged in :attr:`Session.kills`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .core.catalog import load
from .core.scenario import Scenario
from .files import atomic_write
from .pz_env import CoverageEnv

#: Steps a lesson may run regardless of the scenario's ``max_steps``.
ENDLESS = 10**9

#: A policy object, or a function of the env that builds one.
PolicyArg = Any | Callable[[CoverageEnv], Any]


class Session:
    """One scenario, one policy, one env: step it, break it, watch it."""

    def __init__(
        self,
        scenario: Scenario,
        policy: PolicyArg,
        seed: int = 0,
        reward_path: str = "exact",
    ) -> None:
        self.scenario = scenario
        self.seed = int(seed)
        self.env = CoverageEnv(
            scenario.with_changes(max_steps=max(scenario.max_steps, ENDLESS)), reward_path=reward_path
        )
        self.obs, _ = self.env.reset(seed=self.seed)
        self.policy = self._build(policy)
        self.policy.reset(self.env, seed=self.seed)
        self.history: list[dict[str, float]] = [self.env.metrics()]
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
        """Steps taken since the last reset."""
        return self.env.t

    def step(self) -> dict[str, float]:
        """One policy decision and one env step; returns the new metrics."""
        actions = self.policy.act(self.env, self.obs)
        obs, *_ = self.env.step(actions)
        self.obs = {a: obs[a] for a in self.env.agents}
        m = self.env.metrics()
        self.history.append(m)
        return m

    def run(self, steps: int) -> list[dict[str, float]]:
        """``steps`` steps; returns their metrics."""
        return [self.step() for _ in range(int(steps))]

    def reset(self, seed: int | None = None) -> None:
        """A fresh episode (same seed unless given); clears history and kills."""
        if seed is not None:
            self.seed = int(seed)
        self.obs, _ = self.env.reset(seed=self.seed)
        self.policy.reset(self.env, seed=self.seed)
        self.history = [self.env.metrics()]

    def set_policy(self, policy: PolicyArg) -> None:
        """Swap the policy mid-episode."""
        built = self._build(policy)
        built.reset(self.env, seed=self.seed)
        self.policy = built

    # -- failure injection and interaction --------------------------------------
    def kill(self, names: str | Iterable[str]) -> list[str]:
        """Fail UAVs now (before the next step); returns the ones that were alive."""
        if isinstance(names, str):
            names = [names]
        names = list(names)
        for n in names:
            if n not in self.env.possible_agents:
                raise KeyError(f"unknown agent {n!r} (agents are {', '.join(self.env.possible_agents)})")
        killed = self.env.kill_agents(names)
        if killed:
            self._refresh()
        return killed

    def add(self, pos: Sequence[float]) -> str:
        """Launch a UAV at ``pos``; returns its name."""
        name = self.env.add_agent((float(pos[0]), float(pos[1])))
        self._refresh()
        return name

    def uav_at(self, point: Sequence[float], max_dist: float) -> str | None:
        """The live UAV nearest ``point`` within ``max_dist``, if any."""
        assert self.env.world is not None
        idx = self.env.world.nearest((float(point[0]), float(point[1])), max_dist)
        return None if idx is None else f"uav_{idx}"

    def grab(self, name: str, point: Sequence[float]) -> None:
        """Attach a UAV to the mouse (see :meth:`World.grab`)."""
        assert self.env.world is not None
        self.env.world.grab(int(name[4:]), (float(point[0]), float(point[1])))

    def drag_to(self, point: Sequence[float]) -> None:
        assert self.env.world is not None
        self.env.world.drag_to((float(point[0]), float(point[1])))

    def release(self) -> None:
        assert self.env.world is not None
        self.env.world.release()

    def _refresh(self) -> None:
        self.obs = self.env.observe_all()

    # -- looking --------------------------------------------------------------------
    def metrics(self) -> dict[str, float]:
        """``env.metrics()``: coverage fractions, components, alive, step."""
        return self.env.metrics()

    def positions(self) -> np.ndarray:
        """(N_total, 2) positions (wrecks included)."""
        assert self.env.world is not None
        return self.env.world.positions()

    def renderer(self, size: tuple[int, int] = (480, 480)) -> Any:
        """A cached off-screen :class:`Renderer` of this size."""
        key = (int(size[0]), int(size[1]))
        r = self._renderers.get(key)
        if r is None:
            from .viewer.render import Renderer

            r = self._renderers[key] = Renderer(self.scenario.bounds, size=key)
        return r

    def state(self) -> dict[str, Any]:
        """``env.state_arrays()``: what the renderer draws."""
        return self.env.state_arrays()

    def draw(self, surface: Any, renderer: Any, positions: np.ndarray | None = None, fps: float | None = None) -> None:
        """Draw the current state onto a pygame Surface."""
        renderer.draw(
            surface, self.state(), positions=positions, policy=self.policy_name, fps=fps, title=self.scenario.name
        )

    def frame(self, size: tuple[int, int] = (480, 480)) -> np.ndarray:
        """The current state drawn off-screen, as an ``(H, W, 3)`` uint8 array."""
        from .viewer.render import surface_to_array

        r = self.renderer(size)
        self.draw(r.surface, r)
        return surface_to_array(r.surface)

    def plot(
        self, path: str | os.PathLike[str], kill_steps: Iterable[int] | None = None, title: str | None = None
    ) -> Path:
        """Coverage over time as a PNG, failure steps marked; written atomically."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        path = Path(path)
        steps = [int(m["step"]) for m in self.history]
        conn = [100 * m["connected_coverage"] for m in self.history]
        total = [100 * m["total_coverage"] for m in self.history]
        if kill_steps is None:
            marks = [(s, ", ".join(n)) for s, n in self.kills]
        else:
            marks = [(int(s), "") for s in kill_steps]
        fig = Figure(figsize=(7.0, 3.6), dpi=110)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(steps, total, color="#8c98aa", lw=1.6, label="total coverage")
        ax.plot(steps, conn, color="#e0a400", lw=2.2, label="connected coverage")
        for k, (s, label) in enumerate(marks):
            ax.axvline(s, color="#d94848", ls="--", lw=1.2, label="failure" if k == 0 else None)
            if label:
                ax.annotate(
                    f"kill {label}",
                    (s, 2),
                    xytext=(4, 0),
                    textcoords="offset points",
                    color="#d94848",
                    fontsize=8,
                    rotation=90,
                    va="bottom",
                )
        ax.set_xlabel("step")
        ax.set_ylabel("coverage of the target (%)")
        ax.set_ylim(0, 100)
        ax.set_xlim(0, max(steps[-1], 1))
        ax.grid(alpha=0.3)
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8, frameon=False)
        ax.set_title(title or f"{self.scenario.name} | {self.policy_name} | seed {self.seed}", fontsize=9, pad=22)
        fig.tight_layout()
        atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
        return path
