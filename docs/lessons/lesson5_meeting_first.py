"""Lesson 5: a swarm that starts in pieces: meet first, then spread.

8 UAVs on an S-shaped corridor with a short comm range (0.25), same seed;
they start as 7 groups. Left: ``lloyd``; its groups do join, but the joined
swarm stays bunched around the corridor's bends, so one group covers little.
Right: the default actor, which learned from scratch to take its sixth
action (a step toward the meeting point, the target's point nearest its
centroid) while its group is short of the fleet: the groups meet, then it
strings them out along the corridor's middle arm, close to the limit of
8 disks there (19.6%).

    python docs/lessons/lesson5_meeting_first.py
"""

from common import HERE, SIZE, save_gif, session

POLICIES = ("lloyd", "learned")
STEPS = 150
SCENARIO, SEED = "holdout-r008-n8-s", 2


def main() -> None:
    from sandbox.viewer.media import panel_frames

    runs = [session(SCENARIO, policy=p, seed=SEED) for p in POLICIES]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    save_gif("lesson5-meeting-first.gif", list(panel_frames(runs, POLICIES, STEPS, half, progress=False)))
    from sandbox.plots import series_plot

    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(HERE / "lesson5-meeting-first.png", series,
                title=f"{SCENARIO}, seed {SEED}: meet, then spread")  # fmt: skip
    for p, sb in zip(POLICIES, runs, strict=True):
        m = sb.metrics()
        print(f"{p}: final connected coverage {100 * m['connected_coverage']:.1f}%, {m['components']} group(s)")


if __name__ == "__main__":
    main()
