"""Frame rates of the studio with its panels open, and the timeline's seek time (``bench --json`` figures).

``fps_n8_studio`` / ``fps_n100_studio``: the app's own loop off-screen at
800x800 with the live plot, the legend and the inspector open (one UAV
selected), at 1x speed with no frame cap (10 steps/s, interpolated redraws
in between: what a class sees, as ``bench``'s "real time 1x" rows).
``fps_n8_studio_step`` / ``fps_n100_studio_step``: the same with one env step
every frame (the app at its most expensive: policy, physics, coverage,
graph, the inspector's per-step figures and a full redraw). ``seek_1000_ms``: an 8-UAV run of 1000 recorded steps, ``seek(0)``
then ``seek(1000)``, in milliseconds. The caller passes the policy builder,
so this module needs nothing from ``agents``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def studio_fps(
    scenario: Any,
    policy: Callable[[Any], Any],
    seconds: float = 1.5,
    per_frame: int | None = None,
    size: int = 800,
    panels: bool = True,
) -> float:
    """Frames per second of the app (``per_frame`` steps per frame, or 1x real time when None), with the
    plot, legend and inspector open unless ``panels=False``."""
    from ..session import Session
    from .app import App

    session = Session(scenario, policy=policy, seed=0)
    app = App(session, size=(size, size), window=False, realtime=per_frame is None, fps=0, steps_per_frame=per_frame)
    if panels:
        app.show_plot = app.show_legend = True
        app.selected = session.env.agents[0]
    app.run(frames=5)  # warm-up: caches, the first policy call, the panels' layout
    if panels:
        assert app.side_panels() == ["inspector", "plot", "legend"]
    frames, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        frames += app.run(frames=5)
    rate = frames / (time.perf_counter() - t0)
    app.close()
    return rate


def seek_ms(scenario: Any, policy: Callable[[Any], Any], steps: int = 1000) -> float:
    """Milliseconds for ``seek(0)`` then ``seek(steps)`` on a run of ``steps`` recorded steps."""
    from ..session import Session

    long = scenario.with_changes(max_steps=max(scenario.max_steps, steps + 1))
    session = Session(long, policy=policy, seed=0)
    session.run(steps)
    t0 = time.perf_counter()
    session.seek(0)
    session.seek(steps)
    return (time.perf_counter() - t0) * 1000.0


def studio_benchmarks(base: Any, policy: Callable[[Any], Any], seconds: float = 1.5) -> dict[str, float]:
    """The figures above on ``base`` (8 UAVs) and on ``base`` with 100 UAVs in the same world (as ``bench``'s
    frame rows): ``fps_n8_studio``, ``fps_n100_studio``, ``fps_n8_studio_step``, ``fps_n100_studio_step``,
    ``seek_1000_ms``."""
    n100 = base.with_changes(count=100, spawn="random", name="100 UAVs", events=())
    out = {}
    for n, scenario in ((8, base), (100, n100)):
        out[f"fps_n{n}_studio"] = studio_fps(scenario, policy, seconds)
        out[f"fps_n{n}_studio_step"] = studio_fps(scenario, policy, seconds, per_frame=1)
    out["seek_1000_ms"] = seek_ms(base, policy)
    return out
