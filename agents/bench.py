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


#: Batch sizes of the batched-rollout comparison with VMAS (issue 10: VMAS's figure is at 1,024).
VMAS_BATCHES = (1, 64, 1024)


def random_discrete_act(obs: np.ndarray, alive: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """An :data:`agents.vec_rollout.ActFn` flying a uniformly random ``Discrete(5)`` action in every slot."""
    k, m = alive.shape
    a = rng.integers(5, size=(k, m))
    weights = np.zeros((k, m, 5), dtype=np.float32)
    np.put_along_axis(weights, a[..., None], 1.0, axis=-1)
    zeros = np.zeros((k, m), dtype=np.float32)
    return a, weights, zeros, zeros


def batched_rollout_steps_per_s(batch: int, scenario_name: str = "paper-exp1-n8", steps: int | None = None) -> float:
    """Env-steps/s of :func:`agents.vec_rollout.collect` over ``batch`` lockstep episodes, random actions.

    One rollout flies every episode to its end (``max_steps`` steps, or ``steps``
    when given); env-steps are ``batch * steps``. The envs are built and reset
    before the clock starts, as :func:`vmas_steps_per_s` makes and resets
    VMAS's: the first reset of an env rasterises its target (about 10 ms
    for ``paper-exp1-n8``), once per env, not per step.
    """
    from sandbox.core.catalog import load
    from sandbox.core.env import CoverageEnv

    from .rollout import Episode
    from .vec_rollout import collect

    scenario = load(scenario_name)
    if steps is not None:
        scenario = scenario.with_changes(max_steps=steps)
    rng = np.random.default_rng(0)
    episodes = [Episode(CoverageEnv(scenario), rng, scenario.count, 0.0) for _ in range(batch)]
    t0 = time.perf_counter()
    collect(episodes, random_discrete_act, rng)
    return batch * scenario.max_steps / (time.perf_counter() - t0)


def vmas_steps_per_s(batch: int, n_agents: int = 8, steps: int = 100) -> float | None:
    """Env-steps/s of VMAS ``simple_spread`` on the CPU (``batch`` envs, random discrete actions), or None
    when VMAS is not installed. Env-steps are ``batch * steps``, as for our batched rollout."""
    try:
        import vmas
    except Exception:  # ImportError, or a broken optional install
        return None
    import torch

    env = vmas.make_env(
        scenario="simple_spread", num_envs=batch, device="cpu", continuous_actions=False, seed=0, n_agents=n_agents
    )
    env.reset()
    for _ in range(3):  # warm-up
        env.step([env.get_random_action(a) for a in env.agents])
    t0 = time.perf_counter()
    with torch.no_grad():
        for _ in range(steps):
            env.step([env.get_random_action(a) for a in env.agents])
    return batch * steps / (time.perf_counter() - t0)


def bench_vmas(batches: tuple[int, ...] = VMAS_BATCHES, steps: int = 150) -> dict[str, float | None]:
    """Print and return our batched rollout's env-steps/s beside VMAS's at the same batch sizes, same run.

    Both fly 8 agents with uniformly random discrete actions on the CPU: ours
    ``paper-exp1-n8`` (pymunk bodies, the comm graph, the fast reward, every
    observation), VMAS ``simple_spread``.
    """
    import torch

    threads = torch.get_num_threads()
    # one thread for both: ours is one process, and VMAS's torch on two threads of a 2-core machine that
    # is doing anything else fell to 135 env-steps/s at batch 64 (4,400 on one thread, same moment)
    torch.set_num_threads(1)
    out: dict[str, float | None] = {}
    print(
        f"batched rollout vs VMAS simple_spread: 8 agents, random discrete actions, CPU, one thread each, "
        f"{steps} steps per batch"
    )
    for b in batches:
        ours = batched_rollout_steps_per_s(b, steps=steps)
        theirs = vmas_steps_per_s(b, steps=steps)
        out[f"ours_steps_per_s_b{b}"], out[f"vmas_steps_per_s_b{b}"] = ours, theirs
        ratio = (
            f"{ours / theirs:6.2f}x VMAS" if theirs else "VMAS not installed (pip install -r requirements-bench.txt)"
        )
        vm = f"{theirs:9.0f}" if theirs else "        -"
        print(f"  batch {b:5d}: ours {ours:9.0f} env-steps/s   VMAS {vm} env-steps/s   {ratio}")
    torch.set_num_threads(threads)
    return out
