"""A training run's output folder, shared by both learners: its files, the checks before a run writes there,
the CSV logs and the learning curve."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.core.errors import UserError

from .checkpoint import LOG_FIELDS

#: files of a run in its output folder (``actor_epN.pt`` snapshots besides)
RUN_FILES = ("train_state.pt", "actor.pt", "log.csv", "learning_curve.png", "actor_warmstart.pt")
RUN_FILES += ("updates.csv", "diagnostics.png", "eval.csv")  # the learners' diagnostics and evaluations
#: the snapshots' files (MAPPO keeps a train state beside each actor)
SNAPSHOTS = ("actor_ep", "train_state_ep")


def _snapshots(out: Path) -> list[Path]:
    return sorted(p for prefix in SNAPSHOTS for p in out.glob(f"{prefix}*.pt"))


def _is_run_temporary(name: str) -> bool:
    """Whether ``name`` is a temporary file an atomic write of a run file left (``.STEM-XXXX.tmp.pt``)."""
    stem = name[1:].split("-", 1)[0]
    return stem in {Path(f).stem for f in RUN_FILES} or any(
        stem.startswith(prefix) and stem[len(prefix) :].isdigit() for prefix in SNAPSHOTS
    )


def write_log(path: Path, rows: list[dict[str, Any]], fields: tuple[str, ...] = LOG_FIELDS) -> None:
    from sandbox.files import atomic_write_bytes

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=fields)
    w.writeheader()
    w.writerows(rows)
    atomic_write_bytes(path, buf.getvalue().encode())


def plot_curve(path: Path, rows: list[dict[str, Any]], title: str, evals: list[dict[str, Any]] | None = None) -> None:
    """Learning curve: final connected coverage and mean reward per episode (smoothed).

    ``evals`` (rows of ``agents.curve_eval``) add the deterministic actor's
    coverage per evaluation scenario as markers.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sandbox.files import atomic_write_bytes

    ep = np.array([int(r["episode"]) for r in rows])
    cov = np.array([float(r["final_coverage"]) for r in rows]) * 100
    rew = np.array([float(r["mean_reward"]) for r in rows])
    win = max(1, min(200, len(rows) // 20))
    kernel = np.ones(win) / win
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=100)
    ax.plot(ep, cov, color="#9ec5e8", lw=0.5, label="final connected coverage")
    ax2 = ax.twinx()
    if len(rows) >= win:
        ax.plot(ep[win - 1 :], np.convolve(cov, kernel, "valid"), color="#1f5fa8", lw=2, label=f"mean over {win}")
        ax2.plot(ep[win - 1 :], np.convolve(rew, kernel, "valid"), color="#d9822b", lw=1.5, label="mean reward (Eq. 9)")
    for label in sorted({r["scenario"] for r in evals or []}):
        pts = [(r["episode"], 100 * float(r["coverage"])) for r in evals or [] if r["scenario"] == label]
        ax.plot(*zip(*pts), marker="o", ms=3, lw=1, label=f"eval {label} (deterministic)")
    ax.set_xlabel("episode")
    ax.set_ylabel("connected coverage of the target (%)")
    ax2.set_ylabel("mean reward per UAV-step")
    ax.set_title(title)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def check_out(out: Path, resume: bool, overwrite: bool) -> bool:
    """Refuse an output folder that cannot be written or holds a run this call would replace.

    Returns True when ``out`` holds a training state to resume from. Nothing is created or changed here.
    """
    if out.exists() and not out.is_dir():
        raise UserError(f"--out: {str(out)!r} is a file, not a folder")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise UserError(f"--out: cannot write in {str(probe)!r}: permission denied")
    if resume and overwrite:
        raise UserError("--overwrite: cannot be combined with --resume")
    held = [f for f in RUN_FILES if (out / f).exists()] + [p.name for p in _snapshots(out)]
    has_state = (out / "train_state.pt").exists()
    if held and not overwrite and not (resume and has_state):
        how = "--overwrite to replace it" if not has_state else "--resume to continue it or --overwrite to replace it"
        raise UserError(f"--out: {str(out)!r} already holds a run ({', '.join(held[:3])}); pass {how}")
    return resume and has_state


def clear_run(out: Path, overwrite: bool) -> None:
    """Remove temporary files left by a killed run, and with ``overwrite`` the old run's files."""
    if not out.is_dir():
        return
    for p in out.glob(".*.tmp*"):
        if p.is_file() and _is_run_temporary(p.name):
            p.unlink()
    if overwrite:
        for p in [out / f for f in RUN_FILES] + _snapshots(out):
            if p.is_file():
                p.unlink()


def diverged(what: str, value: float, episode: int, saved: int) -> UserError:
    kept = f"the folder keeps the checkpoint of episode {saved}" if saved else "nothing was saved"
    return UserError(
        f"training diverged: {what} is {value} in episode {episode}; {kept} (lower --lr, or check --reward-scale)"
    )


def check_log_file(path: Path) -> None:
    """A ``log.csv`` to be rebuilt on resume must be a training log (it is rewritten from the state)."""
    if not path.exists():
        return
    try:
        with open(path, newline="") as f:
            header = next(csv.reader(f), None)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise UserError(f"{path}: not a training log ({exc})") from None
    if header is None or tuple(header) != LOG_FIELDS:
        raise UserError(f"{path}: not a training log (expected the columns {', '.join(LOG_FIELDS)})")
