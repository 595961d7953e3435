"""What the lesson scripts share: a session with a named policy, recording, writing next to the script."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

HERE = Path(__file__).resolve().parent
SIZE = (480, 480)


def session(scenario, policy="lloyd", seed=0, faults=(), **changes):
    """A Session on a shipped scenario (optionally changed, with ``--fault`` specs), flying a named policy."""
    from agents.policies import make_policy
    from sandbox.cli.args import with_faults
    from sandbox.core.catalog import load
    from sandbox.session import Session

    s = with_faults(load(scenario), list(faults)) if faults else load(scenario)
    if changes:
        s = s.with_changes(**changes)
    return Session(s, policy=lambda env: make_policy(policy, env, seed=seed), seed=seed)


def save_gif(name, frames, fps=10.0):
    from sandbox.viewer.media import write_frames

    path = write_frames(HERE / name, frames, fps)
    print(f"wrote {path.relative_to(HERE.parent.parent)} ({len(frames)} frames, {path.stat().st_size // 1024} KB)")
    return path


def report_finals(runs, policies):
    """Print each run's final connected coverage, of the target and of the limit of its live swarm."""
    from agents.evaluate import coverage_limit

    for p, sb in zip(policies, runs, strict=True):
        m = sb.metrics()
        share = m["connected_coverage"] / coverage_limit(sb.env.scenario, int(m["alive"]))
        print(f"{p}: final connected coverage {100 * m['connected_coverage']:.1f}%, {100 * share:.1f}% of the limit")


def fly_on_a_shape(stem, policies, seed, name, title, steps=150, **shape):
    """Two policies side by side on held-out set 3's cell with its target, swarm and comm range replaced by
    ``shape``: writes ``STEM.gif`` and ``STEM.png`` (connected coverage as a share of the limit, which stays
    put: no UAV is lost or added) and prints the finals."""
    from agents.evaluate import coverage_limit
    from sandbox.plots import series_plot
    from sandbox.viewer.media import panel_frames

    runs = [session("holdout3-n8-r010-h", p, seed, name=name, **shape) for p in policies]
    half = (SIZE[0] // 2, SIZE[1] // 2)
    save_gif(f"{stem}.gif", list(panel_frames(runs, policies, steps, half, progress=False)), fps=10.0)
    limit = coverage_limit(runs[0].env.scenario, shape["count"])
    series = {p: [m["connected_coverage"] / limit for m in sb.history] for p, sb in zip(policies, runs, strict=True)}
    series_plot(HERE / f"{stem}.png", series, ylabel="connected coverage (% of the limit)", title=title)
    report_finals(runs, policies)
