"""How a swarm recovers from a fault: pure functions of a run's per-step metrics and comm graphs.

The figures (per fault, over the steps from the fault to the next fault or the end):

* ``coverage_before``: connected coverage just before the fault fired;
* ``dip``: the lowest connected coverage from the fault on;
* ``time_to_reconnect``: steps until the live swarm is one component again
  (0 if the fault never split it; None if it never re-connects);
* ``time_to_recover``: steps until connected coverage is back to ``fraction``
  of the level to recover to (None if it never is): the coverage before the
  fault, or the survivors' limit ``min(1, n pi r^2 / mu(T))`` if that is lower
  (after losing UAVs the old level may be out of reach);
* ``area_time_lost``: the summed deficit against the coverage before the
  fault, ``sum_k max(0, before - coverage_k)``, in target-fractions x steps;
* ``final_coverage``: connected coverage at the window's last step.

Connectivity over time is the algebraic connectivity ``lambda_2`` of the comm
graph's Laplacian (Fiedler 1973): 0 exactly when the graph is disconnected,
growing with how well connected it is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

#: The recovery metrics, in report order.
METRICS = ("coverage_before", "dip", "time_to_reconnect", "time_to_recover", "area_time_lost", "final_coverage")


def algebraic_connectivity(n: int, edges: np.ndarray) -> float:
    """``lambda_2`` of the Laplacian ``L = D - A`` of an undirected graph on ``n`` nodes (0 for n < 2)."""
    if n < 2:
        return 0.0
    lap = np.zeros((n, n))
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    if len(e):
        np.add.at(lap, (e[:, 0], e[:, 1]), -1.0)
        np.add.at(lap, (e[:, 1], e[:, 0]), -1.0)
        lap[np.diag_indices(n)] = -lap.sum(axis=1)
    value = float(np.linalg.eigvalsh(lap)[1])
    return max(value, 0.0)  # rounding can leave -1e-16 for a disconnected graph


def coverage_limit(n_alive: int, coverage_radius: float, target_area: float) -> float:
    """``min(1, n pi r^2 / mu(T))``: the most ``n_alive`` disks can cover."""
    return min(1.0, n_alive * math.pi * coverage_radius**2 / target_area) if target_area > 0 else 0.0


def recovery(
    coverage: Sequence[float],
    components: Sequence[int],
    fault_step: int,
    before: float,
    limit_after: float,
    fraction: float = 0.9,
    end: int | None = None,
) -> dict[str, Any]:
    """The recovery figures of one fault (see the module docstring).

    ``coverage[k]`` and ``components[k]`` are the connected coverage and the
    number of components once ``k`` steps were taken (after that step's
    faults); ``before`` is the connected coverage at ``fault_step`` just
    before the fault fired; the window is ``fault_step .. end`` (default: the
    last step).
    """
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"fraction: must be in (0, 1], got {fraction!r}")
    last = len(coverage) - 1 if end is None else min(int(end), len(coverage) - 1)
    if not 0 <= fault_step <= last:
        raise ValueError(f"fault_step: must be in 0..{last}, got {fault_step!r}")
    cov = np.asarray(coverage[fault_step : last + 1], dtype=float)
    comp = np.asarray(components[fault_step : last + 1], dtype=np.int64)
    goal = fraction * min(before, limit_after)
    reached = np.flatnonzero(cov >= goal - 1e-12)
    joined = np.flatnonzero(comp <= 1)
    return {
        "coverage_before": float(before),
        "dip": float(cov.min()),
        "time_to_reconnect": int(joined[0]) if len(joined) else None,
        "time_to_recover": int(reached[0]) if len(reached) else None,
        "area_time_lost": float(np.maximum(before - cov, 0.0).sum()),
        "final_coverage": float(cov[-1]),
        "recover_to": float(goal),
    }
