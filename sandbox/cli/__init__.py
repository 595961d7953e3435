"""The command line: ``python main.py [COMMAND] ...``; one module per command.

Each command module has ``configure(parser)`` and ``run(args) -> int``;
heavy packages (torch, pygame, shapely) load inside ``run``, so ``--help``
is quick. A :class:`~sandbox.core.errors.UserError` or a malformed argument
becomes one line on stderr and exit status 2. Ctrl-C exits with 130 and
SIGTERM with 143, both as exceptions, so every ``atomic_write`` in progress
removes its temporary file and the old target stays as it was.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from types import FrameType

#: command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("sandbox.cli.play", "interactive viewer: drag, kill and add UAVs (default command)"),
    "run": ("sandbox.cli.run", "headless run of a scenario that prints coverage"),
    "check": ("sandbox.cli.check", "validate scenario files and print a summary of each"),
    "gif": ("sandbox.cli.gif", "record a scenario headlessly to a GIF (or MP4)"),
    "train": ("sandbox.cli.train", "train an actor (MADDPG or MAPPO) on one or more scenarios"),
    "eval": ("sandbox.cli.eval", "evaluate a policy over episodes and print coverage figures"),
    "drill": ("sandbox.cli.drill", "failure-injection campaign: seeded trials of faults, recovery per policy"),
    "bench": ("sandbox.cli.bench", "print speed benchmarks (env steps/s, frame rates)"),
    "reproduce": ("sandbox.cli.reproduce", "train and evaluate the paper's experiments 1-3 from scratch"),
    "edit": ("sandbox.cli.edit", "draw and edit a scenario's target with the mouse, save it, Tab to run it"),
}


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C so cleanups run on the way out."""


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors as one line (``error: ...``) and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"error: {message} (see {self.prog} --help)\n")


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated()


@contextmanager
def sigterm_raises() -> Iterator[None]:
    """While inside, SIGTERM raises :class:`Terminated` (main thread only; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def check_common(args: argparse.Namespace) -> None:
    """Checks every command shares: ``--seed`` (where the command has one) in 0..2**32-1."""
    from .args import check_seed

    seed = getattr(args, "seed", None)
    if isinstance(seed, int):
        check_seed(seed)


def build_parser(configure: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The parser of every command; only the commands in ``configure`` (default: all) get their options.

    ``main`` configures just the command it runs, so one command's imports
    (torch for ``train``) never slow another (``check``) down.
    """
    wanted = set(COMMANDS if configure is None else configure)
    parser = OneLineParser(prog="main.py", description="DDMDAC multi-UAV coverage sandbox")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name in wanted:
            importlib.import_module(module).configure(p)
        p.set_defaults(_module=module)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` (default: ``sys.argv[1:]``; empty means ``play``) and run the command."""
    from ..core.errors import UserError

    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        argv = ["play"]
    with sigterm_raises():
        try:
            parser = build_parser(configure=argv[:1])
            args = parser.parse_args(argv)
            if args.command is None:
                parser.print_help()
                return 2
            check_common(args)
            return int(importlib.import_module(args._module).run(args) or 0)
        except UserError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except Terminated:
            print("terminated", file=sys.stderr)
            return 143
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            return 130
