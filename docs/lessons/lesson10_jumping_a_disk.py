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

from common import HERE, SIZE, report_finals, save_gif, session

POLICIES = ("learned-fill", "learned-relocate")
HEXAGON = ((0.425, -0.736), (-0.425, -0.736), (-0.85, 0.0), (-0.425, 0.736), (0.425, 0.736), (0.85, 0.0))
HOLE = ((0.0, 0.45), (-0.39, 0.225), (-0.39, -0.225), (-0.0, -0.45), (0.39, -0.225), (0.39, 0.225))
STEPS = 150
SEED = 0


def main() -> None:
    from agents.evaluate import coverage_limit
    from sandbox.plots import series_plot
    from sandbox.viewer.media import panel_frames

    shape = {"target": HEXAGON, "holes": (HOLE,), "count": 16, "coverage_radius": 0.15, "comm_range": 0.5}
    runs = [session("holdout3-n8-r010-h", p, SEED, name="16 UAVs on a hexagonal frame", **shape) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    frames = list(panel_frames(runs, POLICIES, STEPS, half, progress=False))
    save_gif("lesson10-jumping-a-disk.gif", frames, fps=10.0)
    limit = coverage_limit(runs[0].env.scenario, 16)  # no UAV is lost or added: the limit stays
    series = {p: [m["connected_coverage"] / limit for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    title = f"16 UAVs of r 0.15 on a hexagonal frame, seed {SEED}"
    series_plot(HERE / "lesson10-jumping-a-disk.png", series, ylabel="connected coverage (% of the limit)", title=title)
    report_finals(runs, POLICIES)


if __name__ == "__main__":
    main()
