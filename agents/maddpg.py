"""Plain MADDPG for DDMDAC: the networks, the replay buffer and the two losses.

* :class:`Actor`: decentralized ``mu(o_i)``; it sees one UAV's 80 local
  observation numbers and outputs logits over the paper's five actions. One
  actor is shared by all UAVs (they are identical, Section 3.2), so it
  drives any swarm size.
* :class:`Critic`: ``Q_i(x, a_1..a_N)`` of Eq. 10 as ONE shared critic: row i
  sees UAV i's own observation and the action evaluated for it, plus a
  pooled (DeepSets mean) encoding of every other live UAV's observation and
  action; dead or absent UAVs are masked out.
* :func:`critic_loss` (Eq. 10) and :func:`actor_objective` (Eq. 11) are the
  two losses; ``agents.train.train`` calls them in its loop, in the order
  collect, store, sample, critic loss, actor loss, soft update.
* Actions are Gumbel-softmax samples as in the original MADDPG for the
  particle environments; the env reads a soft five-way action as a thrust
  vector (east - west, north - south), see :func:`soft_to_thrust`.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sandbox.core.env import OBS_SIZE
from sandbox.core.observation import OBS_SLICES

ACTION_COUNT = 5
#: An actor's action sets, by the name its checkpoint's ``action_mode`` records, and their sizes:
#: ``soft5`` the five weights read as a thrust; ``soft5+rally`` and ``soft5+meet`` (MAPPO only) a sixth weight on
#: the step toward the target's centroid or toward the meeting point on the target (:func:`mean_thrust`);
#: ``soft5+meet-short`` offers that step only to a UAV whose group is short of the fleet
ACTION_MODES = {
    "soft5": ACTION_COUNT,
    "soft5+rally": ACTION_COUNT + 1,
    "soft5+meet": ACTION_COUNT + 1,
    "soft5+meet-short": ACTION_COUNT + 1,
}
#: where an observation row holds the place minus the UAV's position that a mode's sixth weight steps toward
RALLY_TO = {
    "soft5+rally": OBS_SLICES["target_centroid"],
    "soft5+meet": OBS_SLICES["meeting_point"],
    "soft5+meet-short": OBS_SLICES["meeting_point"],
}
CENTROID = RALLY_TO["soft5+rally"]
#: what the inspector calls each mode's sixth action
SIXTH_STEP = {"soft5+rally": "to centroid", "soft5+meet": "to meeting pt", "soft5+meet-short": "to meeting pt"}
#: the modes whose sixth action is withheld (its logit -inf) from a UAV whose group is the whole live fleet
SHORT_ONLY = frozenset({"soft5+meet-short"})
_SHARE = OBS_SLICES["fleet_share"].start
#: float32 numbers one transition of one UAV slot holds: obs, next obs, action, reward, alive, next alive, done
SLOT_FLOATS = 2 * OBS_SIZE + ACTION_COUNT + 4


def soft_to_thrust(p: np.ndarray) -> np.ndarray:
    """Five-way action weights (north, west, south, east, stay) -> thrust (x, y)."""
    p = np.asarray(p)
    return np.stack([p[..., 3] - p[..., 1], p[..., 0] - p[..., 2]], axis=-1)


def withhold_when_whole(logits: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
    """``logits`` with the sixth action's at minus infinity in the rows whose ``fleet_share`` in ``obs`` is 1."""
    whole = obs[..., _SHARE] >= 1.0
    return torch.cat(
        [logits[..., :ACTION_COUNT], logits[..., ACTION_COUNT:].masked_fill(whole[..., None], -math.inf)], -1
    )


def mean_thrust(logits: torch.Tensor, obs: torch.Tensor | None = None, toward: slice = CENTROID) -> torch.Tensor:
    """The thrust a flown actor applies: its softmax weights read as (east - west, north - south).

    A six-action actor's sixth weight multiplies the step toward a place
    every UAV knows, read from the UAV's observation ``obs`` at the columns
    ``toward`` (its mode's :data:`RALLY_TO`: the target's centroid for
    ``soft5+rally``, the meeting point for ``soft5+meet``) and scaled to
    ``|x| + |y| = 1``, so the thrust stays where the five weights alone can
    reach and a learner can choose when to head there (docs/training.md,
    "The rally opening"). A :data:`SHORT_ONLY` actor's logits come here with
    the sixth withheld from whole groups (:meth:`Actor.flown_logits`).
    """
    p = F.softmax(logits, dim=-1)
    thrust = torch.stack([p[..., 3] - p[..., 1], p[..., 0] - p[..., 2]], dim=-1)
    if logits.shape[-1] > ACTION_COUNT:
        to = obs[..., toward]
        thrust = thrust + p[..., ACTION_COUNT : ACTION_COUNT + 1] * to / to.abs().sum(-1, keepdim=True).clamp_min(1e-6)
    return thrust


def mlp(inp: int, hidden: tuple[int, ...], out: int) -> nn.Sequential:
    """Linear-ReLU layers of the given widths, then a linear output layer."""
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(inp, h), nn.ReLU()]
        inp = h
    layers.append(nn.Linear(inp, out))
    return nn.Sequential(*layers)


class Actor(nn.Module):
    """``mu_theta(o_i)``: one UAV's local observation -> logits over the five actions.

    It reads the first ``obs_size`` values of what it is given: an actor
    saved for an earlier observation layout that the env's extends (v2, no
    gap view) flies on today's observations.
    """

    def __init__(
        self,
        obs_size: int = OBS_SIZE,
        hidden: tuple[int, ...] = (64, 64),
        actions: int = ACTION_COUNT,
        mode: str | None = None,
    ) -> None:
        super().__init__()
        mode = mode or ("soft5" if actions == ACTION_COUNT else "soft5+rally")
        if ACTION_MODES.get(mode) != actions:
            raise ValueError(f"action mode {mode!r} does not have {actions} actions")
        self.obs_size, self.hidden, self.actions, self.mode = obs_size, tuple(hidden), actions, mode
        #: the observation columns the sixth weight steps toward (None for five actions)
        self.toward = RALLY_TO.get(mode)
        #: whether the sixth action is withheld from whole groups (:data:`SHORT_ONLY`)
        self.short_only = mode in SHORT_ONLY
        self.net = mlp(obs_size, self.hidden, actions)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        # contiguous: the matrix product's rounding depends on the row stride, so without the copy an actor
        # saved for a shorter layout would fly a little differently on each longer one
        return self.net(obs[..., : self.obs_size].contiguous())

    def flown_logits(self, obs: torch.Tensor, logits: torch.Tensor | None = None) -> torch.Tensor:
        """The logits this actor flies for ``obs`` (``logits``, when given, are its output for ``obs``,
        computed once by the caller): in a :data:`SHORT_ONLY` mode the sixth withheld from whole groups,
        so a whole group flies on the five weights alone and spends nothing on the step toward the
        meeting point."""
        logits = self(obs) if logits is None else logits
        return withhold_when_whole(logits, obs) if self.short_only else logits

    def thrust(self, obs: torch.Tensor, logits: torch.Tensor | None = None) -> torch.Tensor:
        """The mean thrust this actor flies for ``obs``: :func:`mean_thrust` of its :meth:`flown_logits`."""
        return mean_thrust(self.flown_logits(obs, logits), obs, self.toward)

    def flown_weights(self, obs: torch.Tensor) -> torch.Tensor:
        """The softmax weights this actor flies for ``obs`` (of its :meth:`flown_logits`)."""
        return F.softmax(self.flown_logits(obs), dim=-1)


class Critic(nn.Module):
    """``Q_i(x, a_1..a_N)`` of Eq. 10: one critic shared by all UAVs, one output per row.

    Row i sees UAV i's own observation and the action to evaluate for it, plus
    a pooled encoding of the others: every other live UAV's (observation,
    action) goes through one encoder and the outputs are averaged (DeepSets).
    The cost is linear in the swarm size, the critic is blind to slot order,
    and dead or absent UAVs (alive = 0) drop out of the mean.
    """

    def __init__(self, max_agents: int, obs_size: int = OBS_SIZE, hidden: tuple[int, ...] = (64, 64)) -> None:
        super().__init__()
        self.max_agents, self.obs_size = max_agents, obs_size
        slot = obs_size + ACTION_COUNT
        width = hidden[0]
        self.encode = nn.Sequential(nn.Linear(slot, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU())
        self.net = mlp(slot + width + 1, tuple(hidden), 1)

    def forward(self, obs: torch.Tensor, act: torch.Tensor, alive: torch.Tensor, own_act: torch.Tensor) -> torch.Tensor:
        """obs (B, M, O), act (B, M, A) the joint action, alive (B, M) 0/1,
        own_act (B, M, A) the action evaluated for each row's own UAV -> (B, M)."""
        mask = alive.unsqueeze(-1)
        feats = self.encode(torch.cat([obs, act], dim=-1)) * mask
        n_others = (alive.sum(1, keepdim=True) - alive).clamp(min=0.0)  # (B, M)
        pooled = (feats.sum(1, keepdim=True) - feats) / n_others.clamp(min=1.0).unsqueeze(-1)
        own = torch.cat([obs, own_act, pooled, (n_others / self.max_agents).unsqueeze(-1)], dim=-1)
        return self.net(own).squeeze(-1)


class Batch(NamedTuple):
    """A minibatch of joint transitions, agents in fixed slots (B, M, ...)."""

    obs: torch.Tensor
    act: torch.Tensor
    rew: torch.Tensor
    next_obs: torch.Tensor
    alive: torch.Tensor
    next_alive: torch.Tensor
    done: torch.Tensor


class ReplayBuffer:
    """Ring buffer of joint transitions ``(x, a, r, x')`` (Algorithm 3's D), UAV ``uav_i`` in slot i."""

    FIELDS = ("obs", "act", "rew", "next_obs", "alive", "next_alive", "done")

    def __init__(self, capacity: int, max_agents: int, obs_size: int = OBS_SIZE) -> None:
        self.capacity, self.max_agents, self.obs_size = capacity, max_agents, obs_size
        m = max_agents
        # np.zeros maps pages lazily: memory grows as the buffer fills
        self.obs = np.zeros((capacity, m, obs_size), dtype=np.float32)
        self.act = np.zeros((capacity, m, ACTION_COUNT), dtype=np.float32)
        self.rew = np.zeros((capacity, m), dtype=np.float32)
        self.next_obs = np.zeros((capacity, m, obs_size), dtype=np.float32)
        self.alive = np.zeros((capacity, m), dtype=np.float32)
        self.next_alive = np.zeros((capacity, m), dtype=np.float32)
        self.done = np.zeros((capacity, m), dtype=np.float32)
        self.size = 0
        self.next = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs: Any, act: Any, rew: Any, next_obs: Any, alive: Any, next_alive: Any, done: Any) -> None:
        i = self.next
        self.obs[i], self.act[i], self.rew[i] = obs, act, rew
        self.next_obs[i], self.alive[i], self.next_alive[i], self.done[i] = next_obs, alive, next_alive, done
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator) -> Batch:
        idx = rng.integers(0, self.size, size=batch_size)
        return Batch(*(torch.from_numpy(getattr(self, f)[idx]) for f in self.FIELDS))

    def state(self) -> dict[str, Any]:
        """The filled part as tensors (what ``torch.save`` with ``weights_only`` loading can carry)."""
        out: dict[str, Any] = {"capacity": self.capacity, "size": self.size, "next": self.next}
        for f in self.FIELDS:
            out[f] = torch.from_numpy(getattr(self, f)[: self.size])
        return out

    def load_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state`; raises ValueError when it does not fit this buffer."""
        size, nxt = state["size"], state["next"]
        if state["capacity"] != self.capacity or not (0 <= size <= self.capacity and 0 <= nxt < self.capacity):
            raise ValueError(f"capacity {state['capacity']}, size {size}, next {nxt} do not fit {self.capacity}")
        if size < self.capacity and nxt != size:
            raise ValueError(f"next {nxt} must equal size {size} in a buffer that has not wrapped")
        for f in self.FIELDS:
            t = state[f]
            want = (size,) + getattr(self, f).shape[1:]
            if not isinstance(t, torch.Tensor) or tuple(t.shape) != want or t.dtype != torch.float32:
                raise ValueError(f"{f}: expected float32 {want}, got {getattr(t, 'shape', type(t).__name__)}")
        for f in self.FIELDS:
            getattr(self, f)[:size] = state[f].numpy()
        self.size, self.next = int(size), int(nxt)


class MADDPG:
    """The learner's parts: shared actor, shared critic, their target copies and optimizers."""

    NETS = ("actor", "critic", "actor_t", "critic_t", "actor_opt", "critic_opt")

    def __init__(self, max_agents: int = 8, hidden: tuple[int, ...] = (64, 64), lr: float = 0.01) -> None:
        self.max_agents = max_agents
        self.actor, self.critic = Actor(hidden=hidden), Critic(max_agents, hidden=hidden)
        self.actor_t, self.critic_t = Actor(hidden=hidden), Critic(max_agents, hidden=hidden)
        self.actor_t.load_state_dict(self.actor.state_dict())
        self.critic_t.load_state_dict(self.critic.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=lr)
        self._np_actor: list[tuple[np.ndarray, np.ndarray]] | None = None

    def np_logits(self, obs: np.ndarray) -> np.ndarray:
        """The actor's logits computed in numpy from a copy of its weights.

        For a handful of rows this is several times faster than a torch call;
        the copy is taken on first use after :meth:`actor_changed`.
        """
        if self._np_actor is None:
            self._np_actor = [
                (layer.weight.detach().numpy().T.copy(), layer.bias.detach().numpy().copy())
                for layer in self.actor.net
                if isinstance(layer, nn.Linear)
            ]
        h = obs
        for k, (w, b) in enumerate(self._np_actor):
            h = h @ w + b
            if k < len(self._np_actor) - 1:
                np.maximum(h, 0.0, out=h)
        return h

    def explore(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Gumbel-softmax action weights for each row of ``obs`` (M, O), noise from ``rng``."""
        h = self.np_logits(obs)
        z = h - np.log(-np.log(rng.uniform(1e-10, 1.0, size=h.shape)))
        z -= z.max(axis=1, keepdims=True)
        e = np.exp(z)
        return (e / e.sum(axis=1, keepdims=True)).astype(np.float32)

    def actor_changed(self) -> None:
        """Drop the numpy copy of the actor (call after every actor step)."""
        self._np_actor = None

    def set_lr(self, lr: float) -> None:
        for opt in (self.actor_opt, self.critic_opt):
            for g in opt.param_groups:
                g["lr"] = lr

    def soft_update(self, tau: float) -> None:
        """``theta' <- tau theta + (1 - tau) theta'`` for both target networks."""
        with torch.no_grad():
            for net, tgt in ((self.actor, self.actor_t), (self.critic, self.critic_t)):
                for p, pt in zip(net.parameters(), tgt.parameters()):
                    pt.mul_(1.0 - tau).add_(p, alpha=tau)

    def state(self) -> dict[str, Any]:
        """Every network's and optimizer's state dict (tensors and plain values only)."""
        return {key: getattr(self, key).state_dict() for key in self.NETS}

    def load_state(self, state: dict[str, Any]) -> None:
        for key in self.NETS:
            getattr(self, key).load_state_dict(state[key])
        self._np_actor = None


def optimizer_step(opt: torch.optim.Optimizer, params: Any, loss: torch.Tensor, grad_clip: float = 0.5) -> float:
    """Backpropagate ``loss``, clip the gradient norm, take one step; returns the norm before clipping."""
    opt.zero_grad()
    loss.backward()
    norm = nn.utils.clip_grad_norm_(params, grad_clip)
    opt.step()
    return float(norm)


def critic_loss(algo: MADDPG, b: Batch, gamma: float, reward_scale: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Eq. 10: mean squared TD error over live rows; returns (loss, Q of the stored actions).

    The target action of each next state is the target actor's softmax
    (no noise), ``y = r * reward_scale + gamma * alive' * Q'(x', a')``.
    """
    alive, n_alive = b.alive, b.alive.sum().clamp(min=1.0)
    with torch.no_grad():
        next_act = F.softmax(algo.actor_t(b.next_obs), dim=-1) * b.next_alive.unsqueeze(-1)
        q_next = algo.critic_t(b.next_obs, next_act, b.next_alive, next_act)
        y = b.rew * reward_scale + gamma * (1.0 - b.done) * b.next_alive * q_next
    q = algo.critic(b.obs, b.act, alive, b.act)
    return (((q - y) ** 2) * alive).sum() / n_alive, q.detach()


def actor_objective(algo: MADDPG, b: Batch) -> tuple[torch.Tensor, torch.Tensor]:
    """Eq. 11's ``Q(x, a_1..mu(o_i)..a_N)`` over live rows, the others' actions from the batch.

    The own action is a Gumbel-softmax sample of the actor (differentiable).
    Returns ``(q_pi, reg)``: the mean critic value and a small penalty on
    the logits that keeps them bounded; plain MADDPG's actor loss is
    ``-q_pi + reg``.
    """
    alive, n_alive = b.alive, b.alive.sum().clamp(min=1.0)
    logits = algo.actor(b.obs)
    own = F.gumbel_softmax(logits, tau=1.0)
    q_pi = (algo.critic(b.obs, b.act, alive, own) * alive).sum() / n_alive
    reg = 1e-3 * ((logits**2).mean(-1) * alive).sum() / n_alive
    return q_pi, reg
