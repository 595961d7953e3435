"""``check``: validate scenario files, one summary line each; exit 2 if any is bad."""

from __future__ import annotations

import argparse

from ..core.catalog import load, resolve_scenario
from ..core.errors import UserError


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario TOML files (or shipped names)")


def run(args: argparse.Namespace) -> int:
    bad = 0
    for f in args.files:
        try:
            s = load(f)
        except UserError as exc:
            print(f"FAIL {exc}")
            bad += 1
        else:
            print(f"ok   {resolve_scenario(f)}: {s.summary()}")
    return 2 if bad else 0
