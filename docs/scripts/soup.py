"""Average actor checkpoints of one run weight by weight (a "soup"), as docs/training.md's soup candidates are.

python docs/scripts/soup.py OUT.pt NOTE A.pt B.pt ...

Every input must be an actor of the same layout, widths and action set; OUT.pt is an actor file whose
``meta`` is the first input's with ``average`` naming the inputs and NOTE, and its ``figures`` dropped
(they were measured on the first input, not on the average). Written atomically.
"""

from __future__ import annotations

import sys

import torch

from agents.checkpoint import actor_checkpoint, load_actor, save
from sandbox.core.errors import UserError


def soup(out: str, note: str, paths: list[str]) -> None:
    actors = [load_actor(p) for p in paths]
    first, meta = actors[0]
    for p, (a, _) in zip(paths, actors):
        if (a.hidden, a.actions, a.mode, a.obs_size) != (first.hidden, first.actions, first.mode, first.obs_size):
            raise UserError(f"{p}: hidden/action_mode: not the network of {paths[0]}")
    states = [a.state_dict() for a, _ in actors]
    first.load_state_dict({k: torch.stack([s[k] for s in states]).mean(0) for k in states[0]})
    meta = {k: v for k, v in meta.items() if k != "figures"} | {"average": {"of": list(paths), "note": note}}
    save(actor_checkpoint(first, meta), out)


def main(argv: list[str]) -> int:
    if len(argv) < 4:
        print(__doc__.splitlines()[2], file=sys.stderr)
        return 2
    try:
        soup(argv[0], argv[1], argv[2:])
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {argv[0]}: the mean of {len(argv) - 2} actors")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
