"""``eval``: run a policy over seeded episodes and print the paper's figures (``agents.evaluate``)."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    from agents.evaluate import configure_eval

    configure_eval(p)


def run(args: argparse.Namespace) -> int:
    from agents.evaluate import run_eval

    return run_eval(args)
