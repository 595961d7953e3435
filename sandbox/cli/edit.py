"""``edit``: draw a scenario's target with the mouse and save it as a scenario file (Tab runs it).

``edit SCENARIO --out FILE.toml`` starts from that scenario's target; with
no SCENARIO the field starts empty and the rest (world, swarm, episode)
comes from the default scenario. The output is checked before the window
opens, so a place that cannot be written is one line and exit status 2.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_policy_args, check_writable, parse_size
from .play import display_problem, policy_menu


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario", nargs="?", default=None, help="scenario file or shipped name to start from (default: empty field)"
    )
    # required, but checked in run() so that parsing a bare ``edit`` works like every other command's
    p.add_argument("--out", default=None, metavar="FILE.toml", help="where Ctrl+S saves the edited scenario (required)")
    add_policy_args(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the run Tab starts")
    p.add_argument("--size", default="800x800", metavar="WxH", help="initial window size (default 800x800)")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="where S and G save screenshots and GIFs in run mode")


def run(args: argparse.Namespace) -> int:
    from agents.policies import default_policy

    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if args.out is None:
        raise UserError("--out: give the file Ctrl+S saves the edited scenario to, e.g. --out my-target.toml")
    out = check_writable(args.out, "--out")
    scenario = load(args.scenario)
    size = parse_size(args.size)
    out_dir = Path(args.out_dir)
    if not out_dir.is_dir():
        raise UserError(f"--out-dir: {str(out_dir)!r} is not a folder")
    name = args.policy or default_policy()
    policies = policy_menu(name, args.actor, args.seed)  # checks --policy and --actor now
    problem = display_problem()
    if problem is not None:
        raise UserError(f"edit needs a window and none can be opened ({problem})")
    from ..viewer.editor import Editor

    editor = Editor(
        scenario, out, policies, keep_target=args.scenario is not None, seed=args.seed, size=size, out_dir=out_dir
    )
    try:
        editor.run()
    finally:
        editor.close()
    if editor.saved is not None:
        print(f"saved {out}: {editor.saved.summary()}")
    return 0
