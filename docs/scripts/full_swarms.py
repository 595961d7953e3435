"""What a full swarm does: the figures of docs/training.md's section on ``--reward meet-fill`` (run ZU).

python docs/scripts/full_swarms.py table RUNS TAG ...              # each flight over the cells of limit 100%
python docs/scripts/full_swarms.py fill SCENARIO POLICY[=ACTOR] ...  # coverage on the true and the shrunk disks
python docs/scripts/full_swarms.py hover SCENARIO POLICY[=ACTOR]     # how the UAVs hold still, steps 100-150
python docs/scripts/full_swarms.py collide SCENARIO POLICY[=ACTOR]   # the difference reward of colliding UAVs
python docs/scripts/full_swarms.py curve SCENARIO POLICY[=ACTOR] ... # connected coverage over time, seeds 0-2
python docs/scripts/full_swarms.py handover SCENARIO FIRST SECOND     # SECOND flies on from FIRST's arrangement
python docs/scripts/full_swarms.py steer SCENARIO POLICY[=ACTOR]     # how often it thrusts, and toward its cell?
python docs/scripts/full_swarms.py still BAND ACTOR SCENARIO ...     # learned-links with thrusts under BAND made "stay"

``table`` reads the flights of ``evalset.py fly`` under ``RUNS/sweep13``, ``RUNS/sweep14`` and ``RUNS/sweep``
(held-out sets 13 and 14 and the sweep set): the cells whose limit is 100% (on the sweep set, the 14 that
``ZV1000links`` flew), and prints per flight the mean share of the limit, the bars (90% of the limit and at
least ``lloyd``), the mean per set, the mean over the 32-UAV cells of r 0.15 and their collisions a step.
The other commands fly one episode (seed 0, 150 steps, the exact reward path) and print what they measure;
``curve`` flies three (seeds 0, 1, 2) and prints the mean connected coverage after 1, 5, 10, 25, 50, 100 and
150 steps. ``handover`` flies FIRST for the scenario's episode, then SECOND from where FIRST left the swarm for
as many steps again (seeds 0-2), and prints the mean coverage at the handover and 1-150 steps after it, and
the mean share of a disk that lies on the target at the handover and at the end.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from evalset import flight, meets

SETS = ("sweep13", "sweep14", "sweep")


def _cells(runs: Path, tag: str) -> list[tuple[str, str, float, bool, float]]:
    """(set, scenario, share, bars met, collisions a step) of ``tag``'s flights over the cells of limit 100%."""
    out = []
    for name in SETS:
        evals = runs / name / "evals"
        lloyd, flown = flight(evals, "lloyd"), flight(evals, tag)
        if name == "sweep":
            full = sorted(flight(evals, "ZV1000links"))
        else:
            full = sorted(k for k, r in lloyd.items() if r["limit"] >= 0.999)
        for cell in (c for c in full if c in flown):
            share = flown[cell]["coverage_of_limit"]
            met = meets(share, None if tag == "lloyd" else lloyd[cell]["coverage_of_limit"])
            out.append((name, cell, share, met, flown[cell]["collisions_mean"]))
    return out


def table(runs: Path, tags: list[str]) -> str:
    """The markdown table of ``tags`` (``lloyd`` first) over the cells of limit 100%."""
    lines = [
        "| flight | cells | mean | bars | sets 13 / 14 / sweep | 32 UAVs of r 0.15 | their collisions a step |",
        "| --- | ---: | ---: | ---: | --- | ---: | ---: |",
    ]
    for tag in ["lloyd", *[t for t in tags if t != "lloyd"]]:
        rows = _cells(runs, tag)
        if not rows:
            lines.append(f"| {tag} | 0 | | | | | |")
            continue
        by_set = [[r[2] for r in rows if r[0] == name] for name in SETS]
        big = [r for r in rows if "-n32-r0.15" in r[1]]
        sets = " / ".join(f"{100 * np.mean(v):.1f}" if v else "-" for v in by_set)
        big_share = f"{100 * np.mean([r[2] for r in big]):.1f}% ({len(big)})" if big else "-"
        big_hits = f"{np.mean([r[4] for r in big]):.2f}" if big else "-"
        mean = 100 * np.mean([r[2] for r in rows])
        lines.append(
            f"| {tag} | {len(rows)} | {mean:.1f}% | {sum(r[3] for r in rows)} | {sets} | {big_share} | {big_hits} |"
        )
    return "\n".join(lines)


def _fly(scenario: str, policy: str, record, seed: int = 0, then: str | None = None):
    """Fly ``policy`` (``NAME`` or ``NAME=ACTOR``) one episode of ``scenario``; ``record(t, env, actions, infos)``
    sees each step once it is flown (``env`` after it). With ``then``, that policy flies as many steps again
    from where the first left the swarm. Returns the env after the last step."""
    from agents.policies import make_policy
    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    s = load(scenario)
    legs = [policy] if then is None else [policy, then]
    env = CoverageEnv(s.with_changes(max_steps=s.max_steps * len(legs)), reward_path="exact")
    obs, _ = env.reset(seed=seed)
    for leg, flown in enumerate(legs):
        name, _, actor = flown.partition("=")
        pol = make_policy(name, env, actor or None, seed=seed)
        pol.reset(env, seed=seed)
        for t in range(leg * s.max_steps, (leg + 1) * s.max_steps):
            actions = pol.act(env, obs)
            obs, _, _, _, infos = env.step(actions)
            record(t, env, actions, infos)
    return env


def fill(scenario: str, policy: str) -> str:
    """The final coverage of the target by the true disks and by disks of ``fill_radius``."""
    from agents.rewards import fill_radius
    from sandbox.core.coverage import ExactCoverage

    env = _fly(scenario, policy, lambda *a: None)
    pos = env.world.state()[0][env.live_index]

    def covered(r: float) -> float:  # Eqs. 3-6 on the exact path, every UAV in one component
        return 100 * ExactCoverage(env.target, r).areas(pos, np.zeros(len(pos), dtype=np.int64), 1)[2] / env.target_area

    r, rf = env.scenario.coverage_radius, fill_radius(env)
    return f"{policy}: {covered(r):.1f}% on disks of r {r}, {covered(rf):.1f}% on disks of the fill radius {rf:.3f}"


def hover(scenario: str, policy: str) -> str:
    """Path length against net displacement over steps 100-150, and how often a UAV's thrust reverses."""
    from sandbox.core.inputs import action_thrust

    pos, thrust = [], []

    def record(t, env, actions, infos):
        if t >= 100:
            live = env.live_index
            pos.append(env.world.state()[0][live].copy())
            thrust.append(np.array([action_thrust(actions[f"uav_{i}"], env.continuous) for i in live]))

    _fly(scenario, policy, record)
    p, th = np.array(pos), np.array(thrust)
    path = np.linalg.norm(np.diff(p, axis=0), axis=2).sum(0).mean()
    net = np.linalg.norm(p[-1] - p[0], axis=1).mean()
    norms = np.linalg.norm(th, axis=2)
    cos = (th[1:] * th[:-1]).sum(2) / np.maximum(norms[1:] * norms[:-1], 1e-9)
    return (
        f"{policy}: over steps 100-150 a UAV flies {path:.3f} and ends {net:.3f} from where it was; "
        f"|thrust| {norms.mean():.2f}, consecutive thrusts' cosine {cos.mean():+.2f}, reversed (< -0.5) {(cos < -0.5).mean():.0%}"
    )


def collide(scenario: str, policy: str) -> str:
    """Over steps 50-150: the UAV-steps in a collision, how many of them earn no difference reward, and the
    mean difference reward of colliding and free UAVs (Eq. 7's factor multiplies it)."""
    from agents.rewards import difference_rewards, target_points

    hit, free, points = [], [], []

    def record(t, env, actions, infos):
        if t < 50:
            return
        if not points:  # the target stays put within the episode: sample it once
            points.append(target_points(env))
        live = env.live_index.tolist()
        d = difference_rewards(env, points[0], np.ones(len(live)))
        hits = np.array([infos[f"uav_{i}"]["collisions"] for i in live])
        hit.extend(d[hits > 0].tolist())
        free.extend(d[hits == 0].tolist())

    _fly(scenario, policy, record)
    hit_a, free_a = np.array(hit), np.array(free)
    return (
        f"{policy}: {len(hit_a)} UAV-steps in a collision, {np.mean(hit_a == 0):.0%} of them with no difference "
        f"reward (mean {hit_a.mean():.3f}); {len(free_a)} free, {np.mean(free_a == 0):.0%} with none (mean {free_a.mean():.3f})"
    )


def steer(scenario: str, policy: str) -> str:
    """How often a UAV thrusts, and how its thrust lies to the centroid of its cell (the cell view of the
    observation it acted on): the mean cosine over the thrusts whose cell centroid is over 0.05 radii away,
    the share within 45 degrees of it (an axis thrust's best) and the share pointing away."""
    from sandbox.core.inputs import action_thrust
    from sandbox.core.observation import OBS_SLICES

    cell, seen, cos, steps = OBS_SLICES["cell_centroid"], [], [], [0]

    def record(t, env, actions, infos):
        if seen:
            for name, row in seen[-1].items():
                u, c = action_thrust(actions[name], env.continuous), row[cell].astype(float)
                steps[0] += 1
                if np.linalg.norm(u) > 0 and np.linalg.norm(c) > 0.05:
                    cos.append(u @ c / (np.linalg.norm(u) * np.linalg.norm(c)))
        seen.append(env.observe_all())

    _fly(scenario, policy, record)
    c = np.array(cos)
    head = f"{policy}: thrusts toward a cell centroid over 0.05 r away in {len(c)} of {steps[0]} UAV-steps"
    if not len(c):
        return head
    return f"{head}; cosine {c.mean():+.2f}, within 45 degrees {(c > 0.707).mean():.0%}, away {(c < 0).mean():.0%}"


class _Still:
    """A policy flown with every thrust shorter than ``band`` (a share of full thrust) replaced by none."""

    def __init__(self, inner, band: float) -> None:
        self.inner, self.band = inner, band

    def reset(self, env, seed=None) -> None:
        self.inner.reset(env, seed=seed)

    def act(self, env, obs):
        acts = self.inner.act(env, obs)
        return {a: np.zeros(2, np.float32) if np.linalg.norm(u) < self.band else u for a, u in acts.items()}


def still(band: str, actor: str, *scenarios: str) -> str:
    """Per scenario, the final connected coverage over seeds 0-4 (exact path) as a share of the limit, of
    ``learned-links`` flying ``actor`` as it is and with its short thrusts made "stay" (:class:`_Still`)."""
    from agents.evaluate import coverage_limit, run_episode
    from agents.policies import make_policy
    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    lines, means = [], [[], []]
    for name in scenarios:
        s = load(name)
        env, got = CoverageEnv(s, reward_path="exact"), []
        for k, b in enumerate((0.0, float(band))):
            pol = _Still(make_policy("learned-links", env, actor, seed=0), b)
            share = np.mean([run_episode(env, pol, seed)["coverage"] for seed in range(5)]) / coverage_limit(s)
            got.append(100 * share)
            means[k].append(100 * share)
        lines.append(f"{Path(name).stem}: {got[0]:.1f}% as flown, {got[1]:.1f}% with thrusts under {band} made stay")
    lines.append(f"mean of {len(scenarios)}: {np.mean(means[0]):.2f}% as flown, {np.mean(means[1]):.2f}% stilled")
    return "\n".join(lines)


#: the steps after which ``curve`` reports the coverage
CURVE_STEPS = (1, 5, 10, 25, 50, 100, 150)


def curve(scenario: str, policy: str, seeds: int = 3, then: str | None = None) -> str:
    """One row: ``policy`` and its mean connected coverage (%) over ``seeds`` episodes after each of
    :data:`CURVE_STEPS` steps (the steps past the scenario's episode are left out). With ``then``: the
    coverage at the handover, then after each of those steps of ``then`` flying on (:func:`_fly`)."""
    runs: list[list[float]] = [[] for _ in range(seeds)]
    inside: list[list[float]] = [[] for _ in range(seeds)]  # the mean share of a disk that lies on the target

    def record(t, env, actions, infos, got, ins):
        got.append(env.metrics()["connected_coverage"])
        disk = np.pi * env.scenario.coverage_radius**2
        ins.append(np.mean([i["own_coverage"] for i in infos.values()]) * env.target_area / disk)

    for seed, (got, ins) in enumerate(zip(runs, inside)):
        _fly(scenario, policy, lambda *a, got=got, ins=ins: record(*a, got, ins), seed, then)
    mean, disk = 100 * np.mean(runs, axis=0), 100 * np.mean(inside, axis=0)
    if then is None:
        return " | ".join([policy.split("=")[0], *(f"{mean[t - 1]:.1f}" for t in CURVE_STEPS if t <= len(mean))])
    half = len(mean) // 2
    after = [f"{mean[half + t - 1]:.1f}" for t in CURVE_STEPS if t <= half]
    shares = f"disks on the target {disk[half - 1]:.1f}% -> {disk[-1]:.1f}%"
    return " | ".join([f"{policy.split('=')[0]} then {then.split('=')[0]}", f"{mean[half - 1]:.1f}", *after, shares])


def main(argv: list[str]) -> int:
    if len(argv) >= 3 and argv[0] == "table":
        print(table(Path(argv[1]), argv[2:]))
        return 0
    if len(argv) >= 3 and argv[0] in ("fill", "curve"):
        print("\n".join((fill if argv[0] == "fill" else curve)(argv[1], p) for p in argv[2:]))
        return 0
    if len(argv) == 4 and argv[0] == "handover":
        print(curve(argv[1], argv[2], then=argv[3]))
        return 0
    if len(argv) == 3 and argv[0] in ("hover", "collide", "steer"):
        print({"hover": hover, "collide": collide, "steer": steer}[argv[0]](argv[1], argv[2]))
        return 0
    if len(argv) >= 4 and argv[0] == "still":
        print(still(*argv[1:]))
        return 0
    print("\n".join(line for line in __doc__.splitlines() if line.startswith("python ")), file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
