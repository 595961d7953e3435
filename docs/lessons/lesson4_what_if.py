"""Lesson 4: what if? Rewind to step 60 and fail a different UAV.

The run loses uav_0 at step 60. Then we seek back to step 60 (the state the
run first reached there, bit for bit) and fail uav_4 instead: the run forks.
The GIF shows both branches side by side; the plot compares them.

    python docs/lessons/lesson4_what_if.py
"""

import numpy as np
from common import HERE, SIZE, save_gif, session

STEPS = 140
FORK = 60


def branch_frames(sb, label, stop):
    """Every step of the session's recorded branch, drawn again by seeking to it."""
    from sandbox.viewer.media import captioned

    frames = []
    for t in range(stop + 1):
        sb.seek(t)
        frames.append(captioned(sb, label, (SIZE[0] // 2, SIZE[1] // 2)))
    return frames


def main() -> None:
    sb = session("failure-drill", policy="lloyd", seed=3, events=())
    sb.run(FORK)
    sb.kill("uav_0")
    sb.run(STEPS - FORK)
    first = [m["connected_coverage"] for m in sb.history]
    frames_a = branch_frames(sb, "kill uav_0 at 60", STEPS)
    path = sb.save(HERE / "lesson4-first-branch.json")
    sb.seek(FORK)  # back to the state first reached at step 60
    sb.kill("uav_4")  # an edit here forks the run: the old future is dropped
    sb.run(STEPS - FORK)
    second = [m["connected_coverage"] for m in sb.history]
    frames_b = branch_frames(sb, "kill uav_4 at 60", STEPS)
    save_gif("lesson4-what-if.gif", [np.concatenate(p, axis=1) for p in zip(frames_a, frames_b, strict=True)])
    from sandbox.plots import series_plot

    series_plot(HERE / "lesson4-what-if.png", {"kill uav_0 at 60": first, "kill uav_4 at 60 (fork)": second},
                marks=[(FORK, "fork")], title="failure-drill, Lloyd, seed 3: one run, two futures")  # fmt: skip
    print(f"first branch saved to {path.name}; final coverage {100 * first[-1]:.1f}% vs {100 * second[-1]:.1f}%")


if __name__ == "__main__":
    main()
