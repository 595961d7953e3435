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
from pathlib import Path

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_policy_args, check_writable, parse_size, policy_factory, with_kills


def configure(p: argparse.ArgumentParser) -> None:
    from ..viewer.media import DEFAULT_FPS

    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    p.add_argument("--out", default=None, metavar="FILE", help="output .gif (or .mp4); default SCENARIO.gif")
    p.add_argument("--steps", type=int, default=None, help="steps to record (default: the scenario's max_steps)")
    add_policy_args(p)
    p.add_argument(
        "--kill",
        action="append",
        default=[],
        metavar="STEP:NAME,NAME",
        help="fail these UAVs once STEP steps are taken (repeatable), e.g. 60:uav_1,uav_4",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=DEFAULT_FPS, help="frames per second of the GIF (default 10)")
    p.add_argument("--size", default="480x480", metavar="WxH", help="frame size in pixels (default 480x480)")
    p.add_argument(
        "--plot", default=None, metavar="FILE.png", help="also plot coverage over time with the failures marked"
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from ..viewer.render import headless

    headless()
    from ..session import Session
    from ..viewer.media import check_format, record, write_frames

    scenario = with_kills(load(args.scenario), args.kill)
    size = parse_size(args.size)
    if not 0 < args.fps <= 100:
        raise UserError(f"--fps: must be in (0, 100], got {args.fps:g}")
    steps = scenario.max_steps if args.steps is None else args.steps
    if steps < 1:
        raise UserError(f"--steps: must be at least 1, got {steps}")
    stem = Path(args.scenario).stem if args.scenario else "default"
    out = check_writable(args.out or f"{stem}.gif", "--out")
    check_format(out)
    plot = check_writable(args.plot, "--plot") if args.plot else None
    if plot is not None and plot.suffix.lower() != ".png":
        raise UserError(f"--plot: expected a .png file name, got {str(plot)!r}")
    sb = Session(scenario, policy=policy_factory(args.policy, args.actor, seed=args.seed), seed=args.seed)
    t0 = time.perf_counter()
    frames = record(sb, steps, size, progress=not args.quiet)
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
