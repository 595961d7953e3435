"""Checks and conversions of what callers hand the env: seeds, points, actions.

Every refusal is a ``ValueError`` whose message names the argument, in one sentence.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .world import ACTION_VECTORS

N_ACTIONS = len(ACTION_VECTORS)


def check_seed(seed: Any) -> int | None:
    """``seed`` as an int (None passes): a non-negative integer, not a bool or float."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be None or a non-negative integer, got {seed!r}")
    return int(seed)


def check_points(what: str, value: Any, count: int | None = None) -> np.ndarray:
    """``value`` as a finite (count, 2) float array (any number of rows when ``count`` is None)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be numbers, got {value!r}") from None
    rows = arr.shape[0] if arr.ndim == 2 and count is None else count
    if arr.shape != (rows, 2):
        raise ValueError(f"{what} must have shape ({'N' if count is None else count}, 2), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{what} must be finite, got {value!r}")
    return arr


def check_point(what: str, value: Any) -> tuple[float, float]:
    """``value`` as a finite (x, y) pair."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be an (x, y) pair of numbers, got {value!r}") from None
    if arr.shape != (2,):
        raise ValueError(f"{what} must be an (x, y) pair, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{what} must be finite, got {value!r}")
    return float(arr[0]), float(arr[1])


def clip_to_unit(v: np.ndarray) -> np.ndarray:
    """Thrust vectors ``v`` (n, 2): each component clipped to [-1, 1], then the vector to unit length."""
    v = np.clip(v, -1.0, 1.0)
    norm = np.hypot(v[:, 0], v[:, 1])[:, None]
    return np.where(norm > 1.0, v / np.where(norm > 1.0, norm, 1.0), v)


def action_thrust(act: Any, continuous: bool, agent: str = "action") -> np.ndarray:
    """One action as a thrust 2-vector in units of THRUST.

    An action index (``Discrete(5)``, a whole number 0..4: 2.7 is refused, not
    floored) gives its axis direction; in either mode a 2-vector (MPE's reading
    of a soft five-way action: east - west, north - south) is clipped to unit
    length. The learned and Lloyd policies use the vector for fine positioning.
    """
    if not continuous and isinstance(act, numbers.Integral) and not isinstance(act, (bool, np.bool_)):
        if 0 <= act < N_ACTIONS:
            return ACTION_VECTORS[int(act)]
        raise ValueError(f"action of {agent} must be 0..{N_ACTIONS - 1}, got {act!r}")
    try:
        v = np.asarray(act, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"action of {agent} must be an index 0..{N_ACTIONS - 1} or a thrust (x, y), got {act!r}"
        ) from None
    if continuous or v.ndim > 0:
        if v.size != 2:
            raise ValueError(f"action of {agent} must be a thrust (x, y), got shape {v.shape}")
        if not np.isfinite(v).all():
            raise ValueError(f"action of {agent} must be a finite thrust, got {act!r}")
        return clip_to_unit(v.reshape(1, 2))[0]
    if isinstance(act, (bool, np.bool_)) or not (np.isfinite(v) and float(v).is_integer() and 0 <= v < N_ACTIONS):
        raise ValueError(f"action of {agent} must be a whole number 0..{N_ACTIONS - 1}, got {act!r}")
    return ACTION_VECTORS[int(v)]


def thrust_table(
    actions: dict[str, Any], index_of: dict[str, int], index: Any, alive: np.ndarray, continuous: bool
) -> np.ndarray:
    """(N_total, 2) thrust of a step's ``actions`` (agent name -> action) for the live agents; others stay 0.

    ``index_of`` maps names to world indices and ``index(name)`` refuses a name
    that is not a string. Action indices are gathered and looked up in one go
    (``ACTION_VECTORS[indices]``), and float thrust vectors of shape (2,) are
    clipped in one :func:`clip_to_unit`; every other action goes through
    :func:`action_thrust`, which also refuses bad ones with the agent's name
    (as it does the first vector that is not finite).
    """
    thrust = np.zeros((len(alive), 2))
    rows, picks, vec_rows, vecs, vec_names = [], [], [], [], []
    for name, act in actions.items():
        idx = index_of.get(name) if type(name) is str else index(name)
        if idx is None or not alive[idx]:
            continue
        if not continuous and type(act) is int and 0 <= act < N_ACTIONS:
            rows.append(idx)
            picks.append(act)
        elif type(act) is np.ndarray and act.shape == (2,) and act.dtype.kind == "f":
            vec_rows.append(idx)
            vecs.append(act)
            vec_names.append(name)
        else:
            thrust[idx] = action_thrust(act, continuous, name)
    if rows:
        thrust[rows] = ACTION_VECTORS[picks]
    if vecs:
        v = np.array(vecs, dtype=float)
        bad = ~np.isfinite(v).all(axis=1)
        if bad.any():
            k = int(np.argmax(bad))
            action_thrust(vecs[k], continuous, vec_names[k])  # raises, naming the agent
        thrust[vec_rows] = clip_to_unit(v)
    return thrust
