"""Lesson 3: the learned actor against Lloyd, on the same seed and the same failures.

Left: the default bundled actor as it flies (`learned`: it sees 127 local
numbers per UAV); right: the Lloyd controller (it sees the whole state). Both
lose uav_2 and uav_5 at step 75.

    python docs/lessons/lesson3_learned_vs_lloyd.py
"""

from common import HERE, SIZE, save_gif, session

from sandbox.core.scenario import Event

POLICIES = ("learned", "lloyd")
STEPS = 150


def main() -> None:
    events = (Event(step=75, kill=("uav_2", "uav_5")),)
    from sandbox.viewer.media import panel_frames

    runs = [session("paper-exp1-n8", policy=p, seed=2, events=events) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    save_gif("lesson3-learned-vs-lloyd.gif", list(panel_frames(runs, POLICIES, STEPS, half, progress=False)))
    from sandbox.plots import series_plot

    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(HERE / "lesson3-learned-vs-lloyd.png", series, marks=[(75, "kill uav_2, uav_5")],
                title="paper-exp1-n8, seed 2: learned actor against Lloyd")  # fmt: skip
    for p, sb in zip(POLICIES, runs, strict=True):
        print(f"{p}: final connected coverage {100 * sb.metrics()['connected_coverage']:.1f}%")


if __name__ == "__main__":
    main()
