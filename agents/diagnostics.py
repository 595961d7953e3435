"""What the MADDPG trainer logs to explain its learning: ``updates.csv`` and ``diagnostics.png``.

One row per episode in which updates ran: the mean critic loss (Eq. 10),
the critic's Q of the sampled transitions and the discounted return the
episode actually earned from each step on (both in Eq. 9's units, so a Q
that drifts away from the returns shows), the actor's softmax entropy on
the batch, both gradient norms before clipping, and collisions per step.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

#: columns of MADDPG's ``updates.csv``
MADDPG_FIELDS = (
    "episode",
    "critic_loss",
    "q_mean",
    "return_mean",
    "entropy",
    "critic_grad_norm",
    "actor_grad_norm",
    "collisions_per_step",
)


def discounted_mean(rewards: list[float], gamma: float) -> float:
    """The mean over steps t of ``sum_k gamma^k r_{t+k}`` within the episode (no bootstrap at its end)."""
    g, total = 0.0, 0.0
    for r in reversed(rewards):
        g = r + gamma * g
        total += g
    return total / len(rewards) if rewards else 0.0


def plot_diagnostics(path: Path, rows: list[dict[str, Any]], title: str) -> None:
    """Four panels over episodes: Q against returns, critic loss, entropy, gradient norms and collisions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sandbox.files import atomic_write_bytes

    ep = np.array([r["episode"] for r in rows])
    col = {k: np.array([float(r[k]) for r in rows]) for k in MADDPG_FIELDS[1:]}
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), dpi=100)
    axes[0, 0].plot(ep, col["q_mean"], label="critic Q (batch)")
    axes[0, 0].plot(ep, col["return_mean"], label="discounted return earned")
    axes[0, 0].set_ylabel("Eq. 9 units")
    axes[0, 1].semilogy(ep, np.maximum(col["critic_loss"], 1e-12), label="critic loss")
    axes[1, 0].plot(ep, col["entropy"], label="actor entropy (nats)")
    axes[1, 0].plot(ep, col["collisions_per_step"], label="collisions per step")
    axes[1, 1].semilogy(ep, np.maximum(col["critic_grad_norm"], 1e-12), label="critic grad norm")
    axes[1, 1].semilogy(ep, np.maximum(col["actor_grad_norm"], 1e-12), label="actor grad norm")
    for ax in axes.ravel():
        ax.set_xlabel("episode")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
