"""Lesson 1: the comm range and connectivity.

Three runs of the same swarm (8 UAVs, Lloyd, seed 0) that differ only in the
comm range: 0.25, 0.35 and 0.6. With a short range the swarm must stay
bunched to keep its links, so its connected coverage stays low; a longer
range lets it spread out and cover more while staying one component.

    python docs/lessons/lesson1_comm_range.py
"""

from common import HERE, SIZE, save_gif, session

RANGES = (0.25, 0.35, 0.6)
STEPS = 120


def main() -> None:
    from sandbox.viewer.media import panel_frames

    runs = [session("paper-exp1-n8", comm_range=r, seed=0) for r in RANGES]
    labels = [f"comm range {r}" for r in RANGES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    frames = list(panel_frames(runs, labels, STEPS, half, progress=False))[::2]
    save_gif("lesson1-comm-range.gif", frames, fps=10)
    from sandbox.plots import series_plot

    for r, sb in zip(RANGES, runs, strict=True):
        m = sb.metrics()
        print(
            f"comm range {r}: connected coverage {100 * m['connected_coverage']:.1f}%, {m['components']} component(s)"
        )
    series = {
        f"comm range {r}": [m["connected_coverage"] for m in sb.history] for r, sb in zip(RANGES, runs, strict=True)
    }
    series_plot(
        HERE / "lesson1-comm-range.png",
        series,
        title="8 UAVs, Lloyd, seed 0: a short comm range holds the swarm together, and back",
    )


if __name__ == "__main__":
    main()
