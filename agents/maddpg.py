"""MADDPG pieces for DDMDAC: actor, centralized critic, replay buffer, checkpoints.

* :class:`Actor`: decentralized, sees one UAV's observation, outputs logits
  over the paper's five actions. One actor is shared by all UAVs (they are
  identical, Section 3.2), so it drives any swarm size.
* :class:`Critic`: centralized ``Q_i(x, a_1..a_N)`` of Eq. 10, shared too:
  UAV i's observation and action plus a pooled encoding of every other
  live UAV's observation and action (dead agents are masked out).
* Actions are Gumbel-softmax samples as in the original MADDPG for the
  particle environments; the env reads a soft five-way action as a thrust
  vector (east - west, north - south), see :func:`soft_to_thrust`.
* Checkpoints are self-describing dicts loaded with ``weights_only=True``.
"""

from __future__ import annotations

import io
import os
import pickle
import tempfile
import zipfile
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sandbox.core.env import OBS_LAYOUT_ID, OBS_SIZE, CoverageEnv
from sandbox.core.errors import UserError

from .policies import DEFAULT_ACTOR

ACTION_COUNT = 5
CHECKPOINT_FORMAT = "ddmdac-actor"
CHECKPOINT_VERSION = 1


def soft_to_thrust(p: np.ndarray) -> np.ndarray:
    """Five-way action weights (north, west, south, east, stay) -> thrust (x, y)."""
    p = np.asarray(p)
    return np.stack([p[..., 3] - p[..., 1], p[..., 0] - p[..., 2]], axis=-1)


def mlp(inp: int, hidden: tuple[int, ...], out: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(inp, h), nn.ReLU()]
        inp = h
    layers.append(nn.Linear(inp, out))
    return nn.Sequential(*layers)


class Actor(nn.Module):
    """mu_theta(o_i): observation -> logits over the five actions."""

    def __init__(self, obs_size: int = OBS_SIZE, hidden: tuple[int, ...] = (64, 64)) -> None:
        super().__init__()
        self.obs_size, self.hidden = obs_size, tuple(hidden)
        self.net = mlp(obs_size, self.hidden, ACTION_COUNT)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs)

    def sample(self, obs: torch.Tensor, hard: bool = False) -> torch.Tensor:
        """A differentiable Gumbel-softmax action (exploration and Eq. 11)."""
        return F.gumbel_softmax(self.net(obs), tau=1.0, hard=hard)


class Critic(nn.Module):
    """Q_i(x, a_1..a_N) of Eq. 10, shared by all UAVs; one output per row.

    Centralized: row i sees UAV i's observation and the action to evaluate,
    plus every other live UAV's observation and action. The others enter
    through a per-agent encoder whose outputs are averaged (a DeepSets
    pooling), so the cost is linear in the swarm size, the critic is blind
    to slot order, and dead or absent agents (alive = 0) simply drop out.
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
    """Ring buffer of joint transitions ``(x, a, r, x')`` (Algorithm 3's D)."""

    def __init__(self, capacity: int, max_agents: int, obs_size: int = OBS_SIZE) -> None:
        self.capacity, self.max_agents = capacity, max_agents
        m = max_agents
        self.obs = np.zeros((capacity, m, obs_size), dtype=np.float32)
        self.next_obs = np.zeros((capacity, m, obs_size), dtype=np.float32)
        self.act = np.zeros((capacity, m, ACTION_COUNT), dtype=np.float32)
        self.rew = np.zeros((capacity, m), dtype=np.float32)
        self.alive = np.zeros((capacity, m), dtype=np.float32)
        self.next_alive = np.zeros((capacity, m), dtype=np.float32)
        self.done = np.zeros((capacity, m), dtype=np.float32)
        self.size = 0
        self._next = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs, act, rew, next_obs, alive, next_alive, done) -> None:  # noqa: ANN001 - arrays
        i = self._next
        self.obs[i], self.act[i], self.rew[i] = obs, act, rew
        self.next_obs[i], self.alive[i], self.next_alive[i], self.done[i] = next_obs, alive, next_alive, done
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator) -> Batch:
        idx = rng.integers(0, self.size, size=batch_size)
        t = torch.from_numpy
        return Batch(
            t(self.obs[idx]),
            t(self.act[idx]),
            t(self.rew[idx]),
            t(self.next_obs[idx]),
            t(self.alive[idx]),
            t(self.next_alive[idx]),
            t(self.done[idx]),
        )


class MADDPG:
    """Shared actor + shared centralized critic, with target networks (Eqs. 10-11)."""

    def __init__(
        self,
        max_agents: int = 8,
        hidden: tuple[int, ...] = (64, 64),
        lr: float = 0.01,
        gamma: float = 0.95,
        tau: float = 0.01,
        reward_scale: float = 0.01,
        grad_clip: float = 0.5,
        bc_alpha: float = 0.0,
    ) -> None:
        self.max_agents, self.gamma, self.tau, self.bc_alpha = max_agents, gamma, tau, bc_alpha
        self.reward_scale, self.grad_clip = reward_scale, grad_clip
        self.actor, self.critic = Actor(hidden=hidden), Critic(max_agents, hidden=hidden)
        self.actor_t, self.critic_t = Actor(hidden=hidden), Critic(max_agents, hidden=hidden)
        self.actor_t.load_state_dict(self.actor.state_dict())
        self.critic_t.load_state_dict(self.critic.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=lr)
        self._np_actor: list[tuple[np.ndarray, np.ndarray]] | None = None

    def explore(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Gumbel-softmax action weights for each row of ``obs`` (M, O).

        Runs the actor in numpy (a copy of the weights refreshed after each
        update): for a handful of rows that is several times faster than a
        torch call, and the noise comes from the trainer's own generator.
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
        g = -np.log(-np.log(rng.uniform(1e-10, 1.0, size=h.shape)))
        z = h + g
        z -= z.max(axis=1, keepdims=True)
        e = np.exp(z)
        return (e / e.sum(axis=1, keepdims=True)).astype(np.float32)

    def update(self, b: Batch, demo: Batch | None = None, actor: bool = True) -> dict[str, float]:
        """One critic step (Eq. 10), one actor step (Eq. 11), soft target updates.

        With a ``demo`` batch the actor loss becomes TD3+BC's
        ``-bc_alpha * Q / mean|Q| + CE(actor, demo action)``.
        """
        alive, n_alive = b.alive, b.alive.sum().clamp(min=1.0)
        with torch.no_grad():
            next_act = F.softmax(self.actor_t(b.next_obs), dim=-1) * b.next_alive.unsqueeze(-1)
            q_next = self.critic_t(b.next_obs, next_act, b.next_alive, next_act)
            y = b.rew * self.reward_scale + self.gamma * (1.0 - b.done) * b.next_alive * q_next
        q = self.critic(b.obs, b.act, alive, b.act)
        critic_loss = (((q - y) ** 2) * alive).sum() / n_alive
        self.critic_opt.zero_grad()
        critic_loss.backward()
        nn.utils.clip_grad_norm_(self.critic.parameters(), self.grad_clip)
        self.critic_opt.step()
        out = {"critic_loss": critic_loss.item(), "q": float((q.detach() * alive).sum() / n_alive)}

        if actor:
            logits = self.actor(b.obs)
            own = F.gumbel_softmax(logits, tau=1.0)
            q_pi = (self.critic(b.obs, b.act, alive, own) * alive).sum() / n_alive
            reg = 1e-3 * ((logits**2).mean(-1) * alive).sum() / n_alive
            if demo is not None:
                scale = self.bc_alpha / (q.detach().abs() * alive).sum().div(n_alive).clamp(min=1e-3)
                actor_loss = -scale * q_pi + self.bc_loss(demo) + reg
            else:
                actor_loss = -q_pi + reg
            self.actor_opt.zero_grad()
            actor_loss.backward()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.grad_clip)
            self.actor_opt.step()
            self._np_actor = None
            out["actor_loss"] = actor_loss.item()

        with torch.no_grad():
            for net, tgt in ((self.actor, self.actor_t), (self.critic, self.critic_t)):
                for p, pt in zip(net.parameters(), tgt.parameters()):
                    pt.mul_(1.0 - self.tau).add_(p, alpha=self.tau)
        return out

    def bc_loss(self, demo: Batch) -> torch.Tensor:
        """Cross-entropy between the actor's softmax and the demonstrated weights."""
        logp = F.log_softmax(self.actor(demo.obs), dim=-1)
        n = demo.alive.sum().clamp(min=1.0)
        return -((demo.act * logp).sum(-1) * demo.alive).sum() / n

    def behaviour_clone(self, demo: Batch) -> float:
        """One supervised actor step towards the demonstrations (warm start)."""
        loss = self.bc_loss(demo)
        self.actor_opt.zero_grad()
        loss.backward()
        self.actor_opt.step()
        self._np_actor = None
        with torch.no_grad():
            self.actor_t.load_state_dict(self.actor.state_dict())
        return loss.item()

    def state(self) -> dict[str, Any]:
        """Everything needed to resume training (tensors and plain values only)."""
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "actor_t": self.actor_t.state_dict(),
            "critic_t": self.critic_t.state_dict(),
            "actor_opt": self.actor_opt.state_dict(),
            "critic_opt": self.critic_opt.state_dict(),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        for key in ("actor", "critic", "actor_t", "critic_t", "actor_opt", "critic_opt"):
            getattr(self, key).load_state_dict(state[key])
        self._np_actor = None


# -- checkpoints -------------------------------------------------------------


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file and ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            os.fchmod(f.fileno(), 0o644)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_torch_save(obj: Any, path: Path) -> None:
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


def actor_checkpoint(actor: Actor, meta: dict[str, Any]) -> dict[str, Any]:
    """The self-describing dict stored for one actor."""
    return {
        "format": CHECKPOINT_FORMAT,
        "format_version": CHECKPOINT_VERSION,
        "obs_layout": OBS_LAYOUT_ID,
        "obs_size": actor.obs_size,
        "action_count": ACTION_COUNT,
        "action_mode": "soft5",  # five-way weights read as a thrust vector (soft_to_thrust)
        "hidden": list(actor.hidden),
        "state_dict": {k: v.detach().clone() for k, v in actor.state_dict().items()},
        "meta": meta,
    }


def _first_line(exc: BaseException) -> str:
    """An exception's first message line, short enough for a one-line error."""
    text = str(exc).strip()
    return (text.splitlines()[0] if text else type(exc).__name__)[:120]


def safe_load(path: str | Path, what: str = "checkpoint") -> Any:
    """``torch.load(..., weights_only=True)`` with one-line errors for bad files."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: {what} file does not exist")
    if path.stat().st_size == 0:
        raise UserError(f"{path}: empty file, not a {what}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        raise UserError(
            f"{path}: refused to load: the file holds Python objects, not just tensors ({_first_line(exc)})"
        ) from None
    except (RuntimeError, EOFError, zipfile.BadZipFile, ValueError, OSError) as exc:
        raise UserError(f"{path}: truncated or not a torch {what} ({_first_line(exc)})") from None


def load_actor(path: str | Path, obs_layout: str = OBS_LAYOUT_ID) -> tuple[Actor, dict[str, Any]]:
    """Load an actor checkpoint, checking it matches the env's observation layout."""
    data = safe_load(path)
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        raise UserError(f"{path}: format: not a DDMDAC actor checkpoint (expected format '{CHECKPOINT_FORMAT}')")
    version = data.get("format_version")
    if version != CHECKPOINT_VERSION:
        raise UserError(f"{path}: format_version: {version!r} is not supported (this build reads {CHECKPOINT_VERSION})")
    if data.get("obs_layout") != obs_layout:
        raise UserError(
            f"{path}: obs_layout: the checkpoint expects observations '{data.get('obs_layout')}', "
            f"the env produces '{obs_layout}'"
        )
    if data.get("action_count") != ACTION_COUNT:
        raise UserError(f"{path}: action_count: {data.get('action_count')!r}, the env has {ACTION_COUNT} actions")
    try:
        actor = Actor(int(data["obs_size"]), tuple(int(h) for h in data["hidden"]))
        actor.load_state_dict(data["state_dict"])
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise UserError(f"{path}: state_dict: does not fit the described network ({_first_line(exc)})") from None
    actor.eval()
    return actor, dict(data.get("meta", {}))


class LearnedPolicy:
    """Executes a trained shared actor: deterministic softmax weights -> thrust."""

    name = "learned"

    def __init__(self, actor: Actor, meta: dict[str, Any] | None = None, source: str = "") -> None:
        self.actor, self.meta, self.source = actor, meta or {}, source

    @classmethod
    def from_checkpoint(cls, path: str | Path | None, env: CoverageEnv | None = None) -> LearnedPolicy:
        if path is None:
            path = DEFAULT_ACTOR
            if not Path(path).exists():
                raise UserError(f"{path}: no bundled actor yet; train one (python main.py train) or pass --actor")
        actor, meta = load_actor(path)
        return cls(actor, meta, str(path))

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        pass

    @torch.no_grad()
    def weights(self, obs: np.ndarray) -> np.ndarray:
        return F.softmax(self.actor(torch.from_numpy(np.asarray(obs, dtype=np.float32))), dim=-1).numpy()

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        names = [a for a in env.agents if a in obs]
        if not names:
            return {}
        w = self.weights(np.stack([obs[a] for a in names]))
        thrust = soft_to_thrust(w).astype(np.float32)
        return {a: thrust[k] for k, a in enumerate(names)}
