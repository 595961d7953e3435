"""``python main.py train --algo mappo``: MAPPO from scratch on a mix of scenarios, as one loop.

:func:`train_mappo` reads top to bottom like CleanRL's ``ppo.py``: check the
settings and the output folder, build the learner (or restore it with
``--resume``), then loop over rollouts. Each rollout picks ``envs``
scenarios (shipped files, or random targets with probability
``random_targets``), flies them in lockstep to the end of their episodes
with the shared actor sampling every live UAV's action
(:mod:`agents.vec_rollout`), computes GAE advantages and returns, updates
the value normalisation, and takes ``epochs`` passes of ``minibatches``
clipped-PPO steps over the rollout's frames (with ``symmetric``, the
policy's mean thrust is the actor's averaged over the square's eight
symmetries, as ``learned-sym`` flies it). No demonstrations and no
teacher (the checkpoints' ``meta`` say so), unless ``teacher_coef`` is set:
then the teacher labels the full swarms' states in the rollout and the
squared gap to its thrust joins the loss (``meta`` names the teacher); with
``anchor_coef``, the rows the teacher leaves are held to a frozen actor's thrust.

Files in the output folder are those of the MADDPG trainer
(``train_state.pt``, ``actor.pt``, ``log.csv``, ``learning_curve.png``,
``actor_epN.pt``) plus ``updates.csv`` (one row of learner diagnostics per
rollout), ``train_state_epN.pt`` beside each snapshot (what ``--warm-start``
reads, about 1 MB) and, with ``eval_every``, ``eval.csv``. Rollouts end exactly at the
checkpoint, snapshot and evaluation episodes, so ``--resume`` continues a
run as if it had never stopped.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.core.errors import UserError

from .config import TrainConfig
from .run_folder import check_log_file, check_out, clear_run, diverged, plot_curve, write_log

if TYPE_CHECKING:
    from sandbox.core.scenario import Scenario

#: columns of ``updates.csv``: one row per rollout
UPDATE_FIELDS = (
    "episode",
    "policy_loss",
    "value_loss",
    "entropy",
    "approx_kl",
    "clip_frac",
    "grad_norm",
    "teacher_loss",
    "anchor_loss",
    "explained_variance",
    "value_mean",
    "return_mean",
    "collisions_per_step",
    "rollout_steps_per_s",
    "updates_per_s",
)


def _boundaries(cfg: TrainConfig) -> list[int]:
    """The episodes a rollout must end at: checkpoints, tenths of the run, snapshots, evaluations, the end."""
    marks = {cfg.episodes} | {-(-k * cfg.episodes // 10) for k in range(1, 11)}
    marks |= set(range(cfg.checkpoint_every, cfg.episodes, cfg.checkpoint_every))
    marks |= {s for s in cfg.snapshots if 0 < s < cfg.episodes}
    if cfg.eval_every:
        marks |= set(range(cfg.eval_every, cfg.episodes, cfg.eval_every))
    return sorted(marks)


def train_mappo(
    cfg: TrainConfig,
    out: Path,
    resume: bool = False,
    overwrite: bool = False,
    progress: bool = True,
    stop_after: int | None = None,
) -> dict[str, Any]:
    """Run MAPPO from scratch; returns a summary (``signal``: the signal that stopped the run, or None)."""
    import torch
    from tqdm import tqdm

    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    from . import checkpoint
    from .curve_eval import EVAL_FIELDS, evaluate_actor
    from .lloyd import LloydPolicy
    from .mappo import MAPPO, Minibatch, explained_variance, gae, ppo_loss, thrust_gap
    from .rollout import MAX_ADDED, Episode
    from .symmetric import mean_thrust
    from .targets import WIDE_MIXES, random_scenario, wide_scenario
    from .vec_rollout import collect
    from .warm_start import warm_start

    cfg.check()
    anchor = checkpoint.load_actor(cfg.anchor)[0] if cfg.anchor_coef else None  # frozen: never in the optimiser
    out = Path(out)
    found = check_out(out, resume, overwrite)
    scenarios = [load(s) for s in cfg.scenarios]
    labels = [Path(s.source).stem for s in scenarios]
    state_path, actor_path, log_path = out / "train_state.pt", out / "actor.pt", out / "log.csv"
    st = checkpoint.read_train_state(state_path, checkpoint.MAPPO_KIND) if found else None
    if st is not None:
        checkpoint.check_resumable(
            st, cfg, ("hidden", "envs", "scenarios", "random_mix", "reward", "dist"), state_path, out
        )
        check_log_file(log_path)
    elif resume:
        print(f"{state_path} not found: starting a new run", file=sys.stderr)

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(1)
    rng = np.random.default_rng(cfg.seed)
    algo = MAPPO(cfg.hidden, cfg.lr, cfg.dist, cfg.std_max, cfg.actions, cfg.symmetric)
    done, rows, updates, evals, total_steps, elapsed0, cpu0 = 0, [], [], [], 0, 0.0, 0.0
    warm = warm_start(algo if st is None else None, cfg) if cfg.warm_start else None
    if st is not None:
        try:
            algo.load_state(st["learner"])
            rng.bit_generator.state = st["numpy_rng"]
            torch.set_rng_state(st["torch_rng"])
        except (KeyError, TypeError, ValueError, RuntimeError) as exc:
            raise UserError(f"{state_path}: does not fit this run's learner ({checkpoint._first_line(exc)})") from None
        done, rows = st["episode"], list(st["log"])
        updates, evals = list(st.get("updates", [])), list(st.get("evals", []))
        total_steps, elapsed0, cpu0 = int(st["total_steps"]), float(st["elapsed"]), float(st["cpu"])
    clear_run(out, overwrite)
    out.mkdir(parents=True, exist_ok=True)
    t0, c0 = time.perf_counter(), time.process_time()
    base = scenarios[0] if scenarios else load(None)
    eval_set = dict(zip(labels, scenarios)) if scenarios else {"default": base}
    envs: dict[tuple[str, int], CoverageEnv] = {}
    teacher = LloydPolicy(fine=cfg.teacher == "lloyd-fine") if cfg.teacher_coef else None

    def trained(s: Scenario) -> Scenario:
        """``s`` as the rollouts fly it: with ``--collision-discount``'s gamma_r, when one is given."""
        return s.with_changes(collision_discount=cfg.collision_discount) if cfg.collision_discount else s

    def pick_env(slot: int) -> tuple[CoverageEnv, str]:
        """A scenario for the rollout's env ``slot``: a shipped one (env cached) or a fresh random target."""
        if not scenarios or rng.random() < cfg.random_targets:
            if cfg.random_mix == "paper":
                s = random_scenario(base, rng, cfg.max_agents)
            else:
                s = wide_scenario(base, rng, **WIDE_MIXES[cfg.random_mix])
            return CoverageEnv(trained(s)), "random"
        k = int(rng.integers(len(scenarios)))
        if (labels[k], slot) not in envs:
            envs[(labels[k], slot)] = CoverageEnv(trained(scenarios[k]))
        return envs[(labels[k], slot)], labels[k]

    def save(episode: int) -> None:
        checkpoint.check_finite(algo.actor.state_dict(), "training diverged: the actor")
        wall, cpu = elapsed0 + time.perf_counter() - t0, cpu0 + time.process_time() - c0
        recent = rows[-200:]
        figures: dict[str, Any] = {
            "episodes": episode,
            "recent_final_coverage": float(np.mean([r["final_coverage"] for r in recent])) if recent else 0.0,
            "recent_mean_reward": float(np.mean([r["mean_reward"] for r in recent])) if recent else 0.0,
            "wall_seconds": wall,
            "cpu_seconds": cpu,
            "env_steps": total_steps,
        }
        last = [r for r in evals if r["episode"] == episode]
        if last:
            figures["eval"] = {r["scenario"]: {"coverage": r["coverage"], "of_limit": r["of_limit"]} for r in last}
        config = json.dumps(asdict(cfg))
        state = {
            "format": checkpoint.STATE_FORMAT,
            "format_version": checkpoint.STATE_VERSION,
            "learner_kind": checkpoint.MAPPO_KIND,
            "episode": episode,
            "total_steps": total_steps,
            "elapsed": wall,
            "cpu": cpu,
            "config": config,
            "learner": algo.state(),
            "numpy_rng": json.dumps(rng.bit_generator.state),
            "torch_rng": torch.get_rng_state(),
            "log": rows,
            "updates": updates,
            "evals": evals,
        }
        checkpoint.save(state, state_path)  # the consistent point; everything below is derived from it
        meta = {
            "algo": "mappo",
            "demo_episodes": 0,
            "teacher": cfg.teacher if cfg.teacher_coef else None,
            "anchor": str(cfg.anchor) if cfg.anchor_coef else None,
            "episodes": episode,
            "scenarios": [Path(s.source).name for s in scenarios],
            "mix": {
                "random_targets": cfg.random_targets,
                "random_mix": cfg.random_mix,
                "failures": cfg.failure_prob,
                "additions": cfg.add_prob,
                "links_kept": cfg.keep_links,
                "links_compact": cfg.compact_links,
                "symmetric": cfg.symmetric,
            },
            "reward": cfg.reward,
            "dist": cfg.dist,
            "warm_start": warm,
            "config": config,
            "figures": figures,
        }
        actor = checkpoint.actor_checkpoint(algo.actor, meta)
        checkpoint.save(actor, actor_path)
        write_log(log_path, rows)
        write_log(out / "updates.csv", updates, UPDATE_FIELDS)
        if evals:
            write_log(out / "eval.csv", evals, EVAL_FIELDS)
        if rows:
            extra = f" + {cfg.random_mix} random targets" if cfg.random_targets > 0 else ""
            src, start = Path(cfg.warm_start), "from scratch"
            if cfg.warm_start:  # an actor file by its name, a run's train state by its run's folder
                start = f"warm start from {src.name if warm and warm.get('actor_only') else src.parent.name}"
            where = "full swarms" if cfg.teacher_limit >= 1.0 else f"swarms of limit {cfg.teacher_limit:g}+"
            taught = f", {cfg.teacher}'s labels in {where}" if teacher is not None else ""
            title = f"MAPPO {start} ({cfg.reward} reward{taught}) on {len(scenarios)} scenario(s){extra}"
            plot_curve(out / "learning_curve.png", rows, title, evals)
        if episode in cfg.snapshots:  # the actor to fly, and the state a later run can --warm-start from
            checkpoint.save(actor, out / f"actor_ep{episode}.pt")
            checkpoint.save(state, out / f"train_state_ep{episode}.pt")

    caught, handlers = checkpoint.catch_stop_signals()
    if done == 0 and 0 in cfg.snapshots:
        checkpoint.save(checkpoint.actor_checkpoint(algo.actor, {"algo": "mappo", "episodes": 0}), out / "actor_ep0.pt")
    marks = _boundaries(cfg)
    bar = tqdm(total=cfg.episodes, initial=done, disable=not progress, unit="ep")
    try:
        while done < cfg.episodes:
            algo.set_lr(cfg.lr + (cfg.lr_final - cfg.lr) * done / max(1, cfg.episodes - 1))
            k = min(cfg.envs, next(b for b in marks if b > done) - done)
            # collect: k episodes in lockstep, every live UAV's action sampled from the shared actor
            t_roll = time.perf_counter()
            picked = [pick_env(e) for e in range(k)]
            m = max(env.scenario.count for env, _ in picked) + (MAX_ADDED if cfg.add_prob else 0)
            episodes = [Episode.for_run(env, rng, m, cfg) for env, _ in picked]
            roll = collect(episodes, algo.act, rng, teacher, cfg.teacher_limit)
            steps = sum(ep.t for ep in episodes)
            total_steps += steps
            roll_rate = steps / (time.perf_counter() - t_roll)
            # advantages: GAE on the scaled training rewards (Eq. 9, or the difference reward), bootstrapped at the time limit
            last_val = algo.values(roll.last_obs, roll.last_alive) * roll.last_alive
            rew = roll.rew * cfg.reward_scale
            adv, ret = gae(rew, roll.val, roll.alive, last_val, roll.last_alive, cfg.gamma, cfg.gae_lambda)
            live = roll.alive > 0
            algo.norm.update(torch.from_numpy(ret[live]))  # value normalisation: running moments of the targets
            # update: `epochs` passes of `minibatches` clipped-PPO steps over the rollout's frames
            frames = Minibatch(
                *(
                    torch.from_numpy(np.ascontiguousarray(x.reshape(-1, *x.shape[2:])))
                    for x in (roll.obs, roll.alive, roll.act, roll.logp, adv, ret, roll.val)
                )
            )
            # the pulls on the mean thrust, (log column, weight, target thrusts (T K, M, 2), rows (T K, M)): toward
            # the teacher's labels (DAgger's term), and on the rows it leaves toward the frozen anchor's thrusts
            guides = []
            free = frames.alive
            if roll.teach is not None:
                labelled = torch.from_numpy(roll.teach_mask.reshape(-1, roll.teach_mask.shape[2]))
                teach = torch.from_numpy(roll.teach.reshape(-1, *roll.teach.shape[2:]))
                guides.append(("teacher_loss", cfg.teacher_coef, teach, labelled))
                free = free * (1.0 - labelled)
            if anchor is not None:
                with torch.no_grad():
                    guides.append(
                        ("anchor_loss", cfg.anchor_coef, mean_thrust(anchor, frames.obs, cfg.symmetric), free)
                    )
            n_frames = len(frames.obs)
            size = max(1, n_frames // cfg.minibatches)
            t_upd, n_upd, parts_sum, grad_sum = time.perf_counter(), 0, {}, 0.0
            for _ in range(cfg.epochs):
                order = torch.from_numpy(rng.permutation(n_frames))
                for lo in range(0, n_frames - size + 1, size):
                    idx = order[lo : lo + size]
                    mu = algo.mean_thrust(frames.obs[idx]) if guides else None  # one forward for every pull
                    shared = mu if cfg.dist == "gaussian" else None  # and for the Gaussian's log-probabilities
                    loss, parts = ppo_loss(
                        algo, Minibatch(*(x[idx] for x in frames)), cfg.clip, cfg.ent_coef, cfg.vf_coef, shared
                    )
                    for key, weight, target, marked in guides:
                        gap = thrust_gap(mu, target[idx], marked[idx])
                        loss = loss + weight * gap
                        parts[key] = gap.item()
                    if not torch.isfinite(loss):
                        raise diverged("the MAPPO loss", loss.item(), done + k, done)
                    algo.opt.zero_grad()
                    loss.backward()
                    if done < cfg.value_warmup:  # value warm-up: the actor and its spread take no step
                        for param in (*algo.actor.parameters(), *algo.std.parameters()):
                            param.grad = None
                    grad = torch.nn.utils.clip_grad_norm_(algo.parameters(), 0.5)
                    algo.opt.step()
                    n_upd += 1
                    grad_sum += float(grad)
                    for key, v in parts.items():
                        parts_sum[key] = parts_sum.get(key, 0.0) + v
            upd_rate = n_upd / (time.perf_counter() - t_upd)
            per_episode = round((time.perf_counter() - t_roll) / k, 3)
            # log: one row per episode, one row of learner diagnostics per rollout
            for ep, (env, label) in zip(episodes, picked):
                res = ep.summary()
                row = {"episode": done + 1, "scenario": label, "agents": len(env.possible_agents)}
                row |= {key: round(res[key], 5) for key in ("mean_reward", "final_coverage", "total_coverage")}
                row |= {
                    "collisions": int(res["collisions"]),
                    "components": int(res["components"]),
                    "seconds": per_episode,
                }
                rows.append(row)
                done += 1
            updates.append(
                {
                    "episode": done,
                    **{key: round(v / max(1, n_upd), 6) for key, v in parts_sum.items()},
                    "grad_norm": round(grad_sum / max(1, n_upd), 5),
                    "explained_variance": round(explained_variance(roll.val[live], ret[live]), 4),
                    "value_mean": round(float(roll.val[live].mean()), 4),
                    "return_mean": round(float(ret[live].mean()), 4),
                    "collisions_per_step": round(sum(ep.collisions for ep in episodes) / max(1, steps), 4),
                    "rollout_steps_per_s": round(roll_rate, 1),
                    "updates_per_s": round(upd_rate, 2),
                }
            )
            bar.update(k)
            recent = rows[-100:]
            bar.set_postfix(cov=f"{100 * np.mean([r['final_coverage'] for r in recent]):.1f}%", refresh=False)
            if cfg.eval_every and (done % cfg.eval_every == 0 or done == cfg.episodes):
                evals.extend(evaluate_actor(algo.actor, eval_set, cfg.eval_episodes, done, cfg.symmetric))
            stopping = bool(caught) or (stop_after is not None and done >= stop_after and done < cfg.episodes)
            if done in marks or stopping:
                save(done)
            if stopping:
                bar.close()
                if caught:
                    name = signal.Signals(caught[0]).name
                    print(
                        f"interrupted by {name}: saved episode {done} to {out} (continue with --resume)",
                        file=sys.stderr,
                    )
                return {"episodes": done, "signal": caught[0] if caught else None, "out": str(out)}
    finally:
        bar.close()
        for s, h in handlers.items():
            signal.signal(s, h)
    wall, cpu = elapsed0 + time.perf_counter() - t0, cpu0 + time.process_time() - c0
    print(
        f"trained MAPPO {cfg.episodes} episodes ({total_steps} env steps) in {wall / 60:.1f} min wall, "
        f"{cpu / 60:.1f} min CPU -> {actor_path}"
    )
    return {"episodes": cfg.episodes, "wall_seconds": wall, "cpu_seconds": cpu, "env_steps": total_steps,
            "out": str(out), "signal": None}  # fmt: skip
