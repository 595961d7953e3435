"""The diagnostics behind docs/training.md's "Swarms that start in pieces" section.

python docs/scripts/fragments.py pull sparse|fragments     # fleet share and pull against the difference reward
python docs/scripts/fragments.py groups SCENARIO ACTOR...  # the largest group's share of the fleet over time
python docs/scripts/fragments.py margin SCENARIO ACTOR F,F # observe at F x the comm range, score at the real one
python docs/scripts/fragments.py rally SCENARIO ACTOR T,T   # short-of-the-fleet UAVs fly to the centroid for T steps
python docs/scripts/fragments.py rallymix MIX N              # learned against learned-rally on N fresh targets of MIX
python docs/scripts/fragments.py sixth SCENARIO ACTOR...     # a six-action actor's sixth weight, short or whole
python docs/scripts/fragments.py whole SCENARIO ACTOR         # a six-action actor with the sixth withheld when whole
python docs/scripts/fragments.py best SCENARIO [STARTS]       # the best placement of a small swarm, by coordinate ascent
python docs/scripts/fragments.py best-linked SCENARIO [STARTS] # the same, its UAVs within comm range of one another
python docs/scripts/fragments.py best-after SCENARIO POLICY ACTOR|- [N] # that ascent from where POLICY's N episodes end
python docs/scripts/fragments.py ends SCENARIO ACTOR          # how each of 10 seeded episodes ends: groups, pile-ups
python docs/scripts/fragments.py stretch SCENARIO POLICY ACTOR|- [N] # disks off the target, and how far the links stretch
"""

from __future__ import annotations

import sys

import numpy as np
import shapely

from agents.learned import LearnedPolicy
from agents.rollout import Episode
from agents.targets import WIDE_MIXES, wide_scenario
from sandbox.core.catalog import load
from sandbox.core.coverage import ExactCoverage
from sandbox.core.env import CoverageEnv
from sandbox.core.graph import comm_graph
from sandbox.core.observation import OBS_SLICES
from sandbox.core.recovery import coverage_limit

FS = OBS_SLICES["fleet_share"].start


def pull(mix: str, actor: str, episodes: int = 12) -> None:
    """Per sparse-mix episode flown by ``actor``: the share of UAV-steps whose group lacks part of the fleet,
    the mean |pull| and the mean difference reward a step."""
    pol, rng, base = LearnedPolicy.from_checkpoint(actor), np.random.default_rng(1), load("paper-exp1-n8")
    for k in range(episodes):
        sc = wide_scenario(base, rng, **WIDE_MIXES[mix])
        ep = Episode(CoverageEnv(sc), rng, 40, 0.0, "rendezvous", 0.0, 0.99)
        short, pulls, diffs = [], [], []
        while not ep.done:
            obs, alive = ep.observe()
            live = alive > 0
            w = np.zeros((40, 5), np.float32)
            w[live] = pol.weights(obs[live])
            idx = ep.idx.copy()
            short.append(obs[idx, FS] < 1)
            rew, nxt, nalive = ep.step(w)
            p = ep._pull(obs[idx], nxt[idx], nalive[idx])
            pulls.append(np.abs(p))
            diffs.append(rew[idx] - p)
        cat = np.concatenate
        print(f"{k} n={sc.count} r={sc.coverage_radius:.3f} comm={sc.comm_range:.3f}: short of the fleet "
              f"{cat(short).mean():.2f}, final share {obs[idx, FS].mean():.2f}, |pull| {cat(pulls).mean():.3f}, "
              f"difference {cat(diffs).mean():.3f}")  # fmt: skip


def groups(scenario: str, *actors: str, episodes: int = 20) -> None:
    """The largest group's share of the fleet at a few steps, mean over ``episodes`` seeded 0, 1, ..."""
    sc = load(scenario)
    env, marks = CoverageEnv(sc), (0, 10, 20, 40, 80, sc.max_steps - 1)
    for actor in actors:
        pol, share = LearnedPolicy.from_checkpoint(actor), {t: [] for t in marks}
        for seed in range(episodes):
            obs, _ = env.reset(seed=seed)
            for t in range(sc.max_steps):
                if t in share:
                    share[t].append(max(obs[a][FS] for a in env.agents))
                obs, *_ = env.step(pol.act(env, obs))
        print(actor, {t: round(float(np.mean(v)), 2) for t, v in share.items()})


def _best_component(pos: np.ndarray, target: shapely.Geometry, r: float, comm: float) -> float:
    """The best-covered component's share of the target, links at ``comm`` (Eq. 2), disks of ``r``."""
    g = comm_graph(pos, comm)
    areas, _, _ = ExactCoverage(target, r).areas(pos, g.labels, g.count)
    return float(areas.max()) / target.area


def margin(scenario: str, actor: str, factors: str, episodes: int = 10) -> None:
    """``actor`` flown with the env's comm range at each factor of the real one, the end scored at the real one."""
    sc0, pol = load(scenario), LearnedPolicy.from_checkpoint(actor)
    for f in (float(x) for x in factors.split(",")):
        sc = sc0.with_changes(comm_range=sc0.comm_range * f)
        env, got = CoverageEnv(sc), []
        for seed in range(episodes):
            obs, _ = env.reset(seed=seed)
            for _ in range(sc.max_steps):
                obs, *_ = env.step(pol.act(env, obs))
            s = env.state_arrays()
            got.append(_best_component(s["positions"][s["live_index"]], env.target, sc.coverage_radius, sc0.comm_range))
        limit = coverage_limit(sc.count, sc.coverage_radius, env.target.area)
        print(f"{scenario} observed at {f:.2f} x comm range: {100 * np.mean(got) / limit:.1f}% of the limit")


def reads(scenario: str, *actors: str, episodes: int = 5, steps: int = 60) -> None:
    """For UAVs short of the fleet: the mean L1 change of the five action weights when their fleet share is
    set to 1 (0 for an actor that ignores it), over the first ``steps`` of ``episodes`` seeded 0, 1, ..."""
    env = CoverageEnv(load(scenario))
    for actor in actors:
        pol, diffs = LearnedPolicy.from_checkpoint(actor), []
        for seed in range(episodes):
            obs, _ = env.reset(seed=seed)
            for _ in range(steps):
                o = np.stack([obs[a] for a in env.agents])
                short = o[:, FS] < 1
                if short.any():
                    whole = o[short].copy()
                    whole[:, FS] = 1.0
                    diffs.append(np.abs(pol.weights(o[short]) - pol.weights(whole)).sum(1))
                obs, *_ = env.step(pol.act(env, obs))
        print(actor, f"{np.concatenate(diffs).mean():.3f}")


def rally(scenario: str, actor: str, horizons: str, episodes: int = 20) -> None:
    """``actor`` with one rule put before it for the first T steps of each episode: a UAV whose group is short
    of the fleet flies at full thrust toward the target's centroid (both read from its own observation, so
    the rule is as decentralised as the actor). T = 0 is the actor alone. Flown and scored as ``eval`` is
    (exact path, seeds 0, 1, ..., the largest component's coverage at the last step)."""
    sc, pol = load(scenario), LearnedPolicy.from_checkpoint(actor)
    env, cen = CoverageEnv(sc, reward_path="exact"), OBS_SLICES["target_centroid"]
    for horizon in (int(x) for x in horizons.split(",")):
        got, whole = [], []
        for seed in range(episodes):
            obs, _ = env.reset(seed=seed)
            for t in range(sc.max_steps):
                act = pol.act(env, obs)
                for a in act if t < horizon else ():
                    to = obs[a][cen]
                    if obs[a][FS] < 1 and np.hypot(*to) > 1e-9:
                        act[a] = (to / np.hypot(*to)).astype(np.float32)
                obs, *_ = env.step(act)
            m = env.metrics()
            got.append(m["connected_coverage"])
            whole.append(m["components"] == 1)
        limit = coverage_limit(sc.count, sc.coverage_radius, env.target.area)
        print(f"{scenario} rally for {horizon} steps: {100 * np.mean(got) / limit:.1f}% of the limit, "
              f"one group at the end in {np.mean(whole):.0%}")  # fmt: skip


def rallymix(mix: str, count: str, episodes: int = 3) -> None:
    """The default actor alone and with the rally opening (``learned``, ``learned-rally``) on ``count`` targets
    drawn from the training mix ``mix`` with a seed no run trained on, ``episodes`` each, as ``eval`` scores."""
    from agents.evaluate import evaluate

    rng, base, rows = np.random.default_rng(20261214), load("paper-exp1-n8"), []
    for k in range(int(count)):
        sc = wide_scenario(base, rng, **WIDE_MIXES[mix])
        r = [evaluate(sc, p, episodes=episodes, progress=False) for p in ("learned", "learned-rally")]
        rows.append([x["coverage_mean"] / x["limit"] for x in r])
        print(f"{k} n={sc.count} r={sc.coverage_radius:.3f} comm={sc.comm_range:.3f}: "
              f"{100 * rows[-1][0]:.1f}% -> {100 * rows[-1][1]:.1f}% of the limit")  # fmt: skip
    a = np.array(rows)
    print(f"{mix}, {count} targets: mean {100 * a[:, 0].mean():.1f}% -> {100 * a[:, 1].mean():.1f}%; "
          f"better by a point or more on {(a[:, 1] > a[:, 0] + 0.01).sum()}, worse on {(a[:, 1] < a[:, 0] - 0.01).sum()}; "
          f"at 90% or more {(a[:, 0] >= 0.9).sum()} -> {(a[:, 1] >= 0.9).sum()}")  # fmt: skip


def sixth(scenario: str, *actors: str, episodes: int = 5, steps: int = 60) -> None:
    """For six-action actors: the mean weight of the sixth action (the step toward the centroid or the meeting
    point) for UAVs whose group is short of the fleet and for the others, over the first ``steps`` of
    ``episodes`` seeded 0, 1, ..."""
    env = CoverageEnv(load(scenario), reward_path="exact")
    for actor in actors:
        pol, short, whole = LearnedPolicy.from_checkpoint(actor), [], []
        for seed in range(episodes):
            obs, _ = env.reset(seed=seed)
            for _ in range(steps):
                o = np.stack([obs[a] for a in env.agents])
                w = pol.weights(o)[:, -1]
                short.append(w[o[:, FS] < 1])
                whole.append(w[o[:, FS] >= 1])
                obs, *_ = env.step(pol.act(env, obs))
        s, w = np.concatenate(short), np.concatenate(whole)
        print(f"{actor}: sixth weight {s.mean() if len(s) else float('nan'):.3f} short of the fleet ({len(s)} UAV-steps), "
              f"{w.mean() if len(w) else float('nan'):.3f} whole ({len(w)})")  # fmt: skip


def whole(scenario: str, actor: str, episodes: int = 20) -> None:
    """A six-action actor as flown and with its sixth action withheld (``withhold_when_whole``) from UAVs
    whose group is the whole fleet, scored as ``eval`` scores (exact path, seeds 0, 1, ...): what the small
    weight it keeps on that step when whole costs."""
    import torch

    from agents.maddpg import withhold_when_whole

    sc, pol = load(scenario), LearnedPolicy.from_checkpoint(actor)
    env = CoverageEnv(sc, reward_path="exact")
    for withheld in (False, True):
        got = []
        for seed in range(int(episodes)):
            obs, _ = env.reset(seed=seed)
            for _ in range(sc.max_steps):
                names = [a for a in env.agents if a in obs]
                o = torch.from_numpy(np.stack([obs[a] for a in names]))
                with torch.no_grad():
                    logits = pol.actor(o)
                    thrust = pol.actor.thrust(o, withhold_when_whole(logits, o) if withheld else logits).numpy()
                obs, *_ = env.step({a: thrust[k] for k, a in enumerate(names)})
            got.append(env.metrics()["connected_coverage"])
        limit = coverage_limit(sc.count, sc.coverage_radius, env.target.area)
        print(f"{scenario}, sixth action {'withheld when whole' if withheld else 'as flown'}: "
              f"{100 * np.mean(got) / limit:.1f}% of the limit")  # fmt: skip


def _ascend(x: np.ndarray, share) -> tuple[np.ndarray, float]:
    """Coordinate ascent of ``share`` from ``x`` (flat coordinates): steps of 0.05 halved down to 1e-4."""
    v, step = share(x), 0.05
    while step > 1e-4:
        moved = False
        for i in range(x.size):
            for d in (step, -step):
                y = x.copy()
                y[i] += d
                if (w := share(y)) > v:
                    x, v, moved = y, w, True
        if not moved:
            step /= 2
    return x, v


def best(scenario: str, starts: int = 30, linked: bool = False) -> tuple[float, np.ndarray]:
    """The best placement of the swarm that coordinate ascent finds from ``starts`` random starts (seeded 0)
    on the target as placed at reset (seed 0), all UAVs taken as one group: what the limit, the disks'
    area over the target's, leaves out for a small swarm whose disks must overlap to fill the target.
    ``linked``: only the best-covered component counts (Eq. 6 at the scenario's comm range), and each start
    is a chain, every UAV within 0.9 comm ranges of the one before: the ceiling of a connected swarm."""
    sc = load(scenario)
    env = CoverageEnv(sc, reward_path="exact")
    env.reset(seed=0)
    target, r, rng = env.target, sc.coverage_radius, np.random.default_rng(0)
    x0, y0, x1, y1 = target.bounds
    comm = sc.comm_range if linked else np.inf

    def share(x: np.ndarray) -> float:
        return _best_component(x.reshape(-1, 2), target, r, comm)

    def start() -> np.ndarray:
        if not linked:
            return np.column_stack([rng.uniform(x0, x1, sc.count), rng.uniform(y0, y1, sc.count)]).ravel()
        pts = [np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])]
        for _ in range(sc.count - 1):
            turn = rng.uniform(0, 2 * np.pi)
            pts.append(pts[-1] + 0.9 * sc.comm_range * rng.uniform(0.3, 1.0) * np.array([np.cos(turn), np.sin(turn)]))
        return np.concatenate(pts)

    top, where = 0.0, None
    for _ in range(int(starts)):
        x, v = _ascend(start(), share)
        if v > top:
            top, where = v, x.reshape(-1, 2)
    limit = coverage_limit(sc.count, r, target.area)
    print(f"{scenario}: best {'linked ' if linked else ''}placement found covers {100 * top:.2f}% of the target, {100 * top / limit:.2f}% "
          f"of the limit ({100 * limit:.2f}%), at {np.round(where, 3).tolist()}")  # fmt: skip
    return top, where


def best_after(scenario: str, policy: str, actor: str | None = None, episodes: int = 5) -> float:
    """:func:`best`'s ascent (one group, any links) started from where ``policy`` ends each of ``episodes``
    episodes seeded 0, 1, ...: a ceiling never under the flights it starts from, and how far each flight's
    end is from a placement it can be improved to. The target must be fixed (the same at every reset)."""
    from agents.evaluate import run_episode
    from agents.policies import make_policy

    sc = load(scenario)
    env = CoverageEnv(sc, reward_path="exact")
    pol, r, top = make_policy(policy, env, None if actor in (None, "-") else actor, seed=0), sc.coverage_radius, 0.0
    for seed in range(int(episodes)):
        flown = run_episode(env, pol, seed)["coverage"]
        target = env.target
        x, v = _ascend(
            env.world.positions()[env.live_index].ravel(),
            lambda y, t=target: _best_component(y.reshape(-1, 2), t, r, np.inf),
        )
        limit = coverage_limit(len(env.live_index), r, target.area)
        top = max(top, v)
        print(f"{scenario} seed {seed}: {policy} ends at {100 * flown / limit:.2f}% of the limit, the ascent from there "
              f"{100 * v / limit:.2f}%, at {np.round(x.reshape(-1, 2), 3).tolist()}")  # fmt: skip
    return top


def ends(scenario: str, actor: str, episodes: int = 10) -> None:
    """How each episode seeded 0, 1, ... ends: the UAVs' fleet shares, the closest two UAVs' distance (bodies
    touch at twice the body radius), the sixth weights of a six-action actor and the connected coverage."""
    sc = load(scenario)
    env, pol = CoverageEnv(sc, reward_path="exact"), LearnedPolicy.from_checkpoint(actor)
    for seed in range(int(episodes)):
        obs, _ = env.reset(seed=seed)
        for _ in range(sc.max_steps):
            obs, *_ = env.step(pol.act(env, obs))
        o = np.stack([obs[a] for a in obs])  # the last observations: the episode is over, env.agents is empty
        pos = env.world.positions()
        gap = np.linalg.norm(pos[:, None] - pos[None], axis=-1)[np.triu_indices(len(pos), 1)].min()
        print(f"seed {seed}: fleet shares {np.round(o[:, FS].astype(float), 2).tolist()}, closest two {gap:.3f} apart, sixth "
              f"weights {np.round(pol.weights(o)[:, -1].astype(float), 2).tolist()}, coverage {env.metrics()['connected_coverage']:.3f}")  # fmt: skip


def stretch(scenario: str, policy: str, actor: str | None = None, episodes: int = 30) -> dict[str, float]:
    """How ``policy``'s ``episodes`` episodes (seeded 0, 1, ...) end: each disk's share on the target, and the
    longest link of the comm graph's minimum spanning tree as a share of the comm range. Prints the episodes
    with every disk wholly on the target (98% or more), with a disk at its edge, and with a disk mostly off
    it (under half), and the longest link's mean share in each kind of ending; then the mean distance from a
    UAV to its nearest neighbour at the end, in disk diameters (under 1: disks overlap), the collisions a
    step and the connected coverage's share of the limit."""
    from agents.evaluate import run_episode
    from agents.lloyd import longest_link
    from agents.policies import make_policy

    sc = load(scenario)
    env = CoverageEnv(sc, reward_path="exact")
    pol, r = make_policy(policy, env, None if actor in (None, "-") else actor, seed=0), sc.coverage_radius
    kinds: dict[str, list[float]] = {"in": [], "edge": [], "off": []}
    spacing, hits, share = [], [], []
    for seed in range(int(episodes)):
        res = run_episode(env, pol, seed)
        hits.append(res["collisions"])
        share.append(res["coverage"] / res["final_limit"])
        pos = env.world.positions()[env.live_index]
        gaps = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1)) + np.diag(np.full(len(pos), np.inf))
        spacing.append(gaps.min(axis=1).mean() / (2 * r) if len(pos) > 1 else np.nan)
        disks = shapely.buffer(shapely.points(pos), r, quad_segs=32)
        on = shapely.area(shapely.intersection(disks, env.target)) / shapely.area(disks)
        kinds["off" if on.min() < 0.5 else "edge" if on.min() < 0.98 else "in"].append(
            longest_link(pos) / sc.comm_range
        )
    out = {k: len(v) for k, v in kinds.items()}
    print(f"{scenario}, {policy}: " + "; ".join(
        f"{len(v)} of {episodes} {k} (longest link {100 * np.mean(v):.0f}% of the range)" if v else f"0 {k}"
        for k, v in kinds.items()))  # fmt: skip
    print(f"  nearest neighbour {np.mean(spacing):.2f} disk diameters, {np.mean(hits):.2f} "
          f"collisions a step, {100 * np.mean(share):.1f}% of the limit")  # fmt: skip
    return out


if __name__ == "__main__":
    command, *args = sys.argv[1:]
    {
        "pull": pull,
        "groups": groups,
        "margin": margin,
        "reads": reads,
        "rally": rally,
        "rallymix": rallymix,
        "sixth": sixth,
        "whole": whole,
        "best": best,
        "best-linked": lambda scenario, starts=30: best(scenario, starts, linked=True),
        "best-after": best_after,
        "ends": ends,
        "stretch": stretch,
    }[command](*args)
