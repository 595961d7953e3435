"""MAPPO for DDMDAC: the shared actor, a centralised value for any swarm size, GAE and the clipped losses.

* The actor is :class:`agents.maddpg.Actor` (80 local observation numbers ->
  logits over the five actions), read here as a categorical policy: during
  training a UAV flies the sampled action, and the saved actor file is the
  same format MADDPG writes, so ``learned``, eval and the app fly it
  unchanged (its softmax read as a thrust vector).
* :class:`CentralValue` is ``V(o_i, {o_j : j live})``: UAV i's own observation
  plus the mean of one encoder over every live UAV's observation (DeepSets)
  and the log of the live count. It has no slot cap: it takes (B, M, O)
  frames for any M, and dead or absent slots (alive = 0) drop out.
* :class:`ValueNorm` keeps a running mean and variance of the value targets
  (MAPPO's value normalisation); the value net predicts normalised returns.
* :func:`gae` computes advantages and returns over a lockstep rollout;
  :func:`ppo_loss` is the clipped surrogate, the value loss and the entropy.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sandbox.core.env import OBS_SIZE

from .config import STD_MAX
from .maddpg import ACTION_COUNT, ACTION_MODES, Actor, mlp
from .symmetric import mean_thrust


class CentralValue(nn.Module):
    """``V_i``: own observation + mean-pooled encoding of all live UAVs' observations + log(live count)."""

    def __init__(self, obs_size: int = OBS_SIZE, hidden: tuple[int, ...] = (64, 64)) -> None:
        super().__init__()
        self.obs_size, self.hidden = obs_size, tuple(hidden)
        width = hidden[0]
        self.encode = nn.Sequential(nn.Linear(obs_size, width), nn.ReLU(), nn.Linear(width, width), nn.ReLU())
        self.net = mlp(obs_size + width + 1, self.hidden, 1)

    def forward(self, obs: torch.Tensor, alive: torch.Tensor) -> torch.Tensor:
        """obs (B, M, O), alive (B, M) 0/1 -> normalised values (B, M); any M."""
        mask = alive.unsqueeze(-1)
        n = alive.sum(1, keepdim=True)  # (B, 1)
        pooled = (self.encode(obs) * mask).sum(1, keepdim=True) / n.clamp(min=1.0).unsqueeze(-1)
        count = torch.log1p(n).unsqueeze(-1).expand(-1, obs.shape[1], 1)
        own = torch.cat([obs, pooled.expand(-1, obs.shape[1], -1), count], dim=-1)
        return self.net(own).squeeze(-1)


class ValueNorm(nn.Module):
    """Running mean and variance of the value targets (buffers, so they travel in ``state_dict``)."""

    def __init__(self, eps: float = 1e-5) -> None:
        super().__init__()
        self.eps = eps
        self.register_buffer("mean", torch.zeros(()))
        self.register_buffer("var", torch.ones(()))
        self.register_buffer("count", torch.full((), 1e-4))

    def update(self, x: torch.Tensor) -> None:
        """Merge a batch of targets into the running moments (parallel-variance formula)."""
        b_mean, b_var, b_n = x.mean(), x.var(unbiased=False), float(x.numel())
        delta, total = b_mean - self.mean, self.count + b_n
        m2 = self.var * self.count + b_var * b_n + delta**2 * self.count * b_n / total
        self.mean.add_(delta * b_n / total)
        self.var.copy_(m2 / total)
        self.count.fill_(float(total))

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / torch.sqrt(self.var + self.eps)

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        return x * torch.sqrt(self.var + self.eps) + self.mean


def layer_init(net: nn.Sequential, last_std: float) -> None:
    """Orthogonal weights (gain sqrt 2) and zero biases, the last layer with gain ``last_std`` (CleanRL's init)."""
    linears = [m for m in net if isinstance(m, nn.Linear)]
    for k, layer in enumerate(linears):
        nn.init.orthogonal_(layer.weight, last_std if k == len(linears) - 1 else math.sqrt(2))
        nn.init.zeros_(layer.bias)


#: how a sampled action is drawn around the actor's output (``train --dist``)
DISTS = ("gaussian", "categorical")


class ThrustStd(nn.Module):
    """The state-independent log standard deviation of the Gaussian thrust policy (x and y).

    The spread flown is the learned one clamped to [e^-3, ``cap``]: a cap
    below the learned spread fixes the spread at the cap (the clamp passes no
    gradient), which is how a run lowers its exploration to sharpen the mean
    thrust that the deterministic actor flies.
    """

    def __init__(self, std: float = 0.5, cap: float = STD_MAX) -> None:
        super().__init__()
        self.log_std = nn.Parameter(torch.full((2,), math.log(std)))
        self.log_cap = math.log(cap)

    def forward(self) -> torch.Tensor:
        return self.log_std.clamp(-3.0, self.log_cap)


class MAPPO:
    """The learner's parts: shared actor, centralised value, value normalisation and one Adam over both nets.

    ``dist`` is how training samples around the actor: ``gaussian`` (default)
    draws a thrust from a normal distribution centred on :func:`mean_thrust`,
    exactly what the deterministic actor flies, with a learned
    state-independent spread; ``categorical`` samples one of the five actions
    from the softmax, whose mean the deterministic actor then flies instead.
    """

    NETS = ("actor", "value", "norm", "std", "opt")

    def __init__(
        self,
        hidden: tuple[int, ...] = (64, 64),
        lr: float = 3e-4,
        dist: str = "gaussian",
        std_max: float = STD_MAX,
        mode: str = "soft5",
        symmetric: bool = False,
    ) -> None:
        self.dist, self.symmetric = dist, symmetric
        self.actor = Actor(hidden=hidden, actions=ACTION_MODES[mode], mode=mode)
        self.value, self.norm = CentralValue(hidden=hidden), ValueNorm()
        self.std = ThrustStd(cap=std_max)
        layer_init(self.actor.net, 0.01)  # near-uniform first policy
        layer_init(self.value.net, 1.0)
        self.opt = torch.optim.Adam(self.parameters(), lr=lr, eps=1e-5)

    def parameters(self) -> list[nn.Parameter]:
        return [*self.actor.parameters(), *self.value.parameters(), *self.std.parameters()]

    def mean_thrust(self, obs: torch.Tensor) -> torch.Tensor:
        """The Gaussian policy's mean for ``obs`` (..., O): the actor's thrust, or with ``symmetric`` its mean over
        the square's eight symmetries (:func:`agents.symmetric.symmetric_thrust`, what ``learned-sym`` flies)."""
        return mean_thrust(self.actor, obs, self.symmetric)

    def set_lr(self, lr: float) -> None:
        for g in self.opt.param_groups:
            g["lr"] = lr

    @torch.no_grad()
    def act(self, obs: np.ndarray, alive: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
        """Sample actions for frames ``obs`` (K, M, O).

        Returns (actions: indices (K, M) or thrusts (K, M, 2), the five-way
        weights to fly (K, M, 5), log-probs (K, M), values (K, M)). The noise
        comes from ``rng``, so a run is reproducible from its numpy generator.
        """
        from .rollout import thrust_to_weights

        obs_t = torch.from_numpy(obs)
        if self.dist == "categorical":
            logp_all = F.log_softmax(self.actor(obs_t), dim=-1).numpy()
            g = -np.log(-np.log(rng.uniform(1e-10, 1.0, size=logp_all.shape)))
            a = np.argmax(logp_all + g, axis=-1)
            logp = np.take_along_axis(logp_all, a[..., None], -1)[..., 0]
            weights = np.eye(ACTION_COUNT, dtype=np.float32)[a]
        else:
            mean, log_std = self.mean_thrust(obs_t).numpy(), self.std().numpy()
            noise = rng.standard_normal(mean.shape).astype(np.float32)
            a = mean + np.exp(log_std) * noise
            logp = (-0.5 * noise**2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
            weights = thrust_to_weights(a.reshape(-1, 2)).reshape(*a.shape[:-1], ACTION_COUNT)
        return a, weights, logp.astype(np.float32), self.values(obs, alive)

    def log_prob_entropy(
        self, obs: torch.Tensor, act: torch.Tensor, mean: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Log-probability of the stored actions and the policy's entropy, both (B, M); ``mean``: the Gaussian's
        :meth:`mean_thrust` of ``obs`` when the caller has it already."""
        if self.dist == "categorical":
            logp_all = F.log_softmax(self.actor(obs), dim=-1)
            logp = logp_all.gather(-1, act.long().unsqueeze(-1)).squeeze(-1)
            return logp, -(logp_all.exp() * logp_all).sum(-1)
        log_std = self.std()
        z = (act - (self.mean_thrust(obs) if mean is None else mean)) / log_std.exp()
        logp = (-0.5 * z**2 - log_std - 0.5 * math.log(2 * math.pi)).sum(-1)
        entropy = (log_std + 0.5 * math.log(2 * math.pi * math.e)).sum().expand_as(logp)
        return logp, entropy

    @torch.no_grad()
    def values(self, obs: np.ndarray, alive: np.ndarray) -> np.ndarray:
        """Denormalised values (K, M) of frames ``obs`` (K, M, O)."""
        v = self.value(torch.from_numpy(obs), torch.from_numpy(alive))
        return self.norm.denormalize(v).numpy().astype(np.float32)

    def state(self) -> dict[str, Any]:
        return {key: getattr(self, key).state_dict() for key in self.NETS}

    def load_state(self, state: dict[str, Any], parts: tuple[str, ...] = NETS) -> None:
        """Restore ``parts`` from ``state`` (all of :data:`NETS` to resume; a warm start leaves out ``opt``)."""
        for key in parts:
            getattr(self, key).load_state_dict(state[key])


def zero_inputs(w: torch.Tensor, at: int, count: int) -> torch.Tensor:
    """A first layer's weights ``w`` (out, in) with ``count`` zero columns inserted before column ``at``: inputs
    the layer ignores until training gives them weight."""
    return torch.cat([w[:, :at], w.new_zeros(w.shape[0], count), w[:, at:]], dim=1)


def widen_inputs(state: dict[str, Any], old: int, new: int) -> dict[str, Any]:
    """A MAPPO learner ``state`` (:meth:`MAPPO.state`) made for ``old`` observation values, for ``new`` (>= old).

    The new inputs (a layout that appends values, such as v3's gap view) get
    zero weights in the actor's and the value's first layers, so the widened
    nets compute exactly what they did; training then learns to use them.
    The optimizer's moments do not carry over (``opt`` is left out).
    """

    def pad(w: torch.Tensor, at: int) -> torch.Tensor:
        return zero_inputs(w, at, new - old)

    actor, value = dict(state["actor"]), dict(state["value"])
    actor["net.0.weight"] = pad(actor["net.0.weight"], old)
    value["encode.0.weight"] = pad(value["encode.0.weight"], old)
    value["net.0.weight"] = pad(value["net.0.weight"], old)  # own observation first, then the pooled encoding
    return {"actor": actor, "value": value, "norm": state["norm"], "std": state["std"]}


def widen_actions(state: dict[str, Any], actions: int) -> dict[str, Any]:
    """A MAPPO learner ``state`` whose actor has fewer outputs than ``actions`` (a soft5 run warm-starting a
    soft5+rally one), with the missing outputs added: zero weights and a bias 3 below the mean of the others,
    so the new action starts at about a twentieth of an average one's weight and the flown thrust barely moves.
    """
    actor = dict(state["actor"])
    last = max(int(k.split(".")[1]) for k in actor if k.endswith(".weight"))
    w, b = actor[f"net.{last}.weight"], actor[f"net.{last}.bias"]
    extra = actions - w.shape[0]
    if extra <= 0:
        return state
    actor[f"net.{last}.weight"] = torch.cat([w, w.new_zeros(extra, w.shape[1])])
    actor[f"net.{last}.bias"] = torch.cat([b, b.new_full((extra,), float(b.mean()) - 3.0)])
    return {**state, "actor": actor}


def widen_hidden(state: dict[str, Any], fresh: dict[str, Any]) -> dict[str, Any]:
    """A MAPPO learner ``state`` with narrower hidden layers grown to those of ``fresh`` (a newly built learner's
    :meth:`MAPPO.state`, same depth), computing exactly what it did (a function-preserving growth as in
    Net2Net, with zero outgoing weights where Net2Net copies units).

    Each weight matrix keeps its old block; the rows of the added units keep
    ``fresh``'s initial weights (their inputs), and the columns that feed an
    added unit's output into an old unit or into the output layer are zero.
    The value's second net reads the pooled encoding between the observation
    and the live count, so the zero columns go in before that last column.
    """

    def grow(old: torch.Tensor, new: torch.Tensor) -> torch.Tensor:
        out = new.clone()
        if old.dim() == 1:
            out[: len(old)] = old
            return out
        out[: old.shape[0]] = 0.0
        out[: old.shape[0], : old.shape[1]] = old
        return out

    nets = {}
    for key in ("actor", "value"):
        old, new = state[key], fresh[key]
        if list(old) != list(new) or any(old[k].dim() != new[k].dim() for k in old):
            raise ValueError(f"{key}: not the same layers as this run's")
        grown = {}
        for k, w in old.items():
            if any(a > b for a, b in zip(w.shape, new[k].shape)):
                raise ValueError(f"{key}.{k}: {tuple(w.shape)} is wider than this run's {tuple(new[k].shape)}")
            if key == "value" and k == "net.0.weight" and w.shape[1] < new[k].shape[1]:
                pad = w.new_zeros(w.shape[0], new[k].shape[1] - w.shape[1])
                w = torch.cat([w[:, :-1], pad, w[:, -1:]], dim=1)
            grown[k] = grow(w, new[k])
        nets[key] = grown
    return {**state, **nets}


#: what a warm start takes from another run: everything but the optimizer
WARM_PARTS = ("actor", "value", "norm", "std")


def gae(
    rew: np.ndarray,
    val: np.ndarray,
    alive: np.ndarray,
    last_val: np.ndarray,
    last_alive: np.ndarray,
    gamma: float,
    lam: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Generalised advantage estimation over a lockstep rollout; returns (advantages, returns), shape (T, K, M).

    ``rew``, ``val``, ``alive``: (T, K, M), step t's reward, value and whether the
    slot acted; ``last_val``, ``last_alive``: (K, M) after the last step. A slot
    that is not alive at t + 1 (killed, or absent) ends there with no future
    value; the rollout's end is a time limit, bootstrapped with ``last_val``.
    """
    t_len = len(rew)
    adv = np.zeros_like(rew)
    run = np.zeros_like(last_val)
    for t in reversed(range(t_len)):
        next_val, next_alive = (val[t + 1], alive[t + 1]) if t + 1 < t_len else (last_val, last_alive)
        delta = rew[t] + gamma * next_val * next_alive - val[t]
        run = (delta + gamma * lam * next_alive * run) * alive[t]
        adv[t] = run
    return adv, (adv + val) * alive


class Minibatch(NamedTuple):
    """Frames of a rollout: obs (B, M, O), act (B, M) indices or (B, M, 2) thrusts, the rest (B, M)."""

    obs: torch.Tensor
    alive: torch.Tensor
    act: torch.Tensor
    logp: torch.Tensor
    adv: torch.Tensor
    ret: torch.Tensor
    old_val: torch.Tensor


def ppo_loss(
    algo: MAPPO, b: Minibatch, clip: float, ent_coef: float, vf_coef: float, mean: torch.Tensor | None = None
) -> tuple[torch.Tensor, dict[str, float]]:
    """Clipped surrogate + value loss (normalised targets, clipped like MAPPO) - entropy bonus, over live rows.

    Advantages are normalised over the minibatch's live rows. Returns the
    loss and its parts (policy loss, value loss, entropy, approximate KL,
    clip fraction) as floats for the log. ``mean``: the Gaussian's mean
    thrust of ``b.obs``, when the caller has computed it for another term.
    """
    live = b.alive > 0
    n = live.sum().clamp(min=1)
    logp, entropy = algo.log_prob_entropy(b.obs, b.act, mean)
    adv = b.adv[live]
    adv = (b.adv - adv.mean()) / (adv.std() + 1e-8) if adv.numel() > 1 else b.adv
    log_ratio = logp - b.logp
    ratio = log_ratio.exp()
    pg = torch.maximum(-adv * ratio, -adv * ratio.clamp(1 - clip, 1 + clip))
    pg_loss = (pg * b.alive).sum() / n
    target = algo.norm.normalize(b.ret)
    old = algo.norm.normalize(b.old_val)
    v = algo.value(b.obs, b.alive)
    v_clipped = old + (v - old).clamp(-clip, clip)
    v_loss = 0.5 * (torch.maximum((v - target) ** 2, (v_clipped - target) ** 2) * b.alive).sum() / n
    ent = (entropy * b.alive).sum() / n
    loss = pg_loss + vf_coef * v_loss - ent_coef * ent
    with torch.no_grad():
        kl = (((ratio - 1) - log_ratio) * b.alive).sum() / n
        clipped = (((ratio - 1).abs() > clip).float() * b.alive).sum() / n
    parts = {
        "policy_loss": pg_loss.item(),
        "value_loss": v_loss.item(),
        "entropy": ent.item(),
        "approx_kl": kl.item(),
        "clip_frac": clipped.item(),
    }
    return loss, parts


def thrust_gap(mu: torch.Tensor, target: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
    """``mean |mu - u|^2`` over the rows marked in ``rows`` (B, M): the squared gap between the actor's mean
    thrusts ``mu`` (B, M, 2) and the thrusts ``target`` holds for them (``train --teacher-coef``: the
    teacher's labels; ``--anchor-coef``: a frozen actor's thrusts); 0 where no row is marked."""
    n = rows.sum()
    if n == 0:
        return mu.new_zeros(())
    return (((mu - target) ** 2).sum(-1) * rows).sum() / n


def explained_variance(pred: np.ndarray, target: np.ndarray) -> float:
    """1 - Var(target - pred) / Var(target) over the given (live) entries; nan when the target is constant."""
    var = float(np.var(target))
    return float("nan") if var == 0 else 1.0 - float(np.var(target - pred)) / var


__all__ = [
    "ACTION_COUNT",
    "DISTS",
    "CentralValue",
    "MAPPO",
    "Minibatch",
    "ValueNorm",
    "gae",
    "ppo_loss",
    "thrust_gap",
]
