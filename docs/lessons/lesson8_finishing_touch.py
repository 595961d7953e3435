"""Lesson 8: the finishing touch: a learned swarm that settles, and the same swarm finished by gradient ascent.

Eight UAVs of r 0.12 on the paper's target, four more added at step 75
(the README's 8 + 4 recovery): twelve disks can just cover the target,
so where each one sits matters. Left: the default actor flown
`learned-sym`; the swarm takes in the newcomers and comes to rest a few
points under the 90% bar. Right: `learned-polish` (agents/polish.py),
the same actor until the swarm is at rest, then every UAV moved up the
gradient of the area the swarm covers: disks that overlap ease apart,
disks that hang over the edge slide in. Same seed, same start.

    python docs/lessons/lesson8_finishing_touch.py
"""

from common import HERE, SIZE, report_finals, save_gif, session

POLICIES = ("learned-sym", "learned-polish")
FAULT = "add:step=75,at=0;0/0.08;0/0;0.08/0.08;0.08"
STEPS = 150
SEED = 0


def main() -> None:
    from sandbox.plots import series_plot
    from sandbox.viewer.media import panel_frames

    runs = [session("paper-exp1-n8", p, SEED, faults=[FAULT], name="8 UAVs, 4 more at step 75") for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    frames = list(panel_frames(runs, POLICIES, STEPS, half, progress=False))
    save_gif("lesson8-finishing-touch.gif", frames, fps=10.0)
    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(HERE / "lesson8-finishing-touch.png", series, title=f"8 UAVs, 4 more at step 75, seed {SEED}")
    report_finals(runs, POLICIES)


if __name__ == "__main__":
    main()
