"""Lesson 7: a learned swarm with a sense of direction, and the same actor flown over the square's symmetries.

Thirty-two UAVs of r 0.06 on a chain of three rings (held-out set 25's
chain, comm range 0.4), a target that is the same after a half turn.
Left: the default actor flown `learned-compact-small`; it spreads over
the rings by step 30 and then slides west, the east ring emptying, so
the coverage that counts falls as the episode goes on. Right: the same
actor flown `learned-sym` (agents/symmetric.py), each UAV's thrust the
mean over the eight turns and mirrors of the square of what the actor
asks for in the world so turned, turned back: no direction is preferred,
and the swarm holds all three rings. Same seed, same start.

    python docs/lessons/lesson7_sense_of_direction.py
"""

import sys

from common import HERE, SIZE, save_gif, session

POLICIES = ("learned-compact-small", "learned-sym")
STEPS = 150
SEED = 0


def chain() -> dict:
    """The scenario changes that make held-out set 25's chain with 32 UAVs of r 0.06 (docs/scripts/sweep.py)."""
    sys.path.insert(0, str(HERE.parent / "scripts"))
    from drawn_shapes_21 import SET25_SHAPES

    outer, holes, comm = SET25_SHAPES["chain"]
    return dict(
        target=tuple(outer), holes=tuple(map(tuple, holes)), comm_range=comm, count=32, coverage_radius=0.06,
        name="32 UAVs on a chain of rings",
    )  # fmt: skip


def main() -> None:
    from sandbox.viewer.media import panel_frames

    runs = [session("holdout3-n8-r010-h", policy=p, seed=SEED, **chain()) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    frames = list(panel_frames(runs, POLICIES, STEPS, half, progress=False))
    save_gif("lesson7-sense-of-direction.gif", frames[::2], fps=5.0)  # every other step: 32 disks make big frames
    from sandbox.plots import series_plot

    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(
        HERE / "lesson7-sense-of-direction.png", series, title=f"32 UAVs of r 0.06 on a chain of rings, seed {SEED}"
    )
    for p, sb in zip(POLICIES, runs, strict=True):
        m, x = sb.metrics(), sb.positions()[:, 0]
        print(f"{p}: final connected coverage {100 * m['connected_coverage']:.1f}%, UAVs west / east of x = +-0.275: "
              f"{int((x < -0.275).sum())} / {int((x > 0.275).sum())}")  # fmt: skip


if __name__ == "__main__":
    main()
