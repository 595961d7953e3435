"""``gif``: record a scenario headlessly to a looping GIF (or an MP4).

``python main.py gif SCENARIO --out FILE.gif [--steps N] [--policy P]
[--actor PATH] [--kill STEP:NAME,NAME]... [--seed S] [--fps F] [--size WxH]
[--plot FILE.png]``

The GIF holds one frame for the initial state and one after every step
(``--steps N`` gives N + 1 frames). ``--kill 60:uav_1,uav_4`` fails those
UAVs when 60 steps have been taken, just like a scenario ``[[events]]``
entry with ``step = 60``. Only ``pygame.display`` and ``pygame.font`` are
ever initialised, with SDL's dummy drivers; the output is written to a
temporary file next to the target and renamed into place.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import tempfile
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from .errors import UserError

DEFAULT_SIZE = (480, 480)
DEFAULT_FPS = 10.0


# -- argument parsing ----------------------------------------------------------------
def parse_size(text: str, arg: str = "--size") -> tuple[int, int]:
    """``"480x360"`` -> ``(480, 360)``; anything else is a UserError naming ``arg``."""
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text or "")
    if not m:
        raise UserError(f"{arg}: expected WIDTHxHEIGHT such as 480x480, got {text!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if not (64 <= w <= 4096 and 64 <= h <= 4096):
        raise UserError(f"{arg}: width and height must be 64..4096 pixels, got {w}x{h}")
    return w, h


def parse_kill(spec: str, agents: Sequence[str], arg: str = "--kill") -> tuple[int, tuple[str, ...]]:
    """``"60:uav_1,uav_4"`` -> ``(60, ("uav_1", "uav_4"))``, names checked against ``agents``."""
    step_s, sep, names_s = (spec or "").partition(":")
    if not sep or not step_s.strip().isdigit():
        raise UserError(f"{arg}: expected STEP:NAME[,NAME...] such as 60:uav_1,uav_4, got {spec!r}")
    names = tuple(n.strip() for n in names_s.split(",") if n.strip())
    if not names:
        raise UserError(f"{arg}: {spec!r} names no UAV (expected STEP:NAME[,NAME...])")
    for n in names:
        if n not in agents:
            raise UserError(f"{arg}: unknown agent {n!r} in {spec!r} (agents are {agents[0]} .. {agents[-1]})")
    return int(step_s), names


def check_writable(path: str | os.PathLike[str], arg: str) -> Path:
    """The output path, if its folder exists and is writable; else a UserError naming ``arg``."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise UserError(f"{arg}: {str(p)!r} is a folder, not a file name")
    if not folder.is_dir():
        raise UserError(f"{arg}: cannot write {str(p)!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UserError(f"{arg}: cannot write {str(p)!r}: permission denied")
    return p


def _check_format(path: Path) -> None:
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return
    if suffix == ".mp4":
        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise UserError("--out: writing .mp4 needs imageio's ffmpeg plugin (pip install imageio-ffmpeg); use a .gif name")
        return
    raise UserError(f"--out: unsupported file type {suffix or '(none)'!r}; use .gif (or .mp4 with imageio-ffmpeg)")


# -- recording and writing ---------------------------------------------------------------
def record(
    sandbox: "object",
    steps: int,
    kills: Sequence[tuple[int, Sequence[str]]] = (),
    size: tuple[int, int] = DEFAULT_SIZE,
    progress: bool = True,
) -> list[np.ndarray]:
    """Run ``steps`` steps of a :class:`~sandbox.lesson.Sandbox`, one frame per state."""
    from tqdm import tqdm

    from .lesson import Sandbox

    assert isinstance(sandbox, Sandbox)
    plan: dict[int, list[str]] = {}
    for step, names in kills:
        plan.setdefault(int(step), []).extend(names)
    frames = [sandbox.frame(size)]
    bar = tqdm(total=steps, desc="recording", unit="step", disable=not progress, leave=False)
    try:
        for _ in range(steps):
            if sandbox.t in plan:
                sandbox.kill(plan[sandbox.t])
            sandbox.step()
            frames.append(sandbox.frame(size))
            bar.update(1)
    finally:
        bar.close()
    return frames


def write_frames(path: str | os.PathLike[str], frames: Sequence[np.ndarray], fps: float = DEFAULT_FPS) -> Path:
    """Write frames as a looping GIF (or MP4 by suffix), atomically."""
    import imageio.v3 as iio

    from .lesson import atomic_write

    path = Path(path)
    _check_format(path)
    stack = np.stack(frames)
    if path.suffix.lower() == ".mp4":
        atomic_write(path, lambda tmp: iio.imwrite(tmp, stack, fps=fps, extension=".mp4", plugin="FFMPEG"))
    else:
        duration = int(round(1000.0 / fps))
        atomic_write(path, lambda tmp: iio.imwrite(tmp, stack, duration=duration, loop=0, extension=".gif"))
    return path


# -- the command ---------------------------------------------------------------------------
def configure_gif(p: argparse.ArgumentParser) -> None:
    from .lesson import default_policy

    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    p.add_argument("--out", default=None, metavar="FILE", help="output .gif (or .mp4); default SCENARIO.gif")
    p.add_argument("--steps", type=int, default=None, help="steps to record (default: the scenario's max_steps)")
    p.add_argument("--policy", default=None, help=f"learned, lloyd, random or idle (default: {default_policy()})")
    p.add_argument("--actor", default=None, metavar="PATH", help="checkpoint for --policy learned")
    p.add_argument(
        "--kill", action="append", default=[], metavar="STEP:NAME,NAME",
        help="fail these UAVs after STEP steps (repeatable), e.g. 60:uav_1,uav_4",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=DEFAULT_FPS, help="frames per second of the GIF (default 10)")
    p.add_argument("--size", default="480x480", metavar="WxH", help="frame size in pixels (default 480x480)")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="also plot coverage over time with the failures marked")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run_gif(args: argparse.Namespace) -> int:
    from .render import headless

    headless()
    from .lesson import Sandbox, default_policy, resolve

    scenario = resolve(args.scenario)
    size = parse_size(args.size)
    kills = [parse_kill(k, scenario.agent_names) for k in args.kill]
    if not 0 < args.fps <= 100:
        raise UserError(f"--fps: must be in (0, 100], got {args.fps:g}")
    steps = scenario.max_steps if args.steps is None else args.steps
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    stem = Path(args.scenario).stem if args.scenario else "default"
    out = check_writable(args.out or f"{stem}.gif", "--out")
    _check_format(out)
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None and plot.suffix.lower() != ".png":
        raise UserError(f"--plot: expected a .png file name, got {str(plot)!r}")
    policy = args.policy or default_policy()
    sb = Sandbox(scenario, policy=policy, actor=args.actor, seed=args.seed)
    t0 = time.perf_counter()
    frames = record(sb, steps, kills, size, progress=not getattr(args, "quiet", False))
    write_frames(out, frames, args.fps)
    took = time.perf_counter() - t0
    m = sb.metrics()
    print(
        f"wrote {out}: {len(frames)} frames {size[0]}x{size[1]} at {args.fps:g} fps in {took:.1f} s "
        f"({scenario.name} | {sb.policy_name} | seed {args.seed}); final connected coverage "
        f"{100 * m['connected_coverage']:.1f}%, {m['components']} component(s), {m['alive']} alive"
    )
    if plot is not None:
        sb.plot(plot)
        print(f"wrote {plot}")
    return 0


# -- benchmarks ------------------------------------------------------------------------------
def frame_benchmarks(seconds: float = 1.5) -> list[tuple[str, float, str]]:
    """(label, value, unit) rows for ``main.py bench``.

    Frame rates are measured off-screen (800x800) with the app's own loop:
    policy, physics, coverage, graph and a full redraw. "1 step/frame" runs
    one env step every frame (the app at its most expensive); "real time"
    is the app at 1x speed (10 steps/s, interpolated redraws in between),
    i.e. what a user sees with the frame cap lifted. The export time covers
    150 frames at 480x480 from a fresh Sandbox to the GIF on disk.
    """
    from .render import headless

    headless()
    from .app import App
    from .lesson import Sandbox, default_policy, resolve

    rows: list[tuple[str, float, str]] = []
    policy = default_policy()
    base = resolve(None)

    def fps(n: int, pol: str, per_frame: int | None) -> float:
        scenario = base if n == base.count else base.with_changes(count=n, spawn="random", name=f"{n} UAVs")
        app = App(scenario, policy=pol, seed=0, size=(800, 800), window=False, realtime=per_frame is None,
                  fps=0, steps_per_frame=per_frame)
        app.run(frames=5)  # warm-up: caches, first policy call
        frames, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            frames += app.run(frames=5)
        rate = frames / (time.perf_counter() - t0)
        app.close()
        return rate

    for n in (8, 100):
        rows.append((f"N={n} {policy}, 1 step/frame", fps(n, policy, 1), "fps"))
    for n in (8, 100):
        rows.append((f"N={n} {policy}, real time 1x", fps(n, policy, None), "fps"))
    if policy != "random":
        rows.append(("N=100 random, 1 step/frame", fps(100, "random", 1), "fps"))
    t0 = time.perf_counter()
    sb = Sandbox(base, policy=policy, seed=0)
    frames_out = record(sb, 149, size=(480, 480), progress=False)
    with tempfile.TemporaryDirectory() as tmp:
        write_frames(Path(tmp) / "bench.gif", frames_out, DEFAULT_FPS)
    rows.append((f"export 150 frames 480x480 GIF, N=8 {policy}", time.perf_counter() - t0, "s"))
    return rows
