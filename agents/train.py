"""``python main.py train``: MADDPG (Algorithm 3) on a mix of scenarios.

Reads top to bottom: parse the settings, build the learner and the replay
buffer, then loop over episodes: pick a scenario (a shipped file or a random
free-form target), roll out the shared actor with Gumbel-softmax
exploration, store joint transitions, update every ``update_every`` steps,
log, and checkpoint atomically so ``--resume`` can continue after Ctrl-C.
Training uses the fast (raster) reward path.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.core.errors import UserError

LOG_FIELDS = (
    "episode",
    "scenario",
    "agents",
    "mean_reward",
    "final_coverage",
    "total_coverage",
    "collisions",
    "components",
    "seconds",
)


@dataclass
class TrainConfig:
    """Every knob of a run; the paper's settings (Section 3.2) are the defaults."""

    scenarios: list[str] = field(default_factory=list)
    episodes: int = 10000
    seed: int = 0
    hidden: tuple[int, ...] = (64, 64)
    gamma: float = 0.95
    lr: float = 0.01
    batch_size: int = 1024
    tau: float = 0.01
    reward_scale: float = 0.01
    buffer_size: int = 100_000
    warmup: int = 10_000
    update_every: int = 100
    updates: int = 1
    max_agents: int = 8
    random_targets: float = 0.5
    failure_prob: float = 0.2
    checkpoint_every: int = 250
    snapshots: tuple[int, ...] = (1000, 2000, 5000)
    lr_final: float = 0.001
    demo_episodes: int = 0
    teacher: str = "lloyd"
    bc_steps: int = 0
    bc_alpha: float = 0.0
    bc_lr: float = 0.003
    dagger_rounds: int = 0
    dagger_episodes: int = 30


# -- random free-form targets ----------------------------------------------------


def random_target(rng: np.random.Generator) -> tuple[list[list[float]], list[list[list[float]]]]:
    """A random free-form target: star-shaped or a union of rectangles, sometimes with a hole.

    Area between 0.3 and 1.0 plane units^2, so 4-8 UAVs face both targets
    they can fill and ones too large to fill. Centred on its centroid.
    """
    import shapely

    for _ in range(100):
        ring = _random_blocks(rng) if rng.random() < 0.5 else _random_star(rng)
        if ring is None:
            continue
        poly = shapely.Polygon(ring)
        area = rng.uniform(0.3, 1.0)
        ring = ring * math.sqrt(area / poly.area)
        poly = shapely.Polygon(ring)
        c = np.array(poly.centroid.coords[0])
        ring = ring - c
        poly = shapely.Polygon(ring)
        if 2 * np.max(np.hypot(*ring.T)) > 1.9:  # must fit the 2x2 world at any rotation
            continue
        holes: list[list[list[float]]] = []
        if rng.random() < 0.25:
            hr = rng.uniform(0.08, 0.18)
            hole = hr * np.stack([np.cos(np.arange(8) * np.pi / 4), np.sin(np.arange(8) * np.pi / 4)], axis=1)
            hole = hole + rng.uniform(-0.2, 0.2, size=2)
            if poly.buffer(-0.02).contains(shapely.Polygon(hole)):
                holes = [hole.round(4).tolist()]
        out = ring.round(4).tolist()
        if not shapely.Polygon(out, holes).is_valid:  # rounding can make a thin part self-intersect
            continue
        return out, holes
    return [[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]], []


def _random_blocks(rng: np.random.Generator) -> np.ndarray | None:
    """The union of 2-3 overlapping random rectangles: L, T, U and Z shapes."""
    import shapely

    boxes = []
    x, y = 0.0, 0.0
    for _ in range(int(rng.integers(2, 4))):
        w, h = rng.uniform(0.2, 0.9, size=2)
        boxes.append(shapely.box(x - w / 2, y - h / 2, x + w / 2, y + h / 2))
        x, y = x + rng.uniform(-0.45, 0.45), y + rng.uniform(-0.45, 0.45)
    shape = shapely.union_all(boxes)
    if shape.geom_type != "Polygon" or len(shape.interiors) or shape.area < 1e-3:
        return None
    shape = shapely.simplify(shape, 0.0)
    return np.array(shape.exterior.coords[:-1])


def _random_star(rng: np.random.Generator) -> np.ndarray | None:
    """A random star-shaped (often concave) polygon around the origin."""
    import shapely

    k = int(rng.integers(4, 11))
    ang = np.sort(rng.uniform(0, 2 * np.pi, size=k))
    if np.max(np.diff(np.concatenate([ang, [ang[0] + 2 * np.pi]]))) > 2.2:
        return None
    rad = rng.uniform(0.45, 1.0, size=k)
    ring = np.stack([rad * np.cos(ang), rad * np.sin(ang)], axis=1)
    poly = shapely.Polygon(ring)
    if not poly.is_valid or poly.area < 1e-3:
        return None
    return ring


def random_scenario(base: Any, rng: np.random.Generator, max_agents: int) -> Any:
    ring, holes = random_target(rng)
    return base.with_changes(
        name="random free-form target",
        target=tuple(tuple(p) for p in ring),
        holes=tuple(tuple(tuple(p) for p in h) for h in holes),
        count=int(rng.integers(4, max_agents + 1)),
        comm_range=float(rng.choice([0.35, 0.5, 0.5, 1.0])),
        placement="random",
        rotation="random",
        spawn="random",
        events=(),
        source="<random target>",
    )


# -- logging and checkpoint files -------------------------------------------------------


def write_log(path: Path, rows: list[dict[str, Any]]) -> None:
    from .maddpg import atomic_write_bytes

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=LOG_FIELDS)
    w.writeheader()
    w.writerows(rows)
    atomic_write_bytes(path, buf.getvalue().encode())


def read_log(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def plot_curve(path: Path, rows: list[dict[str, Any]], title: str) -> None:
    """Learning curve: final connected coverage and mean reward per episode (smoothed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .maddpg import atomic_write_bytes

    ep = np.array([int(r["episode"]) for r in rows])
    cov = np.array([float(r["final_coverage"]) for r in rows]) * 100
    rew = np.array([float(r["mean_reward"]) for r in rows])
    win = max(1, min(200, len(rows) // 20))
    smooth = lambda v: np.convolve(v, np.ones(win) / win, mode="valid")  # noqa: E731
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.plot(ep, cov, color="#9ec5e8", lw=0.5, label="final connected coverage")
    if len(rows) >= win:
        ax.plot(ep[win - 1 :], smooth(cov), color="#1f5fa8", lw=2, label=f"mean over {win} episodes")
    ax.set_xlabel("episode")
    ax.set_ylabel("connected coverage of the target (%)")
    ax2 = ax.twinx()
    if len(rows) >= win:
        ax2.plot(ep[win - 1 :], smooth(rew), color="#d9822b", lw=1.5, label="mean reward (Eq. 9)")
    ax2.set_ylabel("mean reward per UAV-step")
    ax.set_title(title)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


# -- the training loop ------------------------------------------------------------------------


def thrust_to_weights(thrust: np.ndarray) -> np.ndarray:
    """Inverse of :func:`agents.maddpg.soft_to_thrust` for |x| + |y| <= 1:
    five-way weights (north, west, south, east, stay) summing to 1."""
    t = np.asarray(thrust, dtype=np.float32).reshape(-1, 2)
    w = np.zeros((len(t), 5), dtype=np.float32)
    w[:, 0], w[:, 2] = np.maximum(t[:, 1], 0), np.maximum(-t[:, 1], 0)
    w[:, 3], w[:, 1] = np.maximum(t[:, 0], 0), np.maximum(-t[:, 0], 0)
    total = w[:, :4].sum(1)
    over = total > 1
    w[over, :4] /= total[over, None]
    w[:, 4] = 1.0 - w[:, :4].sum(1)
    return w


def teacher_weights(actions: dict[str, Any], names: list[str]) -> np.ndarray:
    """A policy's actions (indices or thrust vectors) as five-way weights."""
    rows = []
    for a in names:
        act = actions[a]
        if np.ndim(act) == 0:
            rows.append(np.eye(5, dtype=np.float32)[int(act)])
        else:
            rows.append(thrust_to_weights(act)[0])
    return np.stack(rows) if rows else np.zeros((0, 5), dtype=np.float32)


def run_episode(
    env: Any, choose: Any, rng: np.random.Generator, m: int, failure_prob: float, store: Any = None, on_step: Any = None
) -> dict[str, Any]:
    """Roll out one episode; ``choose(obs_rows, env, obs_dict) -> (M_live, 5) weights``.

    Each joint transition goes to ``store(obs, weights, rew, next_obs, alive,
    next_alive, done)`` with agents in fixed slots ``uav_i -> i``. With
    probability ``failure_prob`` some UAVs are killed at a random step
    (failure injection during training).
    """
    from .maddpg import soft_to_thrust

    n = len(env.possible_agents)
    obs_d, _ = env.reset(seed=int(rng.integers(2**31)))
    kill_step = int(rng.integers(20, 130)) if (rng.random() < failure_prob and n > 2) else -1
    size = next(iter(obs_d.values())).shape[0]
    rewards, collisions = [], 0
    zeros = np.zeros(m, dtype=np.float32)
    for t in range(env.scenario.max_steps):
        if t == kill_step:
            for v in rng.choice(n, size=int(rng.integers(1, max(2, n // 3) + 1)), replace=False):
                env.kill(f"uav_{v}")
            obs_d = env.observe_all()
        names = [a for a in env.agents if a in obs_d]
        idx = np.array([int(a[4:]) for a in names], dtype=np.int64)
        obs = np.zeros((m, size), dtype=np.float32)
        alive = np.zeros(m, dtype=np.float32)
        if len(idx):
            obs[idx] = np.stack([obs_d[a] for a in names])
            alive[idx] = 1.0
        weights = np.zeros((m, 5), dtype=np.float32)
        weights[idx] = choose(obs[idx], env, obs_d)
        thrust = soft_to_thrust(weights)
        next_d, rew_d, term_d, _, _ = env.step({f"uav_{i}": thrust[i] for i in idx})
        next_obs = np.zeros_like(obs)
        rew = np.zeros(m, dtype=np.float32)
        next_alive = np.zeros(m, dtype=np.float32)
        for i, a in zip(idx.tolist(), names):
            rew[i] = rew_d[a]
            if not term_d[a]:
                next_obs[i], next_alive[i] = next_d[a], 1.0
        if store is not None:
            store(obs, weights, rew, next_obs, alive, next_alive, zeros)
        rewards.append(float(rew[idx].mean()) if len(idx) else 0.0)
        collisions += env.metrics()["collisions"]
        obs_d = next_d
        if on_step is not None:
            on_step()
    met = env.metrics()
    return {
        "mean_reward": float(np.mean(rewards)),
        "final_coverage": met["connected_coverage"],
        "total_coverage": met["total_coverage"],
        "collisions": collisions,
        "components": met["components"],
    }


def train(cfg: TrainConfig, out: Path, resume: bool = False, progress: bool = True) -> dict[str, Any]:
    """Run MADDPG; returns a summary. Files in ``out``: actor.pt, train_state.pt, log.csv, learning_curve.png."""
    import torch
    from tqdm import tqdm

    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    from .maddpg import MADDPG, LearnedPolicy, ReplayBuffer, actor_checkpoint, atomic_torch_save, safe_load

    if cfg.episodes < 1:
        raise UserError(f"--episodes: must be at least 1, got {cfg.episodes}")
    scenarios = [load(s) for s in cfg.scenarios]
    for s in scenarios:
        if s.count > cfg.max_agents:
            raise UserError(
                f"{s.source}: agents.count: {s.count} UAVs, training supports at most {cfg.max_agents} (--max-agents)"
            )
    out.mkdir(parents=True, exist_ok=True)
    state_path, actor_path, log_path = out / "train_state.pt", out / "actor.pt", out / "log.csv"

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(cfg.seed)
    algo = MADDPG(cfg.max_agents, cfg.hidden, cfg.lr, cfg.gamma, cfg.tau, cfg.reward_scale, bc_alpha=cfg.bc_alpha)
    start_episode, rows, total_steps, elapsed0, cpu0 = 0, [], 0, 0.0, 0.0
    if resume and state_path.exists():
        st = safe_load(state_path, "training state")
        if not isinstance(st, dict) or st.get("format") != "ddmdac-train-state":
            raise UserError(f"{state_path}: format: not a DDMDAC training state")
        saved = json.loads(st["config"])
        for key in ("hidden", "max_agents"):
            if list(np.atleast_1d(saved[key])) != list(np.atleast_1d(getattr(cfg, key))):
                raise UserError(
                    f"{state_path}: {key}: saved run used {saved[key]}, this run asks for {getattr(cfg, key)}"
                )
        algo.load_state(st["learner"])
        rng.bit_generator.state = json.loads(st["numpy_rng"])
        torch.set_rng_state(st["torch_rng"])
        start_episode, total_steps, elapsed0 = int(st["episode"]), int(st["total_steps"]), float(st["elapsed"])
        cpu0 = float(st.get("cpu", 0.0))
        rows = read_log(log_path)[:start_episode]
    elif resume:
        print(f"{state_path} not found: starting a new run")

    buffer = ReplayBuffer(cfg.buffer_size, cfg.max_agents)
    demo_capacity = (cfg.demo_episodes + cfg.dagger_rounds * cfg.dagger_episodes) * 150
    demos = ReplayBuffer(max(1, demo_capacity), cfg.max_agents) if cfg.demo_episodes else None
    envs: dict[str, CoverageEnv] = {}
    base = scenarios[0] if scenarios else load(None)
    m = cfg.max_agents

    def pick_env() -> tuple[CoverageEnv, str]:
        if not scenarios or rng.random() < cfg.random_targets:
            return CoverageEnv(random_scenario(base, rng, m)), "random"
        k = int(rng.integers(len(scenarios)))
        label = Path(scenarios[k].source).stem
        if label not in envs:
            envs[label] = CoverageEnv(scenarios[k])
        return envs[label], label

    def save(episode: int) -> None:
        recent = rows[-200:]
        figures = {
            "episodes": episode,
            "recent_final_coverage": float(np.mean([float(r["final_coverage"]) for r in recent])) if recent else 0.0,
            "recent_mean_reward": float(np.mean([float(r["mean_reward"]) for r in recent])) if recent else 0.0,
            "wall_seconds": elapsed0 + time.perf_counter() - t0,
            "cpu_seconds": cpu0 + time.process_time() - c0,
            "env_steps": total_steps,
        }
        meta = {
            "scenarios": [Path(s.source).name for s in scenarios],
            "random_targets": cfg.random_targets,
            "config": json.dumps(asdict(cfg)),
            "figures": figures,
        }
        atomic_torch_save(actor_checkpoint(algo.actor, meta), actor_path)
        atomic_torch_save(
            {
                "format": "ddmdac-train-state",
                "format_version": 1,
                "episode": episode,
                "total_steps": total_steps,
                "elapsed": figures["wall_seconds"],
                "cpu": figures["cpu_seconds"],
                "config": json.dumps(asdict(cfg)),
                "learner": algo.state(),
                "numpy_rng": json.dumps(rng.bit_generator.state),
                "torch_rng": torch.get_rng_state(),
            },
            state_path,
        )
        write_log(log_path, rows)
        if rows:
            plot_curve(out / "learning_curve.png", rows, f"MADDPG on {len(scenarios)} scenario(s) + random targets")
        if episode in cfg.snapshots:
            atomic_torch_save(actor_checkpoint(algo.actor, meta), out / f"actor_ep{episode}.pt")

    t0, c0 = time.perf_counter(), time.process_time()
    # Demonstrations (optional, off by default): a teacher policy's episodes seed the replay
    # buffer and a demo buffer; the actor is warm-started by behaviour cloning and the critic
    # by policy evaluation, then MADDPG runs with a BC term on demo samples (DDPGfD / TD3+BC).
    # The demo buffer is not saved in train_state.pt (hundreds of MB): on --resume the
    # teacher's episodes are collected again, the warm start is not repeated.
    if demos is not None:
        from .policies import make_policy

        def add_both(*tr: np.ndarray) -> None:
            buffer.add(*tr)
            demos.add(*tr)

        for _ in tqdm(range(cfg.demo_episodes), disable=not progress, desc="demos", unit="ep"):
            env, _ = pick_env()
            teacher = make_policy(cfg.teacher, env)
            teacher.reset(env)
            run_episode(
                env,
                lambda o, e, d: teacher_weights(teacher.act(e, d), [a for a in e.agents if a in d]),
                rng,
                m,
                cfg.failure_prob,
                store=add_both if start_episode == 0 else demos.add,
            )
    if demos is not None and start_episode == 0:
        for g in algo.actor_opt.param_groups:
            g["lr"] = cfg.bc_lr
        for _ in tqdm(range(cfg.bc_steps), disable=not progress, desc="warm start", unit="step"):
            algo.behaviour_clone(demos.sample(cfg.batch_size, rng))
        # DAgger rounds: the student flies, the teacher labels the states it visits
        for _ in tqdm(range(cfg.dagger_rounds), disable=not progress, desc="dagger", unit="round"):
            for _ in range(cfg.dagger_episodes):
                env, _ = pick_env()
                teacher = make_policy(cfg.teacher, env)
                teacher.reset(env)
                student = LearnedPolicy(algo.actor)
                label = np.zeros((m, 5), dtype=np.float32)

                def choose(o: np.ndarray, e: Any, d: dict) -> np.ndarray:
                    names = [a for a in e.agents if a in d]
                    label[:] = 0.0
                    label[[int(a[4:]) for a in names]] = teacher_weights(teacher.act(e, d), names)
                    return student.weights(o)

                def store(obs: np.ndarray, w: np.ndarray, *rest: np.ndarray) -> None:
                    buffer.add(obs, w, *rest)
                    demos.add(obs, label, *rest)

                run_episode(env, choose, rng, m, cfg.failure_prob, store=store)
            for _ in range(cfg.bc_steps // 2):
                algo.behaviour_clone(demos.sample(cfg.batch_size, rng))
        for _ in range(cfg.bc_steps):
            algo.update(buffer.sample(cfg.batch_size, rng), actor=False)
        atomic_torch_save(
            actor_checkpoint(
                algo.actor, {"warm_start": True, "teacher": cfg.teacher, "demo_episodes": cfg.demo_episodes}
            ),
            out / "actor_warmstart.pt",
        )
    bar = tqdm(
        range(start_episode, cfg.episodes),
        initial=start_episode,
        total=cfg.episodes,
        disable=not progress,
        unit="ep",
        dynamic_ncols=True,
    )

    def after_step() -> None:
        nonlocal total_steps
        total_steps += 1
        if len(buffer) >= cfg.warmup and total_steps % cfg.update_every == 0:
            for _ in range(cfg.updates):
                demo_batch = demos.sample(cfg.batch_size, rng) if demos is not None and cfg.bc_alpha > 0 else None
                algo.update(buffer.sample(cfg.batch_size, rng), demo=demo_batch)

    try:
        for episode in bar:
            frac = episode / max(1, cfg.episodes - 1)  # linear learning-rate decay lr -> lr_final
            for opt in (algo.actor_opt, algo.critic_opt):
                for g in opt.param_groups:
                    g["lr"] = cfg.lr + (cfg.lr_final - cfg.lr) * frac
            env, label = pick_env()
            ep_start = time.perf_counter()
            res = run_episode(
                env,
                lambda o, e, d: algo.explore(o, rng),
                rng,
                m,
                cfg.failure_prob,
                store=buffer.add,
                on_step=after_step,
            )
            rows.append(
                {
                    "episode": episode + 1,
                    "scenario": label,
                    "agents": len(env.possible_agents),
                    "mean_reward": round(res["mean_reward"], 4),
                    "final_coverage": round(res["final_coverage"], 5),
                    "total_coverage": round(res["total_coverage"], 5),
                    "collisions": res["collisions"],
                    "components": res["components"],
                    "seconds": round(time.perf_counter() - ep_start, 3),
                }
            )
            recent = rows[-100:]
            bar.set_postfix(
                cov=f"{100 * np.mean([float(r['final_coverage']) for r in recent]):.1f}%",
                rew=f"{np.mean([float(r['mean_reward']) for r in recent]):.1f}",
                refresh=False,
            )
            if (episode + 1) % cfg.checkpoint_every == 0 or (episode + 1) in cfg.snapshots:
                save(episode + 1)
    except KeyboardInterrupt:
        bar.close()
        save(len(rows))
        print(f"interrupted: saved episode {len(rows)} to {out} (resume with --resume)")
        raise
    bar.close()
    save(cfg.episodes)
    wall = elapsed0 + time.perf_counter() - t0
    cpu = cpu0 + time.process_time() - c0
    summary = {
        "episodes": cfg.episodes,
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "env_steps": total_steps,
        "out": str(out),
    }
    print(
        f"trained {cfg.episodes} episodes ({total_steps} env steps) in {wall / 60:.1f} min wall, "
        f"{cpu / 60:.1f} min CPU -> {actor_path}"
    )
    return summary


# -- CLI -----------------------------------------------------------------------------------------


def configure_train(p: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario files or shipped names to mix")
    p.add_argument("--episodes", type=int, default=d.episodes)
    p.add_argument("--out", type=Path, required=True, help="output directory (checkpoints, log.csv, curve)")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--resume", action="store_true", help="continue from OUT/train_state.pt")
    p.add_argument("--batch-size", type=int, default=d.batch_size)
    p.add_argument("--lr", type=float, default=d.lr)
    p.add_argument("--lr-final", type=float, default=d.lr_final)
    p.add_argument("--gamma", type=float, default=d.gamma)
    p.add_argument("--hidden", type=int, nargs="+", default=list(d.hidden))
    p.add_argument("--tau", type=float, default=d.tau)
    p.add_argument("--buffer-size", type=int, default=d.buffer_size)
    p.add_argument("--warmup", type=int, default=d.warmup, help="transitions collected before updates start")
    p.add_argument("--update-every", type=int, default=d.update_every, help="env steps between updates")
    p.add_argument("--updates", type=int, default=d.updates, help="gradient steps per update")
    p.add_argument("--reward-scale", type=float, default=d.reward_scale)
    p.add_argument(
        "--random-targets",
        type=float,
        default=d.random_targets,
        help="fraction of episodes on a random free-form target (default 0.5)",
    )
    p.add_argument(
        "--failure-prob",
        type=float,
        default=d.failure_prob,
        help="fraction of episodes in which some UAVs are killed mid-run",
    )
    p.add_argument("--max-agents", type=int, default=d.max_agents)
    p.add_argument("--checkpoint-every", type=int, default=d.checkpoint_every)
    p.add_argument(
        "--demo-episodes",
        type=int,
        default=d.demo_episodes,
        help="teacher episodes that seed the replay buffer (0: plain MADDPG)",
    )
    p.add_argument("--teacher", default=d.teacher, help="policy that plays the demonstrations (default lloyd)")
    p.add_argument("--bc-steps", type=int, default=d.bc_steps, help="behaviour-cloning warm-start steps")
    p.add_argument(
        "--bc-alpha",
        type=float,
        default=d.bc_alpha,
        help="weight of Q against the BC term in the actor loss (0: no BC term)",
    )
    p.add_argument("--bc-lr", type=float, default=d.bc_lr, help="learning rate of the warm start")
    p.add_argument(
        "--dagger-rounds",
        type=int,
        default=d.dagger_rounds,
        help="rounds in which the teacher labels the warm-started actor's own states",
    )
    p.add_argument("--dagger-episodes", type=int, default=d.dagger_episodes, help="episodes per DAgger round")
    p.add_argument("--no-progress", action="store_true")


def run_train(args: argparse.Namespace) -> int:
    for name in ("episodes", "batch_size", "buffer_size", "update_every", "updates", "max_agents", "checkpoint_every"):
        if getattr(args, name) < 1:
            raise UserError(f"--{name.replace('_', '-')}: must be at least 1, got {getattr(args, name)}")
    for name in ("random_targets", "failure_prob"):
        if not 0.0 <= getattr(args, name) <= 1.0:
            raise UserError(f"--{name.replace('_', '-')}: must be between 0 and 1, got {getattr(args, name)}")
    if args.max_agents < 2:
        raise UserError(f"--max-agents: must be at least 2, got {args.max_agents}")
    from dataclasses import fields

    # every TrainConfig field has a CLI option of the same name except snapshots (fixed)
    opts = {f.name: getattr(args, f.name) for f in fields(TrainConfig) if hasattr(args, f.name)}
    cfg = TrainConfig(**{**opts, "scenarios": list(args.scenarios), "hidden": tuple(args.hidden)})
    try:
        train(cfg, args.out, resume=args.resume, progress=not args.no_progress)
    except KeyboardInterrupt:
        return 130
    return 0
