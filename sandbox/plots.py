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


def recovery_histograms(
    path: str | os.PathLike[str], rows: Sequence[dict], policies: Sequence[str], within: int
) -> Path:
    """Histograms of the steps to recover, one panel per policy; trials that never recovered are counted apart."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.2 * len(policies) + 0.6, 3.0), dpi=110)
    FigureCanvasAgg(fig)
    times = {p: [r["time_to_recover"] for r in rows if r["policy"] == p] for p in policies}
    top = max([t for ts in times.values() for t in ts if t is not None] + [within, 1])
    for k, p in enumerate(policies):
        ax = fig.add_subplot(1, len(policies), k + 1)
        done = [t for t in times[p] if t is not None]
        never = len(times[p]) - len(done)
        ax.hist(done, bins=min(30, top + 1), range=(0, top + 1), color="#e0a400")
        ax.axvline(within, color="#d94848", ls="--", lw=1.2)
        ax.set_title(f"{p}: {never} never recovered", fontsize=9)
        ax.set_xlabel("steps to recover")
        if k == 0:
            ax.set_ylabel("trials")
    fig.tight_layout()
    return atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))


def recovery_plot(
    path: str | os.PathLike[str],
    coverage: Sequence[float],
    lambda2: Sequence[float],
    marks: Sequence[tuple[int, str]] = (),
    recovered_at: int | None = None,
    title: str = "",
) -> Path:
    """Connected coverage and lambda_2 of the comm graph over time, faults marked, the recovery point drawn."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.6), dpi=110)
    FigureCanvasAgg(fig)
    top, bottom = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    steps = range(len(coverage))
    top.plot(steps, [100 * c for c in coverage], color="#e0a400", lw=2.0, label="connected coverage")
    bottom.plot(steps, lambda2, color="#4a7fd4", lw=1.6, label="lambda_2 (algebraic connectivity)")
    for ax in (top, bottom):
        for k, (s, label) in enumerate(marks):
            ax.axvline(s, color="#d94848", ls="--", lw=1.2, label=(label or "fault") if k == 0 else None)
        ax.grid(alpha=0.3)
        ax.set_xlim(0, max(len(coverage) - 1, 1))
    if recovered_at is not None:
        top.plot([recovered_at], [100 * coverage[recovered_at]], "o", color="#2a9d55", label="recovered")
    top.set_ylabel("coverage (%)")
    top.set_ylim(0, 100)
    bottom.set_ylabel("lambda_2")
    bottom.set_xlabel("step")
    top.legend(fontsize=8, loc="lower right")
    bottom.legend(fontsize=8, loc="upper right")
    top.set_title(title, fontsize=9)
    fig.tight_layout()
    return atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))


def series_plot(
    path: str | os.PathLike[str],
    series: dict[str, Sequence[float]],
    ylabel: str = "connected coverage (%)",
    marks: Sequence[tuple[int, str]] = (),
    title: str = "",
    percent: bool = True,
) -> Path:
    """Several runs' values per step on one axis (coverage in percent by default), events marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 3.6), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    longest = 1
    for label, values in series.items():
        ys = [100 * v for v in values] if percent else list(values)
        ax.plot(range(len(ys)), ys, lw=2.0, label=label)
        longest = max(longest, len(ys) - 1)
    for k, (s, label) in enumerate(marks):
        ax.axvline(s, color="#d94848", ls="--", lw=1.2, label=(label or "event") if k == 0 else None)
    ax.set_xlabel("step")
    ax.set_ylabel(ylabel)
    if percent:
        ax.set_ylim(0, 100)
    ax.set_xlim(0, longest)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return atomic_write(Path(path), lambda tmp: fig.savefig(tmp, format="png"))
