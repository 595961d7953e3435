"""Lesson 2: losing UAVs and re-forming.

The swarm covers the field; at step 60 three UAVs fail, chosen so that the
network splits. The survivors re-connect and spread out to cover as much as
five disks can. The plot marks the failure and shows the dip and the climb.

    python docs/lessons/lesson2_losing_uavs.py
"""

import itertools

from common import HERE, SIZE, save_gif, session

from sandbox.core.graph import comm_graph

STEPS = 150
FAIL_AT = 60


def splitting_kill(sb, k=3):
    """The k live UAVs whose loss leaves the most components."""
    pos = sb.positions()
    live = [int(a[4:]) for a in sb.env.agents]
    best = max(
        itertools.combinations(live, k),
        key=lambda combo: comm_graph(pos[[i for i in live if i not in combo]], sb.scenario.comm_range).count,
    )
    return [f"uav_{i}" for i in best]


def main() -> None:
    sb = session("default", policy="lloyd", seed=1)
    frames = [sb.frame(SIZE)]
    for t in range(STEPS):
        if t == FAIL_AT:
            victims = splitting_kill(sb)
            sb.kill(victims)
            print(f"step {t}: killed {', '.join(victims)}; components {sb.metrics()['components']}")
        sb.step()
        frames.append(sb.frame(SIZE))
    save_gif("lesson2-losing-uavs.gif", frames)
    sb.plot(HERE / "lesson2-losing-uavs.png")
    m = sb.metrics()
    print(f"step {STEPS}: {m['components']} component(s), connected coverage {100 * m['connected_coverage']:.1f}%")


if __name__ == "__main__":
    main()
