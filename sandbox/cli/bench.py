"""``bench``: env steps/s on both reward paths, large swarms, and mpe2 for scale.

Speed is measured here and nowhere in the tests. Every figure comes from the
same loop: random ``Discrete(5)`` actions for every live agent, drawn from a
seeded generator, ``env.step`` until the episode ends, then ``reset``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..core import kernel
from ..core.catalog import load
from ..core.errors import UserError
from ..core.scenario import Scenario

#: Scenario of the 8-agent figures (the paper's exp. 1 with 8 UAVs).
BENCH_SCENARIO = "paper-exp1-n8"
#: Scenario whose swarm density the large-N figures keep.
DENSITY_SCENARIO = "default"


def scaled_scenario(base: Scenario, n: int) -> Scenario:
    """``base`` with ``n`` agents and its world and target scaled by ``sqrt(n / count)``.

    Radii and ranges stay put, so agents per unit area (and target area per
    agent) stay those of ``base``: only the swarm size changes.
    """
    k = math.sqrt(n / base.count)
    return base.with_changes(
        name=f"{base.name} scaled to {n} UAVs",
        count=n,
        bounds=tuple(b * k for b in base.bounds),
        target=tuple((x * k, y * k) for x, y in base.target),
        holes=tuple(tuple((x * k, y * k) for x, y in h) for h in base.holes),
        spawn="random",
        events=(),
    )


def time_loop(env: Any, steps: int, seed: int = 0, warmup: int = 5) -> tuple[float, float]:
    """Wall-clock and CPU seconds per ``env.step`` for ``steps`` random-action steps.

    CPU time (this process only) is printed too because the figure that
    matters on a shared machine is the work done, not the time waited.
    """
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)

    def one() -> None:
        if not env.agents:
            env.reset()
        agents = env.agents
        env.step(dict(zip(agents, rng.integers(5, size=len(agents)).tolist())))

    for _ in range(warmup):
        one()
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(steps):
        one()
    return (time.perf_counter() - t0) / steps, (time.process_time() - c0) / steps


def coverage_env(scenario: Scenario, path: str, backend: str = "auto") -> Any:
    from ..core.env import CoverageEnv

    return CoverageEnv(scenario, reward_path=path, backend=backend)


def mpe2_env(n: int) -> Any | None:
    """``mpe2.simple_spread_v3.parallel_env(N=n)``, or None when mpe2 is not installed."""
    try:
        from mpe2 import simple_spread_v3
    except Exception:  # ImportError, or a broken optional install
        return None
    return simple_spread_v3.parallel_env(N=n, max_cycles=150)


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="short run (a few seconds), rougher figures")
    p.add_argument("--steps", type=int, default=None, help="env steps per 8-agent figure (default 4000, quick 400)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object instead of the table")


#: Floors the figures are held to (README): fast and exact path vs mpe2, N=1000 step time.
FAST_VS_MPE2 = 10.0
EXACT_VS_MPE2 = 4.0
N1000_MS = 20.0


def run(args: argparse.Namespace) -> int:
    steps = args.steps or (400 if args.quick else 4000)
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    say = (lambda *a, **k: None) if args.json else print
    say(
        f"bench: Python {platform.python_version()}, {os.cpu_count()} CPUs, "
        f"{'quick' if args.quick else 'full'} run, random Discrete(5) actions, seed {args.seed}"
    )
    s8 = load(BENCH_SCENARIO)

    def report(label: str, make: Callable[[], Any], n_steps: int) -> tuple[float, float]:
        wall, cpu = time_loop(make(), n_steps, seed=args.seed)
        say(
            f"  {label:<44s} {1.0 / wall:7.0f} steps/s {1e3 * wall:8.3f} ms/step"
            f"   (CPU time: {1.0 / cpu:7.0f} steps/s {1e3 * cpu:8.3f} ms/step)"
        )
        return wall, cpu

    say(f"backend 'auto': {kernel.status()}")
    say(f"{s8.name} ({s8.count} UAVs), {steps} steps each:")
    fast = report("ddmdac fast path (raster, training)", lambda: coverage_env(s8, "fast"), steps)
    fast_np = None
    if kernel.available():
        fast_np = report("ddmdac fast path, numpy backend", lambda: coverage_env(s8, "fast", "numpy"), steps)
    exact = report("ddmdac exact path (shapely, eval/gif/play)", lambda: coverage_env(s8, "exact"), steps)
    mpe = mpe2_env(s8.count)
    mpe_sec = report(f"mpe2 simple_spread_v3 parallel_env N={s8.count}", lambda: mpe, steps) if mpe else None
    if mpe is None:
        say("  mpe2 not installed: no comparison (make bench installs requirements-bench.txt)")

    base = load(DENSITY_SCENARIO)
    density = base.count / ((base.bounds[2] - base.bounds[0]) * (base.bounds[3] - base.bounds[1]))
    say(
        f"large swarms: '{DENSITY_SCENARIO}' scaled (world and target x sqrt(N/{base.count})) so the density "
        f"stays {density:g} UAVs per unit^2; r, comm range, body radius unchanged:"
    )
    large: dict[int, tuple[float, float]] = {}
    for n, n_steps in ((100, 60 if args.quick else 300), (1000, 10 if args.quick else 40)):
        sn = scaled_scenario(base, n)
        w = sn.bounds[2] - sn.bounds[0]
        large[n] = report(f"N={n} fast path (world {w:.2f} x {w:.2f})", lambda sn=sn: coverage_env(sn, "fast"), n_steps)
        if n == 100:
            report(f"N={n} exact path", lambda sn=sn: coverage_env(sn, "exact"), max(10, n_steps // 3))
        if n == 1000 and fast_np is not None:
            report(f"N={n} fast path, numpy backend", lambda sn=sn: coverage_env(sn, "fast", "numpy"), n_steps)

    if mpe_sec is not None:
        for kind, k in (("wall", 0), ("CPU", 1)):
            say(
                f"ratios vs mpe2 ({kind} time): fast {mpe_sec[k] / fast[k]:.1f}x (floor {FAST_VS_MPE2:g}x), "
                f"exact {mpe_sec[k] / exact[k]:.1f}x (floor {EXACT_VS_MPE2:g}x)"
                + (f"; fast on the numpy backend {mpe_sec[k] / fast_np[k]:.1f}x" if fast_np else "")
            )
    if fast_np is not None:
        say(f"C kernel vs numpy backend, fast path N={s8.count}: {fast_np[1] / fast[1]:.2f}x (CPU time)")
    n1000 = large[1000]
    say(f"N=1000 step time {1e3 * n1000[0]:.2f} ms wall, {1e3 * n1000[1]:.2f} ms CPU (floor < {N1000_MS:g} ms)")

    say("frame benchmarks (the app's own loop, off-screen):")
    frames = frame_benchmarks()
    for label, value, unit in frames:
        say(f"  {label:<44s} {value:9.1f} {unit}")
    if args.json:
        by_label = {label: value for label, value, _ in frames}
        fps = {
            n: next(v for k, v in by_label.items() if k.startswith(f"N={n} ") and k.endswith("1 step/frame"))
            for n in (8, 100)
        }
        print(
            json.dumps(
                {
                    "fast_steps_per_s": 1.0 / fast[0],
                    "exact_steps_per_s": 1.0 / exact[0],
                    "mpe2_steps_per_s": 1.0 / mpe_sec[0] if mpe_sec else None,
                    "step_ms_n1000": 1e3 * n1000[0],
                    # the same figures in CPU time (this process only), the fairer ones on a shared machine
                    "fast_cpu_steps_per_s": 1.0 / fast[1],
                    "exact_cpu_steps_per_s": 1.0 / exact[1],
                    "mpe2_cpu_steps_per_s": 1.0 / mpe_sec[1] if mpe_sec else None,
                    "step_ms_n1000_cpu": 1e3 * n1000[1],
                    "fps_n8": fps[8],
                    "fps_n100": fps[100],
                    "gif_150_frames_s": next(v for k, v in by_label.items() if k.startswith("export 150 frames")),
                    "fps_n8_studio": by_label["N=8 studio (plot, legend, inspector), real time 1x"],
                    "fps_n100_studio": by_label["N=100 studio (plot, legend, inspector), real time 1x"],
                    "seek_1000_ms": by_label["seek 1000 -> 0 -> 1000 steps, N=8"],
                    "check_20000_vertices_s": by_label["check a 20,000-vertex target"],
                }
            )
        )
    return 0


def frame_benchmarks(seconds: float = 1.5) -> list[tuple[str, float, str]]:
    """(label, value, unit) rows: app frame rates and the export time of a GIF.

    Frame rates are measured off-screen (800x800) with the app's own loop:
    policy, physics, coverage, graph and a full redraw. "1 step/frame" runs
    one env step every frame (the app at its most expensive); "real time"
    is the app at 1x speed (10 steps/s, interpolated redraws in between),
    i.e. what a user sees with the frame cap lifted. The export time covers
    150 frames at 480x480 from a fresh Session to the GIF on disk.
    """
    from ..viewer.render import headless

    headless()
    from agents.policies import default_policy

    from ..session import Session
    from ..viewer.media import DEFAULT_FPS, record, write_frames
    from ..viewer.studio_bench import studio_benchmarks, studio_fps
    from .args import policy_factory

    rows: list[tuple[str, float, str]] = []
    policy = default_policy()
    base = load(None)

    def fps(n: int, pol: str, per_frame: int | None) -> float:
        scenario = base if n == base.count else base.with_changes(count=n, spawn="random", name=f"{n} UAVs")
        return studio_fps(scenario, policy_factory(pol, seed=0), seconds, per_frame, panels=False)

    for n in (8, 100):
        rows.append((f"N={n} {policy}, 1 step/frame", fps(n, policy, 1), "fps"))
    for n in (8, 100):
        rows.append((f"N={n} {policy}, real time 1x", fps(n, policy, None), "fps"))
    if policy != "random":
        rows.append(("N=100 random, 1 step/frame", fps(100, "random", 1), "fps"))
    t0 = time.perf_counter()
    sb = Session(base, policy=policy_factory(policy, seed=0), seed=0)
    frames_out = record(sb, 149, size=(480, 480), progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        write_frames(Path(tmp) / "bench.gif", frames_out, DEFAULT_FPS)
    rows.append((f"export 150 frames 480x480 GIF, N=8 {policy}", time.perf_counter() - t0, "s"))

    studio = studio_benchmarks(base, policy_factory(policy, seed=0), seconds)
    for n in (8, 100):
        rows.append((f"N={n} studio (plot, legend, inspector), real time 1x", studio[f"fps_n{n}_studio"], "fps"))
        rows.append((f"N={n} studio (plot, legend, inspector), 1 step/frame", studio[f"fps_n{n}_studio_step"], "fps"))
    rows.append(("seek 1000 -> 0 -> 1000 steps, N=8", studio["seek_1000_ms"], "ms"))
    rows.append(("check a 20,000-vertex target", check_seconds(), "s"))
    return rows


def check_seconds(vertices: int = 20_000) -> float:
    """Seconds to read and validate a scenario whose target has ``vertices`` vertices (a star)."""
    import math as m

    from ..core.scenario import parse_scenario

    k = m.tau / vertices
    ring = ", ".join(f"[{0.5 * (1 + 0.3 * (i % 2)) * m.cos(i * k):.6f}, {0.5 * (1 + 0.3 * (i % 2)) * m.sin(i * k):.6f}]"
                     for i in range(vertices))  # fmt: skip
    text = (
        f'name = "star"\n[world]\nbounds = [-1, -1, 1, 1]\n[agents]\ncount = 8\ncoverage_radius = 0.1\n'
        f"comm_range = 0.5\n[target]\npolygon = [{ring}]\n"
    )
    t0 = time.perf_counter()
    parse_scenario(text, "star.toml")
    return time.perf_counter() - t0
