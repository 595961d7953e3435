"""A small scripting API for lessons, the CLI, the app and the tests.

Example: kill three UAVs at step 60, record, plot coverage over time::

    from sandbox.lesson import Sandbox

    sb = Sandbox.from_scenario("default", policy="lloyd", seed=0)
    frames = [sb.frame()]
    for t in range(150):
        if t == 60:
            sb.kill(["uav_1", "uav_4", "uav_6"])
        sb.step()
        frames.append(sb.frame())
    sb.plot("coverage.png")

The episode is not cut at the scenario's ``max_steps``: a lesson runs for
as many steps as it asks for. Scenario ``[[events]]`` still fire on
schedule (``env.step`` applies them) and are logged in :attr:`Sandbox.kills`
together with the kills made through :meth:`Sandbox.kill`.
"""

from __future__ import annotations

import importlib.util
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from .env import CoverageEnv
from .errors import UserError
from .scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_ACTOR = ROOT / "assets" / "default_actor.pt"
#: Steps a lesson may run regardless of the scenario's ``max_steps``.
ENDLESS = 10**9


def available_policies() -> list[str]:
    """Policy names that can be built in this checkout, best first."""
    names = []
    if DEFAULT_ACTOR.is_file() and importlib.util.find_spec("agents.maddpg") is not None:
        names.append("learned")
    if importlib.util.find_spec("agents.lloyd") is not None:
        names.append("lloyd")
    return names + ["random", "idle"]


def default_policy() -> str:
    """``learned`` with the bundled actor if it exists, else ``lloyd``, else ``random``."""
    return available_policies()[0]


def resolve(path_or_name: str | os.PathLike[str] | Scenario | None) -> Scenario:
    """A scenario from a path, a shipped scenario's name, or a Scenario."""
    if isinstance(path_or_name, Scenario):
        return path_or_name
    from .commands import resolve_scenario

    return load_scenario(resolve_scenario(None if path_or_name is None else str(path_or_name)))


def build_policy(name: str, env: CoverageEnv, actor: str | None = None, seed: int | None = None) -> Any:
    """``agents.policies.make_policy`` with missing pieces reported as a UserError."""
    from agents.policies import make_policy

    try:
        return make_policy(name, env, actor, seed=seed)
    except ImportError as exc:
        raise UserError(f"--policy: {name!r} is not available in this checkout ({exc})") from None
    except FileNotFoundError as exc:
        raise UserError(f"--actor: {exc}") from None


class Sandbox:
    """One scenario, one policy, one env: step it, break it, watch it."""

    def __init__(
        self,
        scenario: Scenario,
        policy: str = "lloyd",
        actor: str | None = None,
        seed: int = 0,
        reward_path: str = "exact",
    ) -> None:
        self.scenario = scenario
        self.actor = actor
        self.seed = int(seed)
        self.env = CoverageEnv(scenario.with_changes(max_steps=max(scenario.max_steps, ENDLESS)), reward_path=reward_path)
        self.obs, _ = self.env.reset(seed=self.seed)
        self.policy_name = policy
        self.policy = build_policy(policy, self.env, actor, seed=self.seed)
        self.policy.reset(self.env, seed=self.seed)
        self.history: list[dict[str, float]] = [self.env.metrics()]
        self.kills: list[tuple[int, tuple[str, ...]]] = []
        self._renderers: dict[tuple[int, int], Any] = {}

    @classmethod
    def from_scenario(
        cls,
        path_or_name: str | os.PathLike[str] | Scenario | None,
        policy: str = "lloyd",
        actor: str | None = None,
        seed: int = 0,
        reward_path: str = "exact",
    ) -> "Sandbox":
        """Load a scenario file or shipped name (``"failure-drill"``) and start an episode."""
        return cls(resolve(path_or_name), policy=policy, actor=actor, seed=seed, reward_path=reward_path)

    # -- running ----------------------------------------------------------------
    @property
    def t(self) -> int:
        """Steps taken since the last reset."""
        return self.env.t

    def step(self) -> dict[str, float]:
        """One policy decision and one env step; returns the new metrics."""
        for ev in self.scenario.events:
            if ev.step == self.env.t:
                names = tuple(n for n in ev.kill if n in self.env.agents)
                if names:
                    self.kills.append((self.env.t, names))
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
        self.kills = []

    def set_policy(self, name: str, actor: str | None = None) -> None:
        """Swap the policy mid-episode."""
        policy = build_policy(name, self.env, actor if actor is not None else self.actor, seed=self.seed)
        policy.reset(self.env, seed=self.seed)
        self.policy, self.policy_name = policy, name

    # -- failure injection and interaction --------------------------------------
    def kill(self, names: str | Iterable[str]) -> list[str]:
        """Fail UAVs now (before the next step); returns the ones that were alive."""
        if isinstance(names, str):
            names = [names]
        names = list(names)
        for n in names:
            if n not in self.env.possible_agents:
                raise KeyError(f"unknown agent {n!r} (agents are {', '.join(self.env.possible_agents)})")
        killed = [n for n in names if n in self.env.agents]
        for n in killed:
            self.env.kill(n)
        if killed:
            self.kills.append((self.env.t, tuple(killed)))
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
            from .render import Renderer

            r = self._renderers[key] = Renderer(self.scenario.bounds, size=key)
        return r

    def state(self) -> dict[str, Any]:
        """``env.state_arrays()``: what the renderer draws."""
        return self.env.state_arrays()

    def draw(self, surface: Any, renderer: Any, positions: np.ndarray | None = None, fps: float | None = None) -> None:
        """Draw the current state onto a pygame Surface."""
        renderer.draw(surface, self.state(), positions=positions, policy=self.policy_name, fps=fps, title=self.scenario.name)

    def frame(self, size: tuple[int, int] = (480, 480)) -> np.ndarray:
        """The current state drawn off-screen, as an ``(H, W, 3)`` uint8 array."""
        from .render import surface_to_array

        r = self.renderer(size)
        self.draw(r.surface, r)
        return surface_to_array(r.surface)

    def plot(self, path: str | os.PathLike[str], kill_steps: Iterable[int] | None = None, title: str | None = None) -> Path:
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
                    f"kill {label}", (s, 2), xytext=(4, 0), textcoords="offset points",
                    color="#d94848", fontsize=8, rotation=90, va="bottom",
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


def atomic_write(path: Path, write: Any) -> None:
    """Call ``write(tmp_path)`` on a temp file next to ``path``, then rename it over ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.stem}-", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
