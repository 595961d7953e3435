"""Figures drawn with matplotlib (off-screen, written atomically): coverage over time."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from .files import atomic_write


def coverage_plot(
    path: str | os.PathLike[str],
    history: Sequence[dict[str, float]],
    marks: Sequence[tuple[int, str]] = (),
    title: str = "",
) -> Path:
    """Connected and total coverage (percent of the target) per step, with failures marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    steps = [int(m["step"]) for m in history]
    conn = [100 * m["connected_coverage"] for m in history]
    total = [100 * m["total_coverage"] for m in history]
    fig = Figure(figsize=(7.0, 3.6), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(steps, total, color="#8c98aa", lw=1.6, label="total coverage")
    ax.plot(steps, conn, color="#e0a400", lw=2.2, label="connected coverage")
    for k, (s, label) in enumerate(marks):
        ax.axvline(s, color="#d94848", ls="--", lw=1.2, label="failure" if k == 0 else None)
        if label:
            ax.annotate(
                f"kill {label}", (s, 2), xytext=(4, 0), textcoords="offset points",
                color="#d94848", fontsize=8, rotation=90, va="bottom",
            )  # fmt: skip
    ax.set_xlabel("step")
    ax.set_ylabel("coverage of the target (%)")
    ax.set_ylim(0, 100)
    ax.set_xlim(0, max(steps[-1] if steps else 1, 1))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=9, pad=22)
    fig.tight_layout()
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format="png"))
