"""The C kernel's working memory: the buffers of ``struct ddm_work``, allocated and checked once.

:class:`Work` holds one set for up to ``cap`` agents; ``struct`` records every
buffer's size, and the C functions check ``n`` and the index values against it
before they write. :func:`checked` is the one test every array handed to C passes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import graph, observation
from .graph import Tables
from .observation import Frame

F64, F32, I64, BOOL = (np.dtype(t) for t in (np.float64, np.float32, np.int64, np.bool_))


def checked(arr: np.ndarray, dtype: np.dtype, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``arr`` itself, after checking it is a C-contiguous ``dtype`` array of ``shape`` (C reads or writes it)."""
    if type(arr) is not np.ndarray or arr.dtype != dtype or arr.shape != shape or not arr.flags.c_contiguous:
        got = f"{arr.dtype} {arr.shape}" if isinstance(arr, np.ndarray) else type(arr).__name__
        raise ValueError(
            f"C kernel buffer {what}: need a C-contiguous {np.dtype(dtype)} array of shape {shape}, got {got}"
        )
    return arr


def f64(arr: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
    return checked(np.ascontiguousarray(arr, dtype=F64), F64, shape, what)


class Work:
    """The buffers of ``struct ddm_work`` for up to ``cap`` agents, allocated and checked once.

    ``struct`` records every buffer's size; the C functions check ``n`` and the
    index values against it before they write.
    """

    def __init__(self, ffi: Any, cap: int, k: int) -> None:
        m = len(observation.sensor_offsets(1.0))
        obs_size, stride = observation.BASE_OBS_SIZE, observation.OBS_SIZE
        opened = observation.OBS_SLICES["open_near"]
        if obs_size != 15 + m + 5 * k or stride != obs_size + 47 or opened != slice(obs_size + 35, obs_size + 43):
            raise ValueError(
                f"C kernel: OBS_SIZE {stride} does not fit {m} sensor points, {k} neighbours, 32 gaps, "
                "1 fleet share, 2 meeting-point values, 8 open-view values, the cover ratio, then 3 cell-view values"
            )
        dense = min(cap, graph.DENSE_LIMIT)
        links = max(1, dense * (dense - 1) // 2)
        self.cap, self.k = cap, k
        S = self.struct = ffi.new("struct ddm_work *")
        S.cap, S.dense_cap, S.k, S.n_sensor, S.obs_size, S.max_pairs = cap, dense, k, m, obs_size, links
        S.obs_stride = stride
        specs = {
            "pos": (F64, (cap, 2), "double[]"),
            "pv": (F64, (cap, 4), "double[]"),
            "local": (F64, (cap, 2), "double[]"),
            "labels": (I64, (cap,), "int64_t[]"),
            "edges": (I64, (links, 2), "int64_t[]"),
            "pairs": (I64, (links, 2), "int64_t[]"),
            "near": (I64, (cap, k), "int64_t[]"),
            "sizes": (I64, (cap,), "int64_t[]"),
            "comp": (F64, (cap,), "double[]"),
            "own": (F64, (cap,), "double[]"),
            "scalars": (F64, (3, cap), "double[]"),
            "sensor": (BOOL, (cap, m), "uint8_t[]"),
            "obs": (F32, (cap, stride), "float[]"),
            "hits": (I64, (2, cap), "int64_t[]"),
            "reward": (F64, (cap,), "double[]"),
        }
        for name, (dtype, shape, ctype) in specs.items():
            arr = checked(np.zeros(shape, dtype=dtype), dtype, shape, name)
            setattr(self, name, arr)
            setattr(S, name, ffi.from_buffer(ctype, arr))
        self.ffi = ffi
        self.tab: Tables | None = None  # the tables whose labels and near the buffers hold
        self.held_pairs: np.ndarray | None = None  # the pairs the buffer holds
        self.raster: Any = None  # the coverage whose struct ddm_raster is attached
        #: (target, offsets, whether C computes their sensor) of the sensor arguments attached
        self.rings: tuple[Any, Any, bool] | None = None
        self.frame: Frame | None = None  # the frame whose head is attached
        self.attached: tuple | None = None  # see CBackend._attach
        #: (the env's gap points, how many are counted, those as a (2, m) float32 array gap_x and gap_y point into)
        self.gaps: tuple[Any, int, np.ndarray] | None = None

    def hold_pairs(self, pairs: np.ndarray) -> None:
        """Copy ``pairs`` ((P, 2) rows into the agents) into the pairs buffer, grown when short."""
        if pairs.ndim != 2 or pairs.shape[1] != 2:
            raise ValueError(f"pairs: need shape (P, 2), got {pairs.shape}")
        p = len(pairs)
        if p > len(self.pairs):
            self.pairs = checked(np.zeros((2 * p, 2), dtype=I64), I64, (2 * p, 2), "pairs")
            self.edges = checked(np.zeros((2 * p, 2), dtype=I64), I64, (2 * p, 2), "edges")
            S = self.struct
            S.pairs, S.edges = (self.ffi.from_buffer("int64_t[]", a) for a in (self.pairs, self.edges))
            S.max_pairs = 2 * p
        self.pairs[:p] = pairs
        self.struct.n_pairs = p
        self.held_pairs = pairs
