"""Lesson 10: a swarm stuck at a local maximum, and the same swarm freed by moving one disk at a time.

Sixteen UAVs of r 0.15 on a hexagonal frame (held-out set 22's): a band
narrower than a disk, so the disks have to be strung along it. Left:
`learned-fill` (agents/polish.py). Gradient ascent slides each disk along
the boundary it holds; one disk ends over the frame's hole, linked to the
band and covering nothing, and the fill's step toward the nearest gap
does not bring it out: the swarm ends at 86% of the limit. Right:
`learned-relocate` (agents/relocate.py), the same, and while the swarm is
polished the disk that covers least of its own, if the others stay
linked without it, flies to the bare stretch of band where it adds most:
a jump no gradient step makes. By step 60 the hole is empty and the
swarm ends at 92%. The HUD says "moving a UAV" during a jump. Same seed,
same start.

    python docs/lessons/lesson10_jumping_a_disk.py
"""

from common import fly_on_a_shape

POLICIES = ("learned-fill", "learned-relocate")
HEXAGON = ((0.425, -0.736), (-0.425, -0.736), (-0.85, 0.0), (-0.425, 0.736), (0.425, 0.736), (0.85, 0.0))
HOLE = ((0.0, 0.45), (-0.39, 0.225), (-0.39, -0.225), (-0.0, -0.45), (0.39, -0.225), (0.39, 0.225))
STEPS = 150
SEED = 0


def main() -> None:
    shape = {"target": HEXAGON, "holes": (HOLE,), "count": 16, "coverage_radius": 0.15, "comm_range": 0.5}
    title = f"16 UAVs of r 0.15 on a hexagonal frame, seed {SEED}"
    fly_on_a_shape(
        "lesson10-jumping-a-disk", POLICIES, SEED, "16 UAVs on a hexagonal frame", title, steps=STEPS, **shape
    )


if __name__ == "__main__":
    main()
