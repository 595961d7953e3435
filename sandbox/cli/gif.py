"""``gif``: record a scenario headlessly to a looping GIF (or an MP4).

``python main.py gif SCENARIO --out FILE.gif [--steps N] [--policy P]
[--actor PATH] [--kill STEP:NAME,NAME]... [--fault SPEC]... [--seed S] [--fps F]
[--size WxH] [--plot FILE.png]``, and three other sources of frames:

* ``--load RUN.json``: re-render a saved run (``Session.save``, Ctrl+S in
  the app) exactly, step by step;
* ``--compare P1,P2``: the same scenario, seed and faults flown by each
  policy, side by side, each panel labelled;
* ``--actor A.pt --actor B.pt --grid``: the same for several actors (say,
  snapshots of one training run), labelled with their episode count.

The GIF holds one frame for the initial state and one after every step
(``--steps N`` gives N + 1 frames). ``--kill 60:uav_1,uav_4`` adds an event
to the scenario's queue: those UAVs fail once 60 steps have been taken,
exactly like an ``[[events]]`` entry with ``step = 60``; ``--fault`` adds any
other event or fault process (docs/failure-injection.md).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_fault_args, check_writable, parse_size, policy_factory, with_faults, with_kills

#: ``--fps`` range: GIF frame times are whole centiseconds (100 fps at most), and slower
#: than one frame in 10 s is a slide show, not a recording.
MIN_FPS, MAX_FPS = 0.1, 100.0


def configure(p: argparse.ArgumentParser) -> None:
    from ..viewer.media import DEFAULT_FPS, MAX_PIXELS

    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    p.add_argument("--out", default=None, metavar="FILE", help="output .gif (or .mp4); default SCENARIO.gif")
    p.add_argument(
        "--steps",
        type=int,
        default=None,
        help=f"steps to record (default: the scenario's max_steps; frames x width x height at most "
        f"{MAX_PIXELS / 1e6:.0f} M pixels)",
    )
    from agents.policies import POLICIES

    p.add_argument("--policy", default=None, help=f"{', '.join(POLICIES)} (default: learned-links)")
    p.add_argument(
        "--actor", action="append", default=[], metavar="PATH",
        help="checkpoint for --policy learned; repeat it with --grid to put several side by side",
    )  # fmt: skip
    add_fault_args(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--load", default=None, metavar="RUN.json", help="re-render a saved run (no SCENARIO then)")
    p.add_argument("--compare", default=None, metavar="P1,P2", help="these policies side by side, same seed")
    p.add_argument("--grid", action="store_true", help="each --actor in its own panel, side by side")
    p.add_argument(
        "--fps", type=float, default=DEFAULT_FPS, help=f"frames per second, {MIN_FPS:g}..{MAX_FPS:g} (default 10)"
    )
    p.add_argument("--size", default="480x480", metavar="WxH", help="frame size in pixels (default 480x480)")
    p.add_argument(
        "--plot", default=None, metavar="FILE.png", help="also plot coverage over time with the failures marked"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from ..viewer.render import headless

    headless()
    from ..viewer.media import check_budget, check_format, iter_frames, panel_frames, replay_frames

    size = parse_size(args.size)
    if not MIN_FPS <= args.fps <= MAX_FPS:
        raise UserError(f"--fps: must be in {MIN_FPS:g}..{MAX_FPS:g} frames per second, got {args.fps:g}")
    stem = Path(args.load or args.scenario or "default").stem
    out = check_writable(args.out or f"{stem}.gif", "--out")
    check_format(out)
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None and plot.suffix.lower() != ".png":
        raise UserError(f"--plot: expected a .png file name, got {str(plot)!r}")
    sessions, labels = _sessions(args)
    sb = sessions[0]
    scenario = sb.scenario
    if args.load:
        steps = sb.length if args.steps is None else args.steps
        if not 1 <= steps <= sb.length:
            raise UserError(f"--steps: the saved run has {sb.length} steps; give 1..{sb.length}, got {steps}")
    else:
        steps = scenario.max_steps if args.steps is None else args.steps
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    check_budget(steps + 1, (size[0] * len(sessions), size[1]))  # --size is each panel's
    t0 = time.perf_counter()
    if args.load:
        frames = replay_frames(sb, steps, size, progress=not args.quiet)
    elif len(sessions) > 1:
        frames = panel_frames(sessions, labels, steps, size, progress=not args.quiet)
    else:
        frames = iter_frames(sb, steps, size, progress=not args.quiet)
    written = write_media(out, frames, args.fps)
    took = time.perf_counter() - t0
    m = sb.metrics()
    print(
        f"wrote {out}: {written} frames {size[0] * len(sessions)}x{size[1]} at {args.fps:g} fps in {took:.1f} s "
        f"({scenario.name} | {', '.join(labels)} | seed {sb.seed}); final connected coverage "
        f"{100 * m['connected_coverage']:.1f}%, {m['components']} component(s), {m['alive']} alive"
    )
    if plot is not None:
        try:
            _plot(plot, sessions, labels)
        except OSError as exc:
            raise UserError(f"--plot: cannot write {str(plot)!r}: {exc.strerror or exc}") from None
        print(f"wrote {plot}")
    return 0


def _sessions(args: argparse.Namespace) -> tuple[list[Any], list[str]]:
    """The session(s) to record and their panel labels, from --load, --compare, --grid or the plain options."""
    from agents.policies import ACTOR_POLICIES, actor_for, check_actor

    from ..session import Session

    if sum(map(bool, (args.load, args.compare, args.grid))) > 1:
        raise UserError("--load, --compare and --grid: give one of them")
    if len(args.actor) > 1 and not args.grid:
        raise UserError("--actor: give it once, or several times with --grid")
    if args.load:
        if args.scenario or args.kill or args.fault:
            raise UserError("--load: the saved run has its scenario and faults; give no SCENARIO, --kill or --fault")
        actor = args.actor[0] if args.actor else None
        sb = Session.load(args.load, policies=lambda name: policy_factory(name, actor_for(name, actor)))
        return [sb], [sb.policy_name]
    scenario = with_kills(with_faults(load(args.scenario), args.fault), args.kill)
    if args.grid:
        if len(args.actor) < 2:
            raise UserError("--grid: give two or more --actor checkpoints")
        if args.policy not in (None, *ACTOR_POLICIES):
            raise UserError(
                f"--grid: the panels fly --actor checkpoints; --policy must be {' or '.join(ACTOR_POLICIES)}"
            )
        makers = [policy_factory(args.policy or "learned", a, seed=args.seed) for a in args.actor]
        sessions = [Session(scenario, policy=m, seed=args.seed) for m in makers]
        return sessions, [_actor_label(sb.policy, a) for sb, a in zip(sessions, args.actor, strict=True)]
    if args.compare:
        names = [n.strip() for n in args.compare.split(",") if n.strip()]
        if not 2 <= len(names) <= 4 or len(set(names)) != len(names):
            raise UserError(f"--compare: name 2 to 4 different policies, got {args.compare!r}")
        actor = args.actor[0] if args.actor else None
        check_actor(names, actor)
        makers = [policy_factory(n, actor_for(n, actor), seed=args.seed) for n in names]
        return [Session(scenario, policy=m, seed=args.seed) for m in makers], names
    make = policy_factory(args.policy, args.actor[0] if args.actor else None, seed=args.seed)
    sb = Session(scenario, policy=make, seed=args.seed)
    return [sb], [sb.policy_name]


def _actor_label(policy: Any, path: str) -> str:
    """``NAME (episode N)`` from a checkpoint's meta, where it says."""
    meta = getattr(policy, "meta", {}) or {}
    episodes = meta.get("episode", meta.get("episodes"))
    stem = Path(path).stem
    return f"{stem} (episode {episodes})" if isinstance(episodes, int) else stem


def _plot(path: Path, sessions: list[Any], labels: list[str]) -> None:
    if len(sessions) == 1:
        sessions[0].plot(path)
        return
    from ..plots import series_plot

    series = {lab: [m["connected_coverage"] for m in sb.history] for lab, sb in zip(labels, sessions, strict=True)}
    marks = [(s, ", ".join(n)) for s, n in sessions[0].kills]
    series_plot(path, series, marks=marks, title=f"{sessions[0].scenario.name} | seed {sessions[0].seed}")


def write_media(
    out: Path,
    frames: Iterable[Any],
    fps: float,
    arg: str = "--out",
) -> int:
    """Stream ``frames`` into ``out``; returns how many were written.

    A write error (a full disk, a folder removed meanwhile) is a UserError
    naming ``arg``; the old file, if any, is left as it was.
    """
    from ..viewer.media import write_frames

    count = 0

    def counted() -> Iterator[Any]:
        nonlocal count
        for frame in frames:
            count += 1
            yield frame

    try:
        write_frames(out, counted(), fps)
    except OSError as exc:
        raise UserError(f"{arg}: cannot write {str(out)!r}: {exc.strerror or exc}") from None
    return count
