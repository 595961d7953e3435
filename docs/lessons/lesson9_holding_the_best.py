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

from common import HERE, SIZE, report_finals, save_gif, session

POLICIES = ("learned-polish", "learned-hold")
PENTAGON = ((0.808, 0.263), (0.5, -0.688), (-0.5, -0.688), (-0.808, 0.263), (0.0, 0.85))
HOLE = ((-0.428, -0.139), (-0.0, -0.45), (0.428, -0.139), (0.265, 0.364), (-0.265, 0.364))
STEPS = 150
SEED = 4


def main() -> None:
    from agents.evaluate import coverage_limit
    from sandbox.plots import series_plot
    from sandbox.viewer.media import panel_frames

    shape = {"target": PENTAGON, "holes": (HOLE,), "count": 3, "coverage_radius": 0.08, "comm_range": 0.45}
    runs = [session("holdout3-n8-r010-h", p, SEED, name="3 UAVs on a hollow pentagon", **shape) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    frames = list(panel_frames(runs, POLICIES, STEPS, half, progress=False))
    save_gif("lesson9-holding-the-best.gif", frames, fps=10.0)
    limit = coverage_limit(runs[0].env.scenario, 3)  # no UAV is lost or added: the limit stays
    series = {p: [m["connected_coverage"] / limit for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    title = f"3 UAVs of r 0.08 on a hollow pentagon, seed {SEED}"
    series_plot(
        HERE / "lesson9-holding-the-best.png", series, ylabel="connected coverage (% of the limit)", title=title
    )
    report_finals(runs, POLICIES)


if __name__ == "__main__":
    main()
