"""``train``: train an actor on one or more scenarios (``agents.train``)."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    from agents.train import configure_train

    configure_train(p)


def run(args: argparse.Namespace) -> int:
    from agents.train import run_train

    return run_train(args)
