"""``train --bench``: the speed of each learner's rollout (env steps/s) and of its updates (gradient steps/s).

Short timed runs on one scenario with the run's settings (network widths,
batch size, rollout width), one torch thread, as training uses.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .config import TrainConfig


def _timed(fn: Any, min_seconds: float) -> tuple[int, float]:
    """Call ``fn`` until ``min_seconds`` have passed; returns (sum of what it returned, seconds)."""
    t0, count = time.perf_counter(), 0
    while True:
        count += fn()
        dt = time.perf_counter() - t0
        if dt >= min_seconds:
            return count, dt


def bench_learners(cfg: TrainConfig, seconds: float = 3.0, widths: tuple[int, ...] = (1, 8, 32)) -> dict[str, float]:
    """Print and return env-steps/s of both rollouts and updates/s of both learners."""
    import torch

    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    from .maddpg import MADDPG, ReplayBuffer, actor_objective, critic_loss, optimizer_step
    from .mappo import MAPPO, Minibatch, gae, ppo_loss
    from .rollout import Episode
    from .vec_rollout import collect

    torch.set_num_threads(1)
    scenario = load(cfg.scenarios[0] if cfg.scenarios else "paper-exp1-n8")
    m = scenario.count
    rng = np.random.default_rng(0)
    out: dict[str, float] = {}
    print(f"{scenario.name}: {m} UAVs, {scenario.max_steps} steps per episode, hidden {list(cfg.hidden)}")

    # MADDPG: one env, the numpy actor's Gumbel-softmax per step (the trainer's collection)
    maddpg = MADDPG(m, cfg.hidden, 0.01)
    buffer = ReplayBuffer(20_000, m)
    env = CoverageEnv(scenario)

    def maddpg_episode() -> int:
        ep = Episode(env, rng, m, 0.0)
        while not ep.done:
            obs, alive = ep.observe()
            w = np.zeros((m, 5), dtype=np.float32)
            w[ep.idx] = maddpg.explore(obs[ep.idx], rng)
            rew, nxt, nalive = ep.step(w)
            buffer.add(obs, w, rew, nxt, alive, nalive, np.zeros(m, dtype=np.float32))
        return ep.t

    n, dt = _timed(maddpg_episode, seconds)
    out["maddpg_rollout_steps_per_s"] = n / dt

    def maddpg_update() -> int:
        b = buffer.sample(cfg.batch_size, rng)
        loss_q, _ = critic_loss(maddpg, b, cfg.gamma, cfg.reward_scale)
        optimizer_step(maddpg.critic_opt, maddpg.critic.parameters(), loss_q)
        q_pi, reg = actor_objective(maddpg, b)
        optimizer_step(maddpg.actor_opt, maddpg.actor.parameters(), -q_pi + reg)
        maddpg.actor_changed()
        maddpg.soft_update(cfg.tau)
        return 1

    n, dt = _timed(maddpg_update, seconds)
    out["maddpg_updates_per_s"] = n / dt
    print(f"MADDPG  rollout {out['maddpg_rollout_steps_per_s']:8.0f} env-steps/s (1 env)")
    print(
        f"MADDPG  updates {out['maddpg_updates_per_s']:8.1f} /s (critic + actor + soft update, batch {cfg.batch_size})"
    )

    # MAPPO: k envs in lockstep, the torch actor and value once per step for all of them
    mappo = MAPPO(cfg.hidden, cfg.lr, cfg.dist)
    envs = [CoverageEnv(scenario) for _ in range(max(widths))]
    roll = None
    for k in widths:

        def mappo_rollout(k: int = k) -> int:
            nonlocal roll
            roll = collect([Episode(envs[e], rng, m, 0.0) for e in range(k)], mappo.act, rng)
            return k * scenario.max_steps

        n, dt = _timed(mappo_rollout, seconds)
        out[f"mappo_rollout_steps_per_s_k{k}"] = n / dt
        print(f"MAPPO   rollout {n / dt:8.0f} env-steps/s ({k} env{'s' if k > 1 else ''} in lockstep)")
    assert roll is not None
    last_val = mappo.values(roll.last_obs, roll.last_alive)
    adv, ret = gae(roll.rew * 0.01, roll.val, roll.alive, last_val, roll.last_alive, cfg.gamma, cfg.gae_lambda)
    frames = Minibatch(
        *(torch.from_numpy(np.ascontiguousarray(x.reshape(len(x) * x.shape[1], *x.shape[2:])))
          for x in (roll.obs, roll.alive, roll.act, roll.logp, adv, ret, roll.val))
    )  # fmt: skip
    size = max(1, len(frames.obs) // cfg.minibatches)

    def mappo_update() -> int:
        idx = torch.from_numpy(rng.integers(0, len(frames.obs), size=size))
        loss, _ = ppo_loss(mappo, Minibatch(*(x[idx] for x in frames)), cfg.clip, cfg.ent_coef, cfg.vf_coef)
        mappo.opt.zero_grad()
        loss.backward()
        mappo.opt.step()
        return 1

    n, dt = _timed(mappo_update, seconds)
    out["mappo_updates_per_s"] = n / dt
    print(f"MAPPO   updates {n / dt:8.1f} /s (minibatch of {size} frames x {m} UAVs)")
    return out
