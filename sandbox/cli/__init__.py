"""The command line: ``python main.py [COMMAND] ...``; one module per command.

Each command module has ``configure(parser)`` and ``run(args) -> int``;
heavy packages (torch, pygame, shapely) load inside ``run``, so ``--help``
is quick. A :class:`~sandbox.core.errors.UserError` becomes one line on
stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("sandbox.cli.play", "interactive viewer: drag, kill and add UAVs (default command)"),
    "run": ("sandbox.cli.run", "headless run of a scenario that prints coverage"),
    "check": ("sandbox.cli.check", "validate scenario files and print a summary of each"),
    "gif": ("sandbox.cli.gif", "record a scenario headlessly to a GIF (or MP4)"),
    "train": ("sandbox.cli.train", "train a MADDPG actor on one or more scenarios"),
    "eval": ("sandbox.cli.eval", "evaluate a policy over episodes and print coverage figures"),
    "bench": ("sandbox.cli.bench", "print speed benchmarks (env steps/s, frame rates)"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="main.py", description="DDMDAC multi-UAV coverage sandbox")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).configure(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default: ``sys.argv[1:]``; empty means ``play``) and run the command."""
    from ..core.errors import UserError

    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["play"]
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(importlib.import_module(args._module).run(args) or 0)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
