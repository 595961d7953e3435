"""The reward of DDMDAC: the collision penalty (Eqs. 7-8) and the coverage reward (Eq. 9)."""

from __future__ import annotations

import numpy as np


def collision_penalty(n: int, pairs: np.ndarray, labels: np.ndarray, discount: float) -> np.ndarray:
    """Eqs. 7-8: ``p_i = prod_j w(ij)`` over the agents j reachable from i.

    ``w(ij)`` is ``discount`` (gamma_r) for each colliding pair and 1
    otherwise, so every collision of agent i with a reachable agent costs a
    factor gamma_r (1% for the paper's 0.99). Pairs in different components
    are ignored, as Eq. 7 ranges over ``G_i^C`` only.
    """
    hits = np.zeros(n, dtype=np.int64)
    if len(pairs):
        same = pairs[labels[pairs[:, 0]] == labels[pairs[:, 1]]]
        hits += np.bincount(same.ravel(), minlength=n)
    return np.power(float(discount), hits)


def coverage_reward(penalty: np.ndarray, covered_area: np.ndarray, target_area: float) -> np.ndarray:
    """Eq. 9: ``r_i = 100 * p_i * mu(z_i) / mu(T)``, with ``covered_area[i] = mu(z_i)``."""
    return 100.0 * np.asarray(penalty) * np.asarray(covered_area) / float(target_area)
