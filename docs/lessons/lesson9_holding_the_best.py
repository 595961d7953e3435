"""Lesson 9: a small swarm that never settles, and the same swarm held at its best placement.

Three UAVs of r 0.08 on a hollow pentagon (held-out set 24's): a band
wider than a disk, so three disks fit on it whole. Left: the default
actor flown `learned-polish`; the three keep travelling round the frame
to the last step, so the polish, which waits for the swarm to come to
rest, never starts, and what the swarm covers at the end depends on
where the patrol happens to be. Right: `learned-hold` (agents/polish.py),
the same until the swarm's best coverage has not risen for 40 steps;
then each UAV flies back to where it was when the swarm was best, and
the gradient ascent finishes from there. Same seed, same start.

    python docs/lessons/lesson9_holding_the_best.py
"""

from common import fly_on_a_shape

POLICIES = ("learned-polish", "learned-hold")
PENTAGON = ((0.808, 0.263), (0.5, -0.688), (-0.5, -0.688), (-0.808, 0.263), (0.0, 0.85))
HOLE = ((-0.428, -0.139), (-0.0, -0.45), (0.428, -0.139), (0.265, 0.364), (-0.265, 0.364))
STEPS = 150
SEED = 4


def main() -> None:
    shape = {"target": PENTAGON, "holes": (HOLE,), "count": 3, "coverage_radius": 0.08, "comm_range": 0.45}
    title = f"3 UAVs of r 0.08 on a hollow pentagon, seed {SEED}"
    fly_on_a_shape(
        "lesson9-holding-the-best", POLICIES, SEED, "3 UAVs on a hollow pentagon", title, steps=STEPS, **shape
    )


if __name__ == "__main__":
    main()
