"""Lesson 6: a learned swarm that comes apart, and the same actor with its links kept.

Three UAVs of r 0.15 on the field around a lake (comm range 0.5). Left: the
default bundled actor as it flies (`learned`); it spreads its disks until
they barely overlap, and a link at the edge of the range breaks and mends
every few steps: while the three are in pieces only one disk counts, so the
coverage that counts flickers. Right: the same actor flown
`learned-links` (agents/links.py), where a UAV whose step would leave its
group flies a blend of its own thrust and its spanning-tree parent's. Same
seed, same start.

    python docs/lessons/lesson6_keeping_links.py
"""

from common import HERE, SIZE, save_gif, session

POLICIES = ("learned", "learned-links")
STEPS = 150
SEED = 3


def main() -> None:
    from sandbox.viewer.media import panel_frames

    runs = [
        session("freeform-ring-lake", policy=p, seed=SEED, count=3, coverage_radius=0.15, name="3 UAVs around a lake")
        for p in POLICIES
    ]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    save_gif("lesson6-keeping-links.gif", list(panel_frames(runs, POLICIES, STEPS, half, progress=False)))
    from sandbox.plots import series_plot

    series = {p: [m["connected_coverage"] for m in sb.history] for p, sb in zip(POLICIES, runs, strict=True)}
    series_plot(HERE / "lesson6-keeping-links.png", series, title=f"3 UAVs of r 0.15 around a lake, seed {SEED}")
    for p, sb in zip(POLICIES, runs, strict=True):
        m = sb.metrics()
        print(f"{p}: final connected coverage {100 * m['connected_coverage']:.1f}%, {m['components']} component(s)")


if __name__ == "__main__":
    main()
