"""``gif``: record a scenario headlessly to a looping GIF (or an MP4).

``python main.py gif SCENARIO --out FILE.gif [--steps N] [--policy P]
[--actor PATH] [--kill STEP:NAME,NAME]... [--seed S] [--fps F] [--size WxH]
[--plot FILE.png]``

The GIF holds one frame for the initial state and one after every step
(``--steps N`` gives N + 1 frames). ``--kill 60:uav_1,uav_4`` adds an event
to the scenario's queue: those UAVs fail once 60 steps have been taken,
exactly like an ``[[events]]`` entry with ``step = 60``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_policy_args, check_writable, parse_size, policy_factory, with_kills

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
    add_policy_args(p)
    p.add_argument(
        "--kill",
        action="append",
        default=[],
        metavar="STEP:NAME,NAME",
        help="fail these UAVs once STEP steps are taken (repeatable), e.g. 60:uav_1,uav_4",
    )
    p.add_argument("--seed", type=int, default=0)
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
    from ..session import Session
    from ..viewer.media import check_budget, check_format, iter_frames

    scenario = with_kills(load(args.scenario), args.kill)
    size = parse_size(args.size)
    if not MIN_FPS <= args.fps <= MAX_FPS:
        raise UserError(f"--fps: must be in {MIN_FPS:g}..{MAX_FPS:g} frames per second, got {args.fps:g}")
    steps = scenario.max_steps if args.steps is None else args.steps
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    check_budget(steps + 1, size)
    stem = Path(args.scenario).stem if args.scenario else "default"
    out = check_writable(args.out or f"{stem}.gif", "--out")
    check_format(out)
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None and plot.suffix.lower() != ".png":
        raise UserError(f"--plot: expected a .png file name, got {str(plot)!r}")
    sb = Session(scenario, policy=policy_factory(args.policy, args.actor, seed=args.seed), seed=args.seed)
    t0 = time.perf_counter()
    written = write_media(out, iter_frames(sb, steps, size, progress=not args.quiet), args.fps)
    took = time.perf_counter() - t0
    m = sb.metrics()
    print(
        f"wrote {out}: {written} frames {size[0]}x{size[1]} at {args.fps:g} fps in {took:.1f} s "
        f"({scenario.name} | {sb.policy_name} | seed {args.seed}); final connected coverage "
        f"{100 * m['connected_coverage']:.1f}%, {m['components']} component(s), {m['alive']} alive"
    )
    if plot is not None:
        try:
            sb.plot(plot)
        except OSError as exc:
            raise UserError(f"--plot: cannot write {str(plot)!r}: {exc.strerror or exc}") from None
        print(f"wrote {plot}")
    return 0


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
