"""A learned actor flown as the mean of its views under the square's eight symmetries.

A trained actor is not equivariant: nothing in its training makes its
thrust turn with the world. On a target that is the same after a half
turn, ZF6 soup's swarm still crowds whichever end lies west (docs/training.md,
"A westward drift"). :class:`SymmetricPolicy` flies, for each UAV, the mean
over the eight symmetries ``g`` of the square (turns by 0, 90, 180 and 270
degrees, each with and without a mirror) of ``g^-1 thrust(T_g o)``: the
actor's thrust for the observation ``o`` as the same UAV would see it in
the world turned by ``g``, turned back. ``T_g`` (:func:`view_maps`) turns
every vector of the observation (its own position and velocity, the
target's centroid, the neighbours' offsets and velocities, the meeting
point, its cell's centroid), the target's bounding box, and the eight
directions of the target sensor and the sectors of the gap and open views;
the rest are scalars. Because the ``T_g`` form a group, the thrust flown is
exactly equivariant under them: turn a UAV's view by ``g`` and its thrust
turns by ``g`` (tests in ``tests/agents/test_symmetric.py``).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import torch

from sandbox.core.observation import GAP_BANDS, GAP_SECTORS, OBS_SIZE, OBS_SLICES, SENSOR_DIRS, SENSOR_RINGS
from sandbox.core.world import ACTION_VECTORS

from .learned import LearnedPolicy

_TURN = np.array([[0, -1], [1, 0]])
_MIRROR = np.array([[-1, 0], [0, 1]])
#: the square's eight symmetries as 2x2 signed permutation matrices: turns by 0-270 degrees, then each mirrored
D4 = np.array([np.linalg.matrix_power(_TURN, k) @ m for m in (np.eye(2, dtype=int), _MIRROR) for k in range(4)])
#: the observation's 2-vectors (x, y pairs) that turn with the world
VECTORS = ("self_pos", "self_vel", "target_centroid", "meeting_point", "cell_centroid")


def _directions(m: np.ndarray, count: int, offset: float) -> np.ndarray:
    """Where each of ``count`` directions (from east, counter-clockwise, the k-th at ``(k + offset)`` steps of
    360/count degrees) goes under ``m``: the index of its image."""
    step = 2 * math.pi / count
    ang = (np.arange(count) + offset) * step
    img = np.stack([np.cos(ang), np.sin(ang)], axis=1) @ m.T
    return np.round(np.mod(np.arctan2(img[:, 1], img[:, 0]), 2 * math.pi) / step - offset).astype(int) % count


def view_maps(m: np.ndarray, size: int = OBS_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """``(src, sign)`` with ``T_g o = o[..., src] * sign`` for the symmetry ``m`` (one of :data:`D4`): each
    column of the turned view is a column of the view, its sign flipped where a coordinate's is."""
    src, sign = np.arange(size), np.ones(size)

    def vector(start: int) -> None:
        for i in range(2):
            j = int(np.flatnonzero(m[i])[0])
            src[start + i], sign[start + i] = start + j, m[i, j]

    for key in VECTORS:
        vector(OBS_SLICES[key].start)
    b = OBS_SLICES["target_box"].start  # xmin, ymin, xmax, ymax: a negated axis swaps its min and max
    for i in range(2):
        j = int(np.flatnonzero(m[i])[0])
        lo, hi = (b + j, b + 2 + j) if m[i, j] > 0 else (b + 2 + j, b + j)
        src[b + i], src[b + 2 + i], sign[b + i], sign[b + 2 + i] = lo, hi, m[i, j], m[i, j]
    nb = OBS_SLICES["neighbours"].start
    for k in range((OBS_SLICES["neighbours"].stop - nb) // 5):  # dx, dy, dvx, dvy, present per slot
        vector(nb + 5 * k)
        vector(nb + 5 * k + 2)
    sensor = _directions(m, SENSOR_DIRS, 0.0)  # sample points at k x 45 degrees, one ring after another
    s0 = OBS_SLICES["target_sensor"].start + 1
    for ring in range(len(SENSOR_RINGS)):
        src[s0 + ring * SENSOR_DIRS + sensor] = s0 + ring * SENSOR_DIRS + np.arange(SENSOR_DIRS)
    sectors = _directions(m, GAP_SECTORS, 0.5)  # sector k spans k x 45 to (k + 1) x 45 degrees
    bands = len(GAP_BANDS)
    g0, o0 = OBS_SLICES["gaps"].start, OBS_SLICES["open_near"].start
    for band in range(bands):
        src[g0 + sectors * bands + band] = g0 + np.arange(GAP_SECTORS) * bands + band
    src[o0 + sectors] = o0 + np.arange(GAP_SECTORS)
    return src, sign


@cache
def view_tables() -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``(src (8, O), sign (8, O), m (8, 2, 2))``: :func:`view_maps` of every symmetry of :data:`D4`, as tensors."""
    maps = [view_maps(m) for m in D4]
    src = torch.from_numpy(np.stack([s for s, _ in maps]))
    sign = torch.from_numpy(np.stack([g for _, g in maps]).astype(np.float32))
    return src, sign, torch.from_numpy(D4.astype(np.float32))


def turned_views(obs: torch.Tensor) -> torch.Tensor:
    """(8, ..., O) ``T_g o`` for every symmetry ``g`` of :data:`D4` and every row of ``obs`` (..., O)."""
    src, sign, _ = view_tables()
    return obs[..., src].movedim(-2, 0) * sign.view(8, *[1] * (obs.dim() - 1), -1)


def symmetric_thrust(actor: torch.nn.Module, obs: torch.Tensor) -> torch.Tensor:
    """(..., 2) ``1/8 sum_g g^-1 thrust(T_g o)`` for ``obs`` (..., O): the mean over :data:`D4` of ``actor``'s
    thrust for each turned view, turned back (a row thrust times ``m`` is ``m^T`` = ``m^-1`` applied to it).
    Differentiable: what ``learned-sym`` flies, and what ``train --symmetric`` trains."""
    thrust = actor.thrust(turned_views(obs))  # (8, ..., 2), each in its turned frame
    return torch.einsum("g...i,gij->...j", thrust, view_tables()[2]) / len(D4)


def mean_thrust(actor: torch.nn.Module, obs: torch.Tensor, symmetric: bool) -> torch.Tensor:
    """``actor``'s thrust for ``obs``, or with ``symmetric`` its :func:`symmetric_thrust`: the mean thrust of a
    policy trained with ``train --symmetric`` (the learner's and its anchor's)."""
    return symmetric_thrust(actor, obs) if symmetric else actor.thrust(obs)


class SymmetricPolicy(LearnedPolicy):
    """A learned actor whose thrust is the mean of its eight turned views' thrusts, each turned back."""

    def __init__(self, inner: LearnedPolicy) -> None:
        super().__init__(inner.actor, inner.meta, inner.source)
        self.name = self.label = "learned-sym"
        #: per symmetry, the action each turned view's action is in the world as it is (the four moves turn
        #: back, stay and the step toward the meeting point are themselves)
        self._acts = [np.arange(self.actor.actions) for _ in D4]
        for perm, m in zip(self._acts, D4):
            back = ACTION_VECTORS[:4] @ m  # each move's direction, turned back (row @ m = m^T column)
            perm[:4] = [int(np.flatnonzero((ACTION_VECTORS[:4] == d).all(1))[0]) for d in back]

    @torch.no_grad()
    def weights(self, obs: np.ndarray) -> np.ndarray:
        """The weights flown over the actions for each row of ``obs``: each turned view's weights, its moves
        turned back, averaged over :data:`D4` (the inspector's bars; their mean thrust is the thrust flown)."""
        out = np.zeros((len(obs), self.actor.actions))
        for view, perm in zip(turned_views(torch.from_numpy(np.asarray(obs, dtype=np.float32))).numpy(), self._acts):
            out[:, perm] += super().weights(view)
        return out / len(D4)

    @torch.no_grad()
    def flown_thrust(self, obs: np.ndarray) -> np.ndarray:
        """(n, 2) :func:`symmetric_thrust` of ``obs`` (n, OBS_SIZE); what :meth:`LearnedPolicy.act` flies."""
        return symmetric_thrust(self.actor, torch.from_numpy(np.asarray(obs, dtype=np.float32))).numpy()
