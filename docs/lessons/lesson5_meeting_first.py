"""Lesson 5: a swarm that starts in pieces, and what meeting first buys.

8 UAVs on an S-shaped corridor with a short comm range (0.25), same seed.
Left: the default actor; its groups settle on the arms nearest to them and
never meet, so only the largest group's coverage counts. Right: the same
actor with the hand-written rally opening (``learned-rally``: for 40 steps a
UAV whose group is short of the fleet flies to the target's centroid); the
groups meet, then the actor spreads them along the corridor.

    python docs/lessons/lesson5_meeting_first.py
"""

from common import HERE, SIZE, save_gif, session

POLICIES = ("learned", "learned-rally")
STEPS = 150
SCENARIO, SEED = "holdout-r008-n8-s", 2


def main() -> None:
    from sandbox.viewer.media import panel_frames

    runs = [session(SCENARIO, policy=p, seed=SEED) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    save_gif("lesson5-meeting-first.gif", list(panel_frames(runs, POLICIES, STEPS, half, progress=False)))
    from sandbox.plots import series_plot

    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(HERE / "lesson5-meeting-first.png", series, marks=[(40, "rally ends")],
                title=f"{SCENARIO}, seed {SEED}: the learned actor alone and with a rally")  # fmt: skip
    for p, sb in zip(POLICIES, runs, strict=True):
        m = sb.metrics()
        print(f"{p}: final connected coverage {100 * m['connected_coverage']:.1f}%, {m['components']} group(s)")


if __name__ == "__main__":
    main()
