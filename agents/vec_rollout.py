"""A batched rollout: K episodes stepped in lockstep, the shared actor called once per step for all of them.

Each env is an :class:`agents.rollout.Episode` (fixed agent slots, random
failures); all K use the same slot count M (the largest swarm among them),
so one step's observations are one (K, M, O) array and the actor and value
run on it in one call. An episode that has ended (a shorter ``max_steps``)
shows only dead slots until the rollout's longest episode ends.

With a ``teacher`` (``train --teacher-coef``), the teacher labels every
state the actor visits in swarms whose limit is 1 with the thrust it would
fly there (DAgger's labelling: the student flies, the teacher only labels).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .rollout import Episode

#: one step of K episodes: (obs (K, M, O), alive (K, M), rng) -> (actions (K, M, ...), five-way weights to fly
#: (K, M, 5), log-probs (K, M), values (K, M))
ActFn = Callable[[np.ndarray, np.ndarray, np.random.Generator], tuple[np.ndarray, ...]]


class Rollout(NamedTuple):
    """Arrays (T, K, M, ...) of one lockstep rollout, plus the frame after its last step."""

    obs: np.ndarray
    alive: np.ndarray
    act: np.ndarray
    logp: np.ndarray
    val: np.ndarray
    rew: np.ndarray
    last_obs: np.ndarray
    last_alive: np.ndarray
    teach: np.ndarray | None = None  #: (T, K, M, 2) the teacher's thrusts, where ``teach_mask`` is 1
    teach_mask: np.ndarray | None = None  #: (T, K, M) 1 where the teacher labelled the slot's state


def collect(
    episodes: list[Episode], act: ActFn, rng: np.random.Generator, teacher: Any = None, teacher_limit: float = 1.0
) -> Rollout:
    """Fly every episode to its end with ``act`` choosing all live slots' actions at once (``teacher``: a
    policy that labels the states of the swarms whose limit is at least ``teacher_limit``,
    :meth:`agents.rollout.Episode.teacher_thrust`)."""
    k, m = len(episodes), episodes[0].m
    size = episodes[0].size
    t_len = max(ep.env.scenario.max_steps for ep in episodes)
    obs = np.zeros((t_len, k, m, size), dtype=np.float32)
    alive = np.zeros((t_len, k, m), dtype=np.float32)
    acts: np.ndarray | None = None  # (T, K, M) indices or (T, K, M, 2) thrusts, shaped by the first step
    logp = np.zeros((t_len, k, m), dtype=np.float32)
    val = np.zeros((t_len, k, m), dtype=np.float32)
    rew = np.zeros((t_len, k, m), dtype=np.float32)
    teach = np.zeros((t_len, k, m, 2), dtype=np.float32) if teacher is not None else None
    teach_mask = np.zeros((t_len, k, m), dtype=np.float32) if teacher is not None else None

    def frame(out_obs: np.ndarray, out_alive: np.ndarray) -> None:
        for e, ep in enumerate(episodes):
            if not ep.done:
                out_obs[e], out_alive[e] = ep.observe()

    for t in range(t_len):
        frame(obs[t], alive[t])
        if teacher is not None:
            for e, ep in enumerate(episodes):
                if not ep.done:
                    teach[t, e], teach_mask[t, e] = ep.teacher_thrust(teacher, teacher_limit)
        a, weights, lp, v = act(obs[t], alive[t], rng)
        if acts is None:
            acts = np.zeros((t_len, *a.shape), dtype=a.dtype)
        acts[t], logp[t], val[t] = a, lp * alive[t], v * alive[t]
        for e, ep in enumerate(episodes):
            if not ep.done:
                rew[t, e] = ep.step(weights[e])[0] * alive[t, e]
    last_obs = np.zeros((k, m, size), dtype=np.float32)
    last_alive = np.zeros((k, m), dtype=np.float32)
    for e, ep in enumerate(episodes):  # every episode is done: the frame after its last step
        last_obs[e], last_alive[e] = ep.observe()
    # a slot of an episode that ended before t_len has no future: no bootstrap value for it
    ended = np.array([ep.t < t_len for ep in episodes])
    last_alive[ended] = 0.0
    assert acts is not None
    return Rollout(obs, alive, acts, logp, val, rew, last_obs, last_alive, teach, teach_mask)
