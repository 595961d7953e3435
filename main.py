"""DDMDAC sandbox command line: ``python main.py [COMMAND] ...``.

With no command it plays the default scenario with the bundled actor.
Each command lives in its own module exposing ``configure(parser)`` and
``run(args) -> int``; heavy imports (torch, pygame) happen inside ``run``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("sandbox.app", "interactive viewer: drag, kill and add UAVs (default command)"),
    "run": ("sandbox.commands", "headless run of a scenario that prints coverage"),
    "check": ("sandbox.commands", "validate scenario files and print a summary of each"),
    "gif": ("sandbox.export", "record a scenario headlessly to a GIF (or MP4)"),
    "train": ("agents.train", "train a MADDPG actor on one or more scenarios"),
    "eval": ("agents.evaluate", "evaluate a policy over episodes and print coverage figures"),
    "bench": ("sandbox.bench", "print speed benchmarks (env steps/s, frame rates)"),
}

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="main.py", description="DDMDAC multi-UAV coverage sandbox")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        if importlib.util.find_spec(module) is None:
            continue
        p = sub.add_parser(name, help=help_text, description=help_text)
        mod = importlib.import_module(module)
        getattr(mod, f"configure_{name}")(p)
        p.set_defaults(_module=module)
    return parser

def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["play"] if importlib.util.find_spec("sandbox.app") else ["run"]
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    mod = importlib.import_module(args._module)
    from sandbox.errors import UserError

    try:
        return int(getattr(mod, f"run_{args.command}")(args) or 0)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130

if __name__ == "__main__":
    sys.exit(main())
