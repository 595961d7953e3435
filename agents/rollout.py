"""One training episode in fixed agent slots, with random failures: what the trainers collect from.

The env speaks dicts keyed by agent name; the learner wants arrays with UAV
``uav_i`` in slot ``i`` of ``max_agents`` slots, zeros and ``alive = 0`` in
the slots of dead or absent UAVs. :class:`Episode` does that translation and
the failure injection of training (with probability ``failure_prob`` some
UAVs are killed at a random step; with probability ``add_prob`` 1 to
:data:`MAX_ADDED` UAVs join at a random step, at random places in the world,
as far as the free slots allow).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.observation import OBS_SLICES
from sandbox.core.world import ACTION_VECTORS

from .links import kept_thrust
from .lloyd import step_model
from .maddpg import ACTION_COUNT, soft_to_thrust
from .rewards import (
    OPTIONS,
    PULL,
    centroid_potential,
    difference_rewards,
    fill_radius,
    gap_potential,
    limit_share,
    rendezvous_potential,
    square_distances,
    target_points,
)

if TYPE_CHECKING:
    from .config import TrainConfig

#: The most UAVs one training episode adds (slots for them: ``max_agents`` beyond the swarm).
MAX_ADDED = 4


class Episode:
    """A reset env seen as slot arrays; :meth:`observe` then :meth:`step` until :attr:`done`."""

    def __init__(
        self,
        env: CoverageEnv,
        rng: np.random.Generator,
        max_agents: int,
        failure_prob: float,
        reward: str = "eq9",
        add_prob: float = 0.0,
        gamma: float = 0.99,
        pull: float = PULL,
        keep_links: bool = False,
        collision_cost: float = 0.0,
        compact: bool = False,
    ) -> None:
        """``reward``: ``eq9`` (the env's reward) or another name of :data:`agents.rewards.OPTIONS` as the
        training reward; ``gamma`` and ``pull``: the learner's discount and the pull, which the shaping of every
        reward but ``eq9`` and ``difference`` uses;
        ``keep_links``: the thrust asked for goes through :func:`agents.links.keep_links` before the env flies it,
        as ``learned-links`` flies an actor (the rule is then part of the env the learner sees; it records the
        actions it asked for); ``compact``: with it, each link is held within 3r as well, as
        ``learned-compact`` flies (:data:`agents.links.HOLD`);
        ``collision_cost``: subtracted from a UAV's training reward for each collision pair it is in after the
        step (``train --collision-cost``), whatever the UAV covers: Eq. 7's factor costs a UAV that adds no
        coverage nothing."""
        self.env, self.rng, self.m, self.gamma, self.pull = env, rng, max_agents, gamma, pull
        self.collision_cost = collision_cost
        self.model = step_model(env.scenario.dt) if keep_links else None
        self.compact = compact
        self.obs_d, _ = env.reset(seed=int(rng.integers(2**31)))
        n = len(env.possible_agents)
        self.kill_step = int(rng.integers(20, 130)) if (rng.random() < failure_prob and n > 2) else -1
        self.add_step, self.add_count = -1, 0
        if add_prob > 0 and rng.random() < add_prob:  # no draw at all without additions: older runs unchanged
            self.add_step = int(rng.integers(20, 130))
            self.add_count = min(int(rng.integers(1, MAX_ADDED + 1)), max_agents - n)
        self.size = next(iter(self.obs_d.values())).shape[0]
        self.t, self.rewards, self.collisions = 0, [], 0
        self.names: list[str] = []
        self.idx = np.zeros(0, dtype=np.int64)
        self.live_obs = np.zeros((0, self.size), dtype=np.float32)  # observe()'s rows of the live slots
        self.option = OPTIONS[reward]
        self._gap_after: dict[int, float] | None = None  # meet-gap's potentials after the last step
        if self.option.difference:  # the difference reward's points, which the pulls' holes are counted on too
            self.points = target_points(env)

    @classmethod
    def for_run(cls, env: CoverageEnv, rng: np.random.Generator, max_agents: int, cfg: TrainConfig) -> Episode:
        """An episode of ``env`` with a training run's options (failures, additions, reward, links kept, costs)."""
        return cls(
            env,
            rng,
            max_agents,
            cfg.failure_prob,
            cfg.reward,
            cfg.add_prob,
            cfg.gamma,
            cfg.pull,
            cfg.keep_links,
            cfg.collision_cost,
            cfg.compact_links,
        )

    @property
    def done(self) -> bool:
        return self.t >= self.env.scenario.max_steps

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """``(obs (M, O), alive (M,))`` before the next step, after this step's random failure if any."""
        env, n = self.env, len(self.env.possible_agents)
        if self.t == self.kill_step:
            doomed = self.rng.choice(n, size=int(self.rng.integers(1, max(2, n // 3) + 1)), replace=False)
            env.kill_agents([f"uav_{v}" for v in doomed])
            self.obs_d = env.observe_all()
        if self.t == self.add_step and self.add_count > 0:
            x0, y0, x1, y1 = env.scenario.bounds
            pad = env.scenario.body_radius
            for x, y in self.rng.uniform((x0 + pad, y0 + pad), (x1 - pad, y1 - pad), size=(self.add_count, 2)):
                env.add_agent((float(x), float(y)))
            self.obs_d = env.observe_all()
        self.names = [a for a in env.agents if a in self.obs_d]
        self.idx = np.array([int(a[4:]) for a in self.names], dtype=np.int64)
        obs = np.zeros((self.m, self.size), dtype=np.float32)
        alive = np.zeros(self.m, dtype=np.float32)
        self.live_obs = np.stack([self.obs_d[a] for a in self.names]) if len(self.idx) else obs[:0]
        obs[self.idx] = self.live_obs
        alive[self.idx] = 1.0
        return obs, alive

    def step(self, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fly five-way ``weights`` (M, 5) of the live slots; returns ``(rew, next_obs, next_alive)`` (M, ...)."""
        thrust = soft_to_thrust(weights)
        gap_before = self._gap_before() if self.option.gap else None  # by UAV index
        if self.model is not None:
            live = self.env.live_index
            thrust[live] = kept_thrust(self.env, thrust[live], self.model, self.compact)
        pull = self.option.pull_to is not None and len(self.idx) > 0
        next_d, rew_d, term_d, _, info_d = self.env.step({f"uav_{i}": thrust[i] for i in self.idx})
        next_obs = np.zeros((self.m, self.size), dtype=np.float32)
        rew = np.zeros(self.m, dtype=np.float32)
        next_alive = np.zeros(self.m, dtype=np.float32)
        for i, a in zip(self.idx.tolist(), self.names):
            rew[i] = rew_d[a]
            if not term_d[a]:
                next_obs[i], next_alive[i] = next_d[a], 1.0
        self.rewards.append(float(rew[self.idx].mean()) if len(self.idx) else 0.0)
        if self.option.difference and len(self.idx):
            rew[self.idx] = self._difference(rew_d, info_d)
            if self.option.share:
                rew[self.idx] /= limit_share(self.env)
        if pull:
            rew[self.idx] += self._pull(self.live_obs, next_obs[self.idx], next_alive[self.idx])
        if gap_before is not None:
            after = self._gap()
            self._gap_after = after
            for i in self.idx.tolist():
                if next_alive[i] and i in after and i in gap_before:
                    rew[i] += self.gamma * after[i] - gap_before[i]
        if self.collision_cost:
            for i, a in zip(self.idx.tolist(), self.names):
                rew[i] -= self.collision_cost * info_d.get(a, {}).get("collisions", 0)
        self.collisions += self.env.metrics()["collisions"]
        self.obs_d = next_d
        self.t += 1
        return rew, next_obs, next_alive

    def teacher_thrust(self, teacher: Any, limit: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``teacher``'s thrust (M, 2) for every live slot in the state :meth:`observe` last showed, and the mask
        (M,) of the slots it labels: all live slots while the live swarm's limit is at least ``limit`` (1: it
        could cover the whole target), none otherwise (``train --teacher-coef``, ``--teacher-limit``).
        ``teacher``: a policy of :mod:`agents.policies` (``lloyd-fine``'s thrust vectors, ``lloyd``'s action
        indices as their unit vectors)."""
        thrust = np.zeros((self.m, 2), dtype=np.float32)
        mask = np.zeros(self.m, dtype=np.float32)
        if len(self.idx) and limit_share(self.env) >= limit:
            acts = teacher.act(self.env, self.obs_d)
            for i, a in zip(self.idx.tolist(), self.names):
                if a in acts:
                    u = np.asarray(acts[a])
                    thrust[i] = ACTION_VECTORS[int(u)] if u.ndim == 0 else u
                    mask[i] = 1.0
        return thrust, mask

    def _gap_before(self) -> dict[int, float]:
        """:meth:`_gap` now: the last step's values while the live set is the same (nothing moves between
        steps; a kill or an addition in :meth:`observe` changes the set, and with it the holes)."""
        last = self._gap_after
        return last if last is not None and list(last) == self.env.live_index.tolist() else self._gap()

    def _gap(self) -> dict[int, float]:
        """The potentials of the pulls of full swarms (``meet-gap``'s, plus ``meet-centroid``'s) of each live
        UAV, by index; zeros unless the live swarm's limit is 1."""
        env = self.env
        live = env.live_index
        if limit_share(env) < 1.0:
            return dict.fromkeys(live.tolist(), 0.0)
        pos = env.world.state()[0][live]
        d2 = square_distances(pos, self.points)
        phi = gap_potential(pos, self.points, env.scenario.coverage_radius, self.pull, self.option.cells, d2)
        if self.option.centroid:
            phi = phi + centroid_potential(pos, self.points, self.pull, d2)
        return dict(zip(live.tolist(), phi))

    def _pull(self, obs: np.ndarray, next_obs: np.ndarray, alive: np.ndarray) -> np.ndarray:
        """The pull's shaping ``gamma Phi(o') - Phi(o)`` of the live slots; none for a UAV killed in the step."""
        to = OBS_SLICES[self.option.pull_to]
        shaped = self.gamma * rendezvous_potential(next_obs, self.pull, to) - rendezvous_potential(obs, self.pull, to)
        return np.where(alive > 0, shaped, 0.0).astype(np.float32)

    def _difference(self, rew_d: dict[str, float], infos: dict[str, dict]) -> np.ndarray:
        """The difference reward of the slots in ``self.idx`` after this step (Eq. 7's penalty kept).

        Eq. 7's penalty ``p_i`` is read back from Eq. 9: ``r_i / (100 mu(z_i) / mu(T))``.
        """
        env = self.env
        live = env.state_arrays()["live_index"].tolist()
        pen = np.ones(len(live))
        for k, g in enumerate(live):
            a = f"uav_{g}"
            cov = infos.get(a, {}).get("coverage", 0.0)
            if cov > 0 and a in rew_d:
                pen[k] = min(1.0, rew_d[a] / (100.0 * cov))
        radius = fill_radius(env) if self.option.fill else None
        diff = dict(zip(live, difference_rewards(env, self.points, pen, radius)))
        return np.array([diff.get(i, 0.0) for i in self.idx.tolist()], dtype=np.float32)

    def summary(self) -> dict[str, Any]:
        """The episode's figures for the training log."""
        met = self.env.metrics()
        return {
            "mean_reward": float(np.mean(self.rewards)) if self.rewards else 0.0,
            "final_coverage": met["connected_coverage"],
            "total_coverage": met["total_coverage"],
            "collisions": self.collisions,
            "components": met["components"],
        }


def thrust_to_weights(thrust: np.ndarray) -> np.ndarray:
    """Inverse of :func:`agents.maddpg.soft_to_thrust` for |x| + |y| <= 1:
    five-way weights (north, west, south, east, stay) summing to 1."""
    t = np.asarray(thrust, dtype=np.float32).reshape(-1, 2)
    w = np.zeros((len(t), ACTION_COUNT), dtype=np.float32)
    w[:, 0], w[:, 2] = np.maximum(t[:, 1], 0), np.maximum(-t[:, 1], 0)
    w[:, 3], w[:, 1] = np.maximum(t[:, 0], 0), np.maximum(-t[:, 0], 0)
    total = w[:, :4].sum(1)
    over = total > 1
    w[over, :4] /= total[over, None]
    w[:, 4] = np.maximum(1.0 - w[:, :4].sum(1), 0.0)  # float32 rounding can leave -1e-8 where the four sum to 1
    return w


def policy_weights(actions: dict[str, Any], names: list[str]) -> np.ndarray:
    """A policy's actions (indices or thrust vectors) for ``names`` as five-way weights (len(names), 5)."""
    rows = []
    for a in names:
        act = actions[a]
        if np.ndim(act) == 0:
            rows.append(np.eye(ACTION_COUNT, dtype=np.float32)[int(act)])
        else:
            rows.append(thrust_to_weights(act)[0])
    return np.stack(rows) if rows else np.zeros((0, ACTION_COUNT), dtype=np.float32)
