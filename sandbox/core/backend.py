"""The four hot computations of a step, chosen once per env: numpy, or the C kernel.

:class:`NumpyBackend` is the reference: it calls :func:`sandbox.core.graph.tables`,
``coverage.areas``, :func:`sandbox.core.observation.target_sensor` and
:func:`sandbox.core.observation.build_observations`. :class:`CBackend` does the
same with the C functions of ``_kernel.c``, where they apply, and checks every
buffer's dtype, contiguity and size before handing it to C. ``tests/core/test_backend.py``
holds the two to ``np.allclose`` on single calls and on whole episodes.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from . import graph, kernel, observation
from .graph import Graph, Tables
from .observation import Frame
from .raster import RasterCoverage

BACKENDS = ("auto", "numpy", "c")


class NumpyBackend:
    """The numpy reference of every computation."""

    name = "numpy"

    def tables(self, pos: np.ndarray, comm_range: float, body_radius: float, k: int) -> Tables:
        return graph.tables(pos, comm_range, body_radius, k)

    def areas(
        self, coverage: Any, pos: np.ndarray, labels: np.ndarray, count: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        return coverage.areas(pos, labels, count)

    def sensor(self, target: shapely.Geometry, pos: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        return observation.target_sensor(target, pos, offsets)

    def observations(
        self,
        pv: np.ndarray,
        near: np.ndarray,
        sensor: np.ndarray,
        own_cov: np.ndarray,
        group_cov: np.ndarray,
        group_size: np.ndarray,
        frame: Frame,
    ) -> np.ndarray:
        return observation.build_observations(pv, near, sensor, own_cov, group_cov, group_size, frame)


_F64, _F32, _I64, _BOOL = (np.dtype(t) for t in (np.float64, np.float32, np.int64, np.bool_))


def _checked(arr: np.ndarray, dtype: np.dtype, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``arr`` itself, after checking it is a C-contiguous ``dtype`` array of ``shape`` (C reads or writes it)."""
    if type(arr) is not np.ndarray or arr.dtype != dtype or arr.shape != shape or not arr.flags.c_contiguous:
        got = f"{arr.dtype} {arr.shape}" if isinstance(arr, np.ndarray) else type(arr).__name__
        raise ValueError(
            f"C kernel buffer {what}: need a C-contiguous {np.dtype(dtype)} array of shape {shape}, got {got}"
        )
    return arr


def _f64(arr: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
    return _checked(np.ascontiguousarray(arr, dtype=_F64), _F64, shape, what)


def _i64(arr: np.ndarray, shape: tuple[int, ...], what: str, lo: int, hi: int) -> np.ndarray:
    """An int64 index buffer whose values C uses as indices: all in ``lo..hi - 1``."""
    arr = _checked(np.ascontiguousarray(arr, dtype=_I64), _I64, shape, what)
    if arr.size and (arr.min() < lo or arr.max() >= hi):
        raise ValueError(f"C kernel buffer {what}: values must lie in {lo}..{hi - 1}")
    return arr


class CBackend(NumpyBackend):
    """The C kernel where it applies, the numpy reference elsewhere.

    C computes the tables of swarms up to :data:`sandbox.core.graph.DENSE_LIMIT`
    agents (it examines every pair), the areas of a :class:`RasterCoverage`, the
    sensor of a polygon target and the observations.
    """

    name = "c"

    def __init__(self, module: Any) -> None:
        self.ffi, self.lib = module.ffi, module.lib
        self._raster: tuple[Any, Any] | None = None  # (coverage, its struct and the arrays it points into)
        self._rings: tuple[Any, Any, Any] | None = None  # (target, offsets, ddm_sensor's constant arguments)

    def _ptr(self, ctype: str, arr: np.ndarray) -> Any:
        return self.ffi.from_buffer(ctype, arr)

    def tables(self, pos: np.ndarray, comm_range: float, body_radius: float, k: int) -> Tables:
        n = len(pos)
        if n < 2 or n > graph.DENSE_LIMIT:
            return super().tables(pos, comm_range, body_radius, k)
        m = n * (n - 1) // 2
        labels = np.empty(n, dtype=np.int64)
        edges = np.empty((m, 2), dtype=np.int64)
        pairs = np.empty((m, 2), dtype=np.int64)
        near = np.empty((n, k), dtype=np.int64)
        counts = np.zeros(2, dtype=np.int64)
        ptr = self._ptr
        count = self.lib.ddm_tables(
            ptr("double[]", _f64(pos, (n, 2), "pos")),
            n,
            comm_range * comm_range,
            4.0 * body_radius * body_radius,
            2.0 * body_radius,
            k,
            ptr("int64_t[]", _checked(labels, _I64, (n,), "labels")),
            ptr("int64_t[]", _checked(edges, _I64, (m, 2), "edges")),
            ptr("int64_t[]", _checked(counts, _I64, (2,), "counts")),
            ptr("int64_t[]", _checked(pairs, _I64, (m, 2), "pairs")),
            ptr("int64_t[]", counts[1:]),
            ptr("int64_t[]", _checked(near, _I64, (n, k), "near")),
        )
        if count < 0:
            raise MemoryError("ddm_tables: out of memory")
        n_edges, n_pairs = counts.tolist()
        return Tables(Graph(edges[:n_edges], labels, int(count)), pairs[:n_pairs], near)

    def raster_handle(self, cov: RasterCoverage) -> Any:
        """The ``struct ddm_raster`` of ``cov`` (made once per coverage object; keeps its arrays alive)."""
        if self._raster is None or self._raster[0] is not cov:
            R = self.ffi.new("struct ddm_raster *")
            R.h, R.radius = cov.h, cov.radius
            R.origin_x, R.origin_y = (float(v) for v in cov.origin)
            R.u0, R.slack = cov.u0, cov.SLACK
            R.rc, R.span_rows0, R.row_stride = cov.r_cells, cov.span_rows0, cov.row_stride
            R.stop_x, R.stop_y = (int(v) for v in cov.stop)
            arrays = [
                _f64(a, a.shape, name) for a, name in ((cov.xs_pad, "xs"), (cov.ys_pad, "ys"), (cov.prefix, "prefix"))
            ]
            R.xs_pad, R.ys_pad, R.prefix = (self._ptr("double[]", a) for a in arrays)
            R.n_xs, R.n_ys, R.n_prefix = (len(a) for a in arrays)
            self._raster = (cov, (R, arrays))
        return self._raster[1][0]

    def areas(
        self, coverage: Any, pos: np.ndarray, labels: np.ndarray, count: int
    ) -> tuple[np.ndarray, np.ndarray, float]:
        if not isinstance(coverage, RasterCoverage):
            return super().areas(coverage, pos, labels, count)
        n = len(pos)
        comp = np.empty(count)
        own = np.empty(n)
        total = self.lib.ddm_raster(
            self.raster_handle(coverage),
            self._ptr("double[]", _f64(pos, (n, 2), "pos")),
            n,
            self._ptr("int64_t[]", _i64(labels, (n,), "labels", 0, count)),
            count,
            self._ptr("double[]", _checked(comp, _F64, (count,), "comp")),
            self._ptr("double[]", _checked(own, _F64, (n,), "own")),
        )
        if total < 0:
            raise MemoryError("ddm_raster: out of memory")
        return comp, own, float(total)

    def sensor(self, target: shapely.Geometry, pos: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        if target.geom_type != "Polygon":
            return super().sensor(target, pos, offsets)
        if self._rings is None or self._rings[0] is not target or self._rings[1] is not offsets:
            self._rings = (target, offsets, self._ring_buffers(target, offsets))
        (args, _), m = self._rings[2]
        n = len(pos)
        out = np.empty((n, m), dtype=np.bool_)
        ptr = self._ptr
        self.lib.ddm_sensor(
            ptr("double[]", _f64(pos, (n, 2), "pos")), n, *args, ptr("uint8_t[]", _checked(out, _BOOL, (n, m), "out"))
        )
        return out

    def _ring_buffers(self, target: shapely.Polygon, offsets: np.ndarray) -> tuple[tuple, int]:
        """The constant arguments of ``ddm_sensor`` for this target and these offsets, checked once."""
        rings = [np.asarray(target.exterior.coords)] + [np.asarray(r.coords) for r in target.interiors]
        xy = _f64(np.concatenate(rings), (sum(map(len, rings)), 2), "rings")
        start = _checked(np.cumsum([0] + [len(r) for r in rings]).astype(np.int64), _I64, (len(rings) + 1,), "starts")
        m = len(offsets)
        ox = _f64(offsets[:, 0], (m,), "ox")
        oy = _f64(offsets[:, 1], (m,), "oy")
        box = _f64(target.bounds, (4,), "box")
        arrays = (ox, oy, xy, start, box)  # kept alive with the pointers
        p = self._ptr
        args = (
            p("double[]", ox),
            p("double[]", oy),
            m,
            p("double[]", xy),
            p("int64_t[]", start),
            len(rings),
            p("double[]", box),
        )
        return (args, arrays), m

    def observations(
        self,
        pv: np.ndarray,
        near: np.ndarray,
        sensor: np.ndarray,
        own_cov: np.ndarray,
        group_cov: np.ndarray,
        group_size: np.ndarray,
        frame: Frame,
    ) -> np.ndarray:
        n, k = near.shape
        m = observation.OBS_SIZE - 15 - 5 * k  # the sensor's columns: OBS_SIZE less the other entries
        out = np.empty((n, observation.OBS_SIZE), dtype=np.float32)
        ptr = self._ptr
        self.lib.ddm_fill_obs(
            ptr("double[]", _f64(pv, (n, 4), "pv")),
            n,
            ptr("int64_t[]", _i64(near, (n, k), "near", -1, n)),
            k,
            ptr("uint8_t[]", _checked(sensor, _BOOL, (n, m), "sensor")),
            m,
            ptr("double[]", _f64(own_cov, (n,), "own_cov")),
            ptr("double[]", _f64(group_cov, (n,), "group_cov")),
            ptr("double[]", _f64(group_size, (n,), "group_size")),
            ptr("double[]", _checked(frame.flat, _F64, (14,), "head")),
            frame.radius,
            frame.comm_range,
            frame.vmax,
            observation.OBS_SIZE,
            ptr("float[]", _checked(out, _F32, (n, observation.OBS_SIZE), "out")),
        )
        return out


def make_backend(name: str = "auto") -> NumpyBackend:
    """``"numpy"``, ``"c"`` (the built kernel, or ValueError saying why not) or ``"auto"`` (C when built)."""
    if name not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {name!r}")
    if name == "numpy":
        return NumpyBackend()
    module, why = kernel.load()
    if module is not None:
        return CBackend(module)
    if name == "c":
        raise ValueError(f"backend 'c' is not available: {why}")
    return NumpyBackend()
