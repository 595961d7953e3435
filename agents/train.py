"""``python main.py train``: MADDPG (Algorithm 3) on a mix of scenarios, as one loop.

:func:`train` reads top to bottom: check the settings and the output folder,
build the learner and the replay buffer (or restore them with ``--resume``),
optionally run the imitation recipe's warm start (``agents.imitation``),
then loop over episodes: pick a scenario (a shipped file or a random
free-form target), and at every step collect the shared actor's
Gumbel-softmax actions, store the joint transition, and every
``update_every`` steps sample a batch, take a critic step (Eq. 10), an actor
step (Eq. 11) and soft-update the target networks. Training uses the fast
(raster) reward path.

Files in the output folder: ``train_state.pt`` is the one consistent point
of a run (networks, optimizers, replay buffers, RNG states, episode counter
and the log rows, written atomically in one file); ``actor.pt``,
``log.csv``, ``learning_curve.png``, ``updates.csv`` and ``diagnostics.png``
(critic loss, Q against the returns earned, actor entropy, gradient norms,
collisions: ``agents.diagnostics``) and the ``actor_epN.pt`` snapshots are
written from it right after. A checkpoint is taken every
``checkpoint_every`` episodes, at the end of every tenth of the run, and on
SIGINT or SIGTERM (after the running episode), so a resumed run equals one
that was never interrupted.
"""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.core.errors import UserError

from .checkpoint import LOG_FIELDS
from .config import TrainConfig

#: files of a run in its output folder (``actor_epN.pt`` snapshots besides)
RUN_FILES = ("train_state.pt", "actor.pt", "log.csv", "learning_curve.png", "actor_warmstart.pt")
RUN_FILES += ("updates.csv", "diagnostics.png", "eval.csv")  # the learners' diagnostics and evaluations
#: the snapshots' files (MAPPO keeps a train state beside each actor)
SNAPSHOTS = ("actor_ep", "train_state_ep")


def _snapshots(out: Path) -> list[Path]:
    return sorted(p for prefix in SNAPSHOTS for p in out.glob(f"{prefix}*.pt"))


def _is_run_temporary(name: str) -> bool:
    """Whether ``name`` is a temporary file an atomic write of a run file left (``.STEM-XXXX.tmp.pt``)."""
    stem = name[1:].split("-", 1)[0]
    return stem in {Path(f).stem for f in RUN_FILES} or any(
        stem.startswith(prefix) and stem[len(prefix) :].isdigit() for prefix in SNAPSHOTS
    )


def write_log(path: Path, rows: list[dict[str, Any]], fields: tuple[str, ...] = LOG_FIELDS) -> None:
    from sandbox.files import atomic_write_bytes

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields)
    w.writeheader()
    w.writerows(rows)
    atomic_write_bytes(path, buf.getvalue().encode())


def plot_curve(path: Path, rows: list[dict[str, Any]], title: str, evals: list[dict[str, Any]] | None = None) -> None:
    """Learning curve: final connected coverage and mean reward per episode (smoothed).

    ``evals`` (rows of ``agents.curve_eval``) add the deterministic actor's
    coverage per evaluation scenario as markers.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sandbox.files import atomic_write_bytes

    ep = np.array([int(r["episode"]) for r in rows])
    cov = np.array([float(r["final_coverage"]) for r in rows]) * 100
    rew = np.array([float(r["mean_reward"]) for r in rows])
    win = max(1, min(200, len(rows) // 20))
    kernel = np.ones(win) / win
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.plot(ep, cov, color="#9ec5e8", lw=0.5, label="final connected coverage")
    ax2 = ax.twinx()
    if len(rows) >= win:
        ax.plot(ep[win - 1 :], np.convolve(cov, kernel, "valid"), color="#1f5fa8", lw=2, label=f"mean over {win}")
        ax2.plot(ep[win - 1 :], np.convolve(rew, kernel, "valid"), color="#d9822b", lw=1.5, label="mean reward (Eq. 9)")
    for label in sorted({r["scenario"] for r in evals or []}):
        pts = [(r["episode"], 100 * float(r["coverage"])) for r in evals or [] if r["scenario"] == label]
        ax.plot(*zip(*pts), marker="o", ms=3, lw=1, label=f"eval {label} (deterministic)")
    ax.set_xlabel("episode")
    ax.set_ylabel("connected coverage of the target (%)")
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


def check_out(out: Path, resume: bool, overwrite: bool) -> bool:
    """Refuse an output folder that cannot be written or holds a run this call would replace.

    Returns True when ``out`` holds a training state to resume from. Nothing is created or changed here.
    """
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {str(out)!r} is a file, not a folder")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise UserError(f"--out: cannot write in {str(probe)!r}: permission denied")
    if resume and overwrite:
        raise UserError("--overwrite: cannot be combined with --resume")
    held = [f for f in RUN_FILES if (out / f).exists()] + [p.name for p in _snapshots(out)]
    has_state = (out / "train_state.pt").exists()
    if held and not overwrite and not (resume and has_state):
        how = "--overwrite to replace it" if not has_state else "--resume to continue it or --overwrite to replace it"
        raise UserError(f"--out: {str(out)!r} already holds a run ({', '.join(held[:3])}); pass {how}")
    return resume and has_state


def clear_run(out: Path, overwrite: bool) -> None:
    """Remove temporary files left by a killed run, and with ``overwrite`` the old run's files."""
    if not out.is_dir():
        return
    for p in out.glob(".*.tmp*"):
        if p.is_file() and _is_run_temporary(p.name):
            p.unlink()
    if overwrite:
        for p in [out / f for f in RUN_FILES] + _snapshots(out):
            if p.is_file():
                p.unlink()


def _diverged(what: str, value: float, episode: int, saved: int) -> UserError:
    kept = f"the folder keeps the checkpoint of episode {saved}" if saved else "nothing was saved"
    return UserError(
        f"training diverged: {what} is {value} in episode {episode}; {kept} (lower --lr, or check --reward-scale)"
    )


def train(
    cfg: TrainConfig,
    out: Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    stop_after: int | None = None,
) -> dict[str, Any]:
    """Run MADDPG (with the imitation recipe when ``cfg.demo_episodes``); returns a summary.

    ``stop_after`` stops the run after that many episodes in all, saved as an
    interruption would be, so that ``resume=True`` continues it. The summary's
    ``signal`` is the number of the signal that stopped the run, or None.
    """
    import torch
    from tqdm import tqdm

    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    from . import checkpoint, imitation
    from .diagnostics import MADDPG_FIELDS, discounted_mean, plot_diagnostics
    from .maddpg import MADDPG, ReplayBuffer, actor_objective, critic_loss, optimizer_step
    from .rollout import Episode
    from .targets import random_scenario

    cfg.check()
    out = Path(out)
    found = check_out(out, resume, overwrite)
    scenarios = [load(s) for s in cfg.scenarios]
    for s in scenarios:
        if s.count > cfg.max_agents:
            raise UserError(
                f"{s.source}: agents.count: {s.count} UAVs, training supports at most {cfg.max_agents} (--max-agents)"
            )
    state_path, actor_path, log_path = out / "train_state.pt", out / "actor.pt", out / "log.csv"
    st = checkpoint.read_train_state(state_path) if found else None
    if st is not None:
        keys = ("hidden", "max_agents", "buffer_size", "demo_episodes", "dagger_rounds", "dagger_episodes")
        checkpoint.check_resumable(st, cfg, keys, state_path, out)
        _check_log_file(log_path)
    elif resume:
        print(f"{state_path} not found: starting a new run", file=sys.stderr)

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(cfg.seed)
    m = cfg.max_agents
    algo = MADDPG(m, cfg.hidden, cfg.lr)
    buffer = ReplayBuffer(cfg.buffer_size, m)
    demos = ReplayBuffer(cfg.demo_capacity(), m) if cfg.demo_capacity() else None
    start, rows, updates, total_steps, elapsed0, cpu0 = 0, [], [], 0, 0.0, 0.0
    if st is not None:
        try:
            algo.load_state(st["learner"])
            buffer.load_state(st["buffer"])
            if demos is not None:
                demos.load_state(st["demos"])
            rng.bit_generator.state = st["numpy_rng"]
            torch.set_rng_state(st["torch_rng"])
        except (KeyError, TypeError, ValueError, RuntimeError) as exc:
            raise UserError(f"{state_path}: does not fit this run's learner ({checkpoint._first_line(exc)})") from None
        start, rows, updates = st["episode"], list(st["log"]), list(st.get("updates", []))
        total_steps, elapsed0, cpu0 = int(st["total_steps"]), float(st["elapsed"]), float(st["cpu"])
    clear_run(out, overwrite)
    out.mkdir(parents=True, exist_ok=True)
    t0, c0 = time.perf_counter(), time.process_time()

    envs: dict[str, CoverageEnv] = {}
    base = scenarios[0] if scenarios else load(None)

    def pick_env() -> tuple[CoverageEnv, str]:
        if not scenarios or rng.random() < cfg.random_targets:
            return CoverageEnv(random_scenario(base, rng, m)), "random"
        k = int(rng.integers(len(scenarios)))
        label = Path(scenarios[k].source).stem
        if label not in envs:
            envs[label] = CoverageEnv(scenarios[k])
        return envs[label], label

    def save(episode: int) -> None:
        checkpoint.check_finite(algo.actor.state_dict(), "training diverged: the actor")
        wall, cpu = elapsed0 + time.perf_counter() - t0, cpu0 + time.process_time() - c0
        recent = rows[-200:]
        figures = {
            "episodes": episode,
            "recent_final_coverage": float(np.mean([r["final_coverage"] for r in recent])) if recent else 0.0,
            "recent_mean_reward": float(np.mean([r["mean_reward"] for r in recent])) if recent else 0.0,
            "wall_seconds": wall,
            "cpu_seconds": cpu,
            "env_steps": total_steps,
        }
        config = json.dumps(asdict(cfg))
        state = {
            "format": checkpoint.STATE_FORMAT,
            "format_version": checkpoint.STATE_VERSION,
            "learner_kind": checkpoint.LEARNER_KIND,
            "episode": episode,
            "total_steps": total_steps,
            "elapsed": wall,
            "cpu": cpu,
            "config": config,
            "learner": algo.state(),
            "buffer": buffer.state(),
            "demos": demos.state() if demos is not None else None,
            "numpy_rng": json.dumps(rng.bit_generator.state),
            "torch_rng": torch.get_rng_state(),
            "log": rows,
            "updates": updates,
        }
        checkpoint.save(state, state_path)  # the consistent point; everything below is derived from it
        meta = {"scenarios": [Path(s.source).name for s in scenarios], "config": config, "figures": figures}
        actor = checkpoint.actor_checkpoint(algo.actor, meta)
        checkpoint.save(actor, actor_path)
        write_log(log_path, rows)
        write_log(out / "updates.csv", updates, MADDPG_FIELDS)
        if rows:
            plot_curve(out / "learning_curve.png", rows, f"MADDPG on {len(scenarios)} scenario(s) + random targets")
        if updates:
            plot_diagnostics(out / "diagnostics.png", updates, "MADDPG: critic, actor and swarm over training")
        if episode in cfg.snapshots:
            checkpoint.save(actor, out / f"actor_ep{episode}.pt")

    caught, handlers = checkpoint.catch_stop_signals()
    try:
        if demos is not None and start == 0:
            if not imitation.warm_start(
                cfg, algo, buffer, demos, lambda: pick_env()[0], rng, progress, lambda: bool(caught)
            ):
                print(f"interrupted during the warm start: nothing saved in {out}", file=sys.stderr)
                return {"episodes": 0, "signal": caught[0], "out": str(out)}
            checkpoint.save(
                checkpoint.actor_checkpoint(algo.actor, {"warm_start": True, "teacher": cfg.teacher}),
                out / "actor_warmstart.pt",
            )
        marks = {-(-k * cfg.episodes // 10) for k in range(1, 11)}  # the end of every tenth of the run
        bar = tqdm(range(start, cfg.episodes), initial=start, total=cfg.episodes, disable=not progress, unit="ep")
        zeros = np.zeros(m, dtype=np.float32)
        for episode in bar:
            algo.set_lr(cfg.lr + (cfg.lr_final - cfg.lr) * episode / max(1, cfg.episodes - 1))
            env, label = pick_env()
            ep_start = time.perf_counter()
            ep = Episode(env, rng, m, cfg.failure_prob, cfg.reward, cfg.add_prob, cfg.gamma, cfg.pull, cfg.keep_links)
            diag = dict.fromkeys(MADDPG_FIELDS[1:], 0.0) | {"n": 0}
            while not ep.done:
                # collect: the shared actor's Gumbel-softmax weights for every live slot
                obs, alive = ep.observe()
                weights = np.zeros((m, 5), dtype=np.float32)
                weights[ep.idx] = algo.explore(obs[ep.idx], rng)
                rew, next_obs, next_alive = ep.step(weights)
                # store the joint transition
                buffer.add(obs, weights, rew, next_obs, alive, next_alive, zeros)
                total_steps += 1
                if len(buffer) < cfg.warmup or total_steps % cfg.update_every:
                    continue
                for _ in range(cfg.updates):
                    demo = demos.sample(cfg.batch_size, rng) if demos is not None and cfg.bc_alpha > 0 else None
                    # sample
                    b = buffer.sample(cfg.batch_size, rng)
                    # critic loss (Eq. 10) against the target networks, one critic step
                    loss_q, q = critic_loss(algo, b, cfg.gamma, cfg.reward_scale)
                    if not torch.isfinite(loss_q):
                        raise _diverged("the critic loss", loss_q.item(), episode + 1, start)
                    diag["critic_grad_norm"] += optimizer_step(algo.critic_opt, algo.critic.parameters(), loss_q)
                    # actor loss (Eq. 11), with the demonstrations' BC term in the imitation recipe
                    q_pi, reg = actor_objective(algo, b)
                    if demo is None:
                        loss_pi = -q_pi + reg
                    else:
                        loss_pi = imitation.bc_actor_loss(algo.actor, q_pi, q, b.alive, demo, cfg.bc_alpha) + reg
                    if not torch.isfinite(loss_pi):
                        raise _diverged("the actor loss", loss_pi.item(), episode + 1, start)
                    diag["actor_grad_norm"] += optimizer_step(algo.actor_opt, algo.actor.parameters(), loss_pi)
                    algo.actor_changed()
                    with torch.no_grad():  # what the run logs about this update (updates.csv)
                        logp = torch.log_softmax(algo.actor(b.obs), -1)
                        n_alive = b.alive.sum().clamp(min=1.0)
                        diag["entropy"] += float((-(logp.exp() * logp).sum(-1) * b.alive).sum() / n_alive)
                        diag["q_mean"] += float((q * b.alive).sum() / n_alive) / cfg.reward_scale
                    diag["critic_loss"] += loss_q.item()
                    diag["n"] += 1
                    # soft update of both target networks
                    algo.soft_update(cfg.tau)
            res = ep.summary()
            if diag["n"]:
                k = diag.pop("n")
                diag = {key: round(v / k, 6) for key, v in diag.items()}
                diag["return_mean"] = round(discounted_mean(ep.rewards, cfg.gamma), 4)
                diag["collisions_per_step"] = round(res["collisions"] / max(1, ep.t), 4)
                updates.append({"episode": episode + 1, **diag})
            rows.append(
                {
                    "episode": episode + 1,
                    "scenario": label,
                    "agents": len(env.possible_agents),
                    "mean_reward": round(res["mean_reward"], 4),
                    "final_coverage": round(res["final_coverage"], 5),
                    "total_coverage": round(res["total_coverage"], 5),
                    "collisions": int(res["collisions"]),
                    "components": int(res["components"]),
                    "seconds": round(time.perf_counter() - ep_start, 3),
                }
            )
            recent = rows[-100:]
            bar.set_postfix(cov=f"{100 * np.mean([r['final_coverage'] for r in recent]):.1f}%", refresh=False)
            done = episode + 1
            stopping = bool(caught) or (stop_after is not None and done >= stop_after and done < cfg.episodes)
            if done % cfg.checkpoint_every == 0 or done in cfg.snapshots or done in marks or stopping:
                save(done)
                start = done
            if stopping:
                bar.close()
                if caught:
                    name = signal.Signals(caught[0]).name
                    print(
                        f"interrupted by {name}: saved episode {done} to {out} (continue with --resume)",
                        file=sys.stderr,
                    )
                return {"episodes": done, "signal": caught[0] if caught else None, "out": str(out)}
        bar.close()
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
    wall, cpu = elapsed0 + time.perf_counter() - t0, cpu0 + time.process_time() - c0
    print(
        f"trained {cfg.episodes} episodes ({total_steps} env steps) in {wall / 60:.1f} min wall, "
        f"{cpu / 60:.1f} min CPU -> {actor_path}"
    )
    return {
        "episodes": cfg.episodes,
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "env_steps": total_steps,
        "out": str(out),
        "signal": None,
    }


def _check_log_file(path: Path) -> None:
    """A ``log.csv`` to be rebuilt on resume must be a training log (it is rewritten from the state)."""
    if not path.exists():
        return
    try:
        with open(path, newline="") as f:
            header = next(csv.reader(f), None)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise UserError(f"{path}: not a training log ({exc})") from None
    if header is None or tuple(header) != LOG_FIELDS:
        raise UserError(f"{path}: not a training log (expected the columns {', '.join(LOG_FIELDS)})")
