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

import json
import signal
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.core.errors import UserError

from .config import TrainConfig
from .run_folder import check_log_file, check_out, clear_run, diverged, plot_curve, write_log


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
        check_log_file(log_path)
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
            ep = Episode.for_run(env, rng, m, cfg)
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
                        raise diverged("the critic loss", loss_q.item(), episode + 1, start)
                    diag["critic_grad_norm"] += optimizer_step(algo.critic_opt, algo.critic.parameters(), loss_q)
                    # actor loss (Eq. 11), with the demonstrations' BC term in the imitation recipe
                    q_pi, reg = actor_objective(algo, b)
                    if demo is None:
                        loss_pi = -q_pi + reg
                    else:
                        loss_pi = imitation.bc_actor_loss(algo.actor, q_pi, q, b.alive, demo, cfg.bc_alpha) + reg
                    if not torch.isfinite(loss_pi):
                        raise diverged("the actor loss", loss_pi.item(), episode + 1, start)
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
