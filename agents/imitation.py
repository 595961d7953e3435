"""The imitation recipe behind the bundled actor: demonstrations, behaviour cloning, DAgger, a BC-regularised actor loss.

The teacher (``lloyd`` or ``lloyd-fine``) sees the whole state: every UAV's
position and velocity, the comm graph and the target polygon, through
``env.state_arrays()`` and ``env.target``. The student, the shared actor,
sees only its UAV's 80 local observation numbers. The recipe
(DDPGfD / TD3+BC with DAgger):

1. the teacher flies ``demo_episodes`` episodes; their transitions fill the
   replay buffer and a separate demonstration buffer;
2. behaviour cloning: ``bc_steps`` supervised actor steps towards the
   demonstrated five-way weights (cross-entropy);
3. DAgger: in each of ``dagger_rounds`` rounds the student flies
   ``dagger_episodes`` episodes, the teacher labels every state it visits,
   the labels join the demonstrations, then ``bc_steps // 2`` more BC steps;
4. the critic is fitted to the replay buffer for ``bc_steps`` steps (policy
   evaluation, the actor held fixed);
5. MADDPG then runs with the actor loss of :func:`bc_actor_loss`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F

from sandbox.core.env import CoverageEnv
from sandbox.core.errors import UserError

from .config import TrainConfig
from .maddpg import MADDPG, Actor, Batch, ReplayBuffer, critic_loss, optimizer_step
from .rollout import Episode, policy_weights


def bc_loss(actor: Actor, demo: Batch) -> torch.Tensor:
    """Cross-entropy between the actor's softmax and the demonstrated five-way weights, over live rows."""
    logp = F.log_softmax(actor(demo.obs), dim=-1)
    n = demo.alive.sum().clamp(min=1.0)
    return -((demo.act * logp).sum(-1) * demo.alive).sum() / n


def bc_actor_loss(
    actor: Actor, q_pi: torch.Tensor, q: torch.Tensor, alive: torch.Tensor, demo: Batch, alpha: float
) -> torch.Tensor:
    """TD3+BC's actor loss ``-alpha * Q / mean|Q| + CE(actor, demo)``, ``q`` the critic's values of the batch.

    Dividing by the mean |Q| makes ``alpha`` independent of the reward scale.
    """
    n_alive = alive.sum().clamp(min=1.0)
    scale = alpha / (q.abs() * alive).sum().div(n_alive).clamp(min=1e-3)
    return -scale * q_pi + bc_loss(actor, demo)


def _finite(loss: torch.Tensor, what: str) -> float:
    value = loss.item()
    if not np.isfinite(value):
        raise UserError(f"training diverged: {what} is {value} (lower --lr or --bc-lr, or check --reward-scale)")
    return value


def behaviour_clone(algo: MADDPG, demo: Batch) -> float:
    """One supervised actor step towards the demonstrations; the target actor follows it."""
    loss = bc_loss(algo.actor, demo)
    _finite(loss, "the behaviour-cloning loss")
    algo.actor_opt.zero_grad()
    loss.backward()
    algo.actor_opt.step()
    algo.actor_changed()
    with torch.no_grad():
        algo.actor_t.load_state_dict(algo.actor.state_dict())
    return loss.item()


def _teacher_episode(
    cfg: TrainConfig,
    env: CoverageEnv,
    rng: np.random.Generator,
    store: Callable[..., None],
    student: MADDPG | None,
) -> None:
    """One episode flown by the teacher (``student`` None) or by the student with the teacher's labels.

    ``store(obs, flown, label, rew, next_obs, alive, next_alive, done)`` gets each transition.
    """
    from .policies import make_policy

    teacher = make_policy(cfg.teacher, env)
    teacher.reset(env)
    ep = Episode(env, rng, cfg.max_agents, cfg.failure_prob)
    zeros = np.zeros(cfg.max_agents, dtype=np.float32)
    while not ep.done:
        obs, alive = ep.observe()
        label = np.zeros((cfg.max_agents, 5), dtype=np.float32)
        label[ep.idx] = policy_weights(teacher.act(env, ep.obs_d), ep.names)
        if student is None:
            flown = label
        else:
            flown = np.zeros_like(label)
            with torch.no_grad():
                flown[ep.idx] = F.softmax(student.actor(torch.from_numpy(obs[ep.idx])), dim=-1).numpy()
        rew, next_obs, next_alive = ep.step(flown)
        store(obs, flown, label, rew, next_obs, alive, next_alive, zeros)


def warm_start(
    cfg: TrainConfig,
    algo: MADDPG,
    buffer: ReplayBuffer,
    demos: ReplayBuffer,
    new_env: Callable[[], CoverageEnv],
    rng: np.random.Generator,
    progress: bool,
    stop: Callable[[], bool],
) -> bool:
    """Steps 1-4 of the recipe; False if ``stop()`` turned true on the way (nothing is kept then)."""
    from tqdm import tqdm

    def both(obs: Any, flown: Any, label: Any, *rest: Any) -> None:
        buffer.add(obs, flown, *rest)
        demos.add(obs, label, *rest)

    for _ in tqdm(range(cfg.demo_episodes), disable=not progress, desc="demos", unit="ep"):
        _teacher_episode(cfg, new_env(), rng, both, None)
        if stop():
            return False
    for g in algo.actor_opt.param_groups:
        g["lr"] = cfg.bc_lr
    for k in tqdm(range(cfg.bc_steps), disable=not progress, desc="warm start", unit="step"):
        behaviour_clone(algo, demos.sample(cfg.batch_size, rng))
        if k % 100 == 0 and stop():
            return False
    for _ in tqdm(range(cfg.dagger_rounds), disable=not progress, desc="dagger", unit="round"):
        for _ in range(cfg.dagger_episodes):
            _teacher_episode(cfg, new_env(), rng, both, algo)
            if stop():
                return False
        for _ in range(cfg.bc_steps // 2):
            behaviour_clone(algo, demos.sample(cfg.batch_size, rng))
    for k in range(cfg.bc_steps):
        loss, _ = critic_loss(algo, buffer.sample(cfg.batch_size, rng), cfg.gamma, cfg.reward_scale)
        _finite(loss, "the critic loss of the warm start")
        optimizer_step(algo.critic_opt, algo.critic.parameters(), loss)
        algo.soft_update(cfg.tau)
        if k % 100 == 0 and stop():
            return False
    return True
