"""The hot computations of a step, chosen once per env: numpy, or the C kernel.

A step's evaluation has two calls, with the comm-link faults and pymunk's
contacts between them (they change the tables, see ``CoverageEnv._evaluate``):

* ``tables(pos, ...)``: comm graph, reachable sets, collision pairs and the
  neighbour table (:func:`sandbox.core.graph.tables`);
* ``evaluate(pv, tab, pairs, ...)``: the covered areas (``coverage.areas``),
  the agents per component, the target sensor
  (:func:`sandbox.core.observation.target_sensor`), the observations
  (:func:`sandbox.core.observation.build_observations`, then the gap view,
  :func:`sandbox.core.observation.gap_view`, the fleet share, the meeting point and the open view,
  :func:`sandbox.core.observation.open_view`, both from :func:`sandbox.core.observation.coverage_views`,
  the cover ratio and the cell view, :func:`sandbox.core.observation.cell_view`),
  the penalty and reward
  (:mod:`sandbox.core.reward`), the collisions per agent and the largest
  component (:func:`sandbox.core.graph.component_key`), as one :class:`Outcome`.

:class:`NumpyBackend` is the reference: it calls those functions.
:class:`CBackend` runs the same computations with ``_kernel.c`` where they
apply, on one set of buffers it allocates and checks once (:class:`sandbox.core.work.Work`) and
reuses every step; the C code checks ``n`` and the index values against the
sizes recorded with the buffers before it writes (the C code of the gap, open and cell views,
``_gap_kernel.c``, runs inside ``ddm_work_finish``). ``tests/core/test_backend.py`` holds
the two to ``np.allclose`` on single calls and on whole episodes.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import shapely

from . import graph, kernel, observation
from .graph import Graph, Tables, component_key
from .observation import Frame
from .raster import RasterCoverage
from .reward import collision_penalty, coverage_reward
from .work import F32, F64, I64, Work, checked, f64

BACKENDS = ("auto", "numpy", "c")
#: the observation columns the C kernel leaves to Python (between its fleet share and its open view, and after it)
MEET = observation.OBS_SLICES["meeting_point"]
COVER = observation.OBS_SLICES["cover_ratio"].start


class Outcome(NamedTuple):
    """What :meth:`NumpyBackend.evaluate` returns."""

    comp: np.ndarray  # (count,) mu(z) per component (Eqs. 3-6)
    own: np.ndarray  # (n,) mu(T & own disk) per agent
    total: float  # mu(T & all disks)
    sizes: np.ndarray  # (count,) int64 agents per component
    obs: np.ndarray  # (n, OBS_SIZE) float32 observations
    reward: np.ndarray  # (n,) Eq. 9
    hits: np.ndarray  # (n,) int64 collision pairs each agent is in
    largest: int  # the largest component (graph.largest_component's order), -1 when there is none


class NumpyBackend:
    """The numpy reference of every computation."""

    name = "numpy"

    def tables(self, pos: np.ndarray, comm_range: float, body_radius: float, k: int) -> Tables:
        return graph.tables(pos, comm_range, body_radius, k)

    def evaluate(
        self,
        pv: np.ndarray,
        tab: Tables,
        pairs: np.ndarray,
        coverage: Any,
        offset: np.ndarray,
        offsets: np.ndarray,
        frame: Frame,
        disk_area: float,
        target_area: float,
        discount: float,
        gaps: tuple[np.ndarray, float],
    ) -> Outcome:
        """Everything after the tables for the agents ``pv`` ((n, 4) x, y, vx, vy), see :class:`Outcome`.

        ``pairs``: the colliding pairs (Eq. 8); ``coverage`` works in the target's
        frame (world positions less ``offset``); ``offsets`` are the sensor's sample
        points (:func:`sandbox.core.observation.sensor_offsets`); ``gaps``: the gap
        view's points in the target's frame and the area each stands for.
        """
        labels, count = tab.graph.labels, tab.graph.count
        local = pv[:, 0:2] - offset
        comp, own, total = coverage.areas(local, labels, count)  # Eqs. 3-6
        sizes = np.bincount(labels, minlength=count)
        group = comp[labels]
        sensor = observation.target_sensor(coverage.target, local, offsets)
        k = tab.near.shape[1]
        obs = observation.build_observations(
            pv, tab.near, sensor, own / disk_area, group / target_area, (sizes[labels] - 1) / k, frame
        )
        gap, opened = observation.coverage_views(local, labels, gaps[0], frame.radius, gaps[1])
        fleet = (sizes[labels] / len(pv)).astype(np.float32)[:, None]
        meet = observation.meeting_offsets(pv, frame)
        cover = np.full((len(pv), 1), observation.cover_ratio(len(pv), disk_area, target_area), dtype=np.float32)
        cell = observation.cell_view(local, labels, gaps[0], frame.radius, gaps[1])
        obs = np.concatenate([obs, gap, fleet, meet, opened, cover, cell], axis=1)
        penalty = collision_penalty(len(pv), pairs, labels, discount)  # Eqs. 7-8
        reward = coverage_reward(penalty, group, target_area)  # Eq. 9
        hits = np.bincount(pairs.ravel(), minlength=len(pv))
        largest = int(np.argmax(component_key(sizes, comp))) if count else -1
        return Outcome(comp, own, total, sizes, obs, reward, hits, largest)


class CBackend(NumpyBackend):
    """The C kernel where it applies, the numpy reference elsewhere.

    C computes the tables of swarms up to :data:`sandbox.core.graph.DENSE_LIMIT`
    agents (it examines every pair), the areas of a :class:`RasterCoverage`, the
    sensor of a polygon target, the component sizes and the observations.
    """

    name = "c"

    def __init__(self, module: Any) -> None:
        self.ffi, self.lib = module.ffi, module.lib
        self._work: Work | None = None
        self._rasters: tuple[Any, Any] | None = None  # (coverage, its struct and the arrays it points into)
        self._rings: tuple[Any, Any, Any] | None = None  # (target, offsets, ddm_sensor's constant arguments)

    def _work_for(self, n: int, k: int) -> Work:
        """Buffers for ``n`` agents and ``k`` neighbour slots (grown to the next power of two when short)."""
        w = self._work
        if w is None or n > w.cap or k != w.k:
            w = self._work = Work(self.ffi, max(16, 1 << max(0, n - 1).bit_length()), k)
        return w

    def tables(self, pos: np.ndarray, comm_range: float, body_radius: float, k: int) -> Tables:
        n = len(pos)
        if n > graph.DENSE_LIMIT:
            return super().tables(pos, comm_range, body_radius, k)
        w = self._work_for(n, k)
        if pos.shape != (n, 2):
            raise ValueError(f"pos: need shape {(n, 2)}, got {pos.shape}")
        w.pos[:n] = pos
        S = w.struct
        S.cr2, S.cb2, S.rr = comm_range * comm_range, 4.0 * body_radius * body_radius, 2.0 * body_radius
        count = self.lib.ddm_work_tables(S, n)
        if count < 0:
            raise MemoryError("ddm_work_tables: out of memory") if count == -1 else ValueError("ddm_work_tables")
        n_edges, n_pairs = S.n_edges, S.n_pairs
        edges, labels = w.edges[:n_edges].copy(), w.labels[:n].copy()
        w.tab = Tables(Graph(edges, labels, int(count)), w.pairs[:n_pairs].copy(), w.near[:n].copy())
        w.held_pairs = w.tab.pairs
        return w.tab

    def evaluate(
        self,
        pv: np.ndarray,
        tab: Tables,
        pairs: np.ndarray,
        coverage: Any,
        offset: np.ndarray,
        offsets: np.ndarray,
        frame: Frame,
        disk_area: float,
        target_area: float,
        discount: float,
        gaps: tuple[np.ndarray, float],
    ) -> Outcome:
        n, k = tab.near.shape
        w = self._work_for(n, k)
        if pv.shape != (n, 4):
            raise ValueError(f"pv: need shape {(n, 4)}, got {pv.shape}")
        w.pv[:n] = pv
        S = w.struct
        labels, count = tab.graph.labels, tab.graph.count
        if tab is not w.tab:  # tables made elsewhere (large swarms, cut links): into the buffers
            if labels.shape != (n,):
                raise ValueError(f"labels: need shape {(n,)}, got {labels.shape}")
            w.labels[:n] = labels
            w.near[:n] = tab.near
            S.count = count
        if pairs is not w.held_pairs:
            w.hold_pairs(pairs)
        S.offset_x, S.offset_y = float(offset[0]), float(offset[1])
        S.disk_area, S.target_area, S.discount = disk_area, target_area, discount
        at = w.attached
        if at is None or at[0] is not coverage or at[1] is not offsets or at[2] is not frame:
            at = self._attach(w, coverage, offsets, frame)
        raster, polygon = at[3], at[4]
        self._attach_gaps(w, n, *gaps)
        if not raster or not polygon:
            local = pv[:, 0:2] - offset
            if not raster:
                comp, own, total = coverage.areas(local, labels, count)
                w.comp[:count], w.own[:n] = comp, own
            if not polygon:
                w.sensor[:n] = observation.target_sensor(coverage.target, local, offsets)
        code = self.lib.ddm_work_finish(S, n)
        if code < 0:
            if code == -1:
                raise MemoryError("ddm_work_finish: out of memory")
            raise ValueError(f"ddm_work_finish: {'index out of range' if code == -3 else 'sizes disagree'}")
        if raster:
            comp, own, total = w.comp[:count].copy(), w.own[:n].copy(), S.total
        w.obs[:n, MEET] = observation.meeting_offsets(pv, frame)  # the values C leaves out
        w.obs[:n, COVER] = observation.cover_ratio(n, disk_area, target_area)
        return Outcome(
            comp,
            own,
            float(total),
            w.sizes[:count].copy(),
            w.obs[:n].copy(),
            w.reward[:n].copy(),
            w.hits[0, :n].copy(),
            S.largest,
        )

    def _attach(self, w: Work, coverage: Any, offsets: np.ndarray, frame: Frame) -> tuple:
        """Point ``w`` at the constants of this coverage, sensor and frame; ``w.attached`` becomes
        (coverage, offsets, frame, whether C computes the areas, whether C computes the sensor)."""
        self._attach_frame(w, frame)
        raster = isinstance(coverage, RasterCoverage)
        self._attach_raster(w, coverage if raster else None)
        polygon = self._attach_rings(w, coverage.target, offsets)
        w.attached = (coverage, offsets, frame, raster, polygon)
        return w.attached

    def _attach_gaps(self, w: Work, n: int, points: np.ndarray, point_area: float) -> None:
        """Point ``w`` at the gap view's points for ``n`` agents (:func:`observation.gap_sample`) as float32
        columns: converted once per target placement (and swarm size past ``GAP_PAIRS``)."""
        pts, area = observation.gap_sample(n, points, point_area)
        if w.gaps is not None and w.gaps[0] is points and w.gaps[1] == len(pts):
            return
        xy = checked(np.ascontiguousarray(np.asarray(pts, dtype=F32).T), F32, (2, len(pts)), "gap points")
        S = w.struct
        S.gap_x, S.gap_y = (self.ffi.from_buffer("float[]", row) for row in xy)
        S.n_gap, S.gap_area = len(pts), area
        w.gaps = (points, len(pts), xy)  # keeps xy, which gap_x and gap_y point into, alive

    def _attach_frame(self, w: Work, frame: Frame) -> None:
        if w.frame is not frame:
            S = w.struct
            S.head = self.ffi.from_buffer("double[]", checked(frame.flat, F64, (14,), "head"))
            S.radius, S.comm_range, S.vmax = frame.radius, frame.comm_range, frame.vmax
            w.frame = frame  # keeps frame.flat, which head points into, alive

    def _attach_raster(self, w: Work, cov: RasterCoverage | None) -> None:
        """Point ``w`` at the ``struct ddm_raster`` of ``cov`` (None: the caller writes the areas)."""
        if w.raster is cov and cov is not None:
            return
        w.struct.raster = self.ffi.NULL if cov is None else self._raster_handle(cov)
        w.raster = cov

    def _raster_handle(self, cov: RasterCoverage) -> Any:
        """The ``struct ddm_raster`` of ``cov`` (made once per coverage object; keeps its arrays alive)."""
        if self._rasters is None or self._rasters[0] is not cov:
            R = self.ffi.new("struct ddm_raster *")
            R.h, R.radius = cov.h, cov.radius
            R.origin_x, R.origin_y = (float(v) for v in cov.origin)
            R.u0, R.slack = cov.u0, cov.SLACK
            R.rc, R.span_rows0, R.row_stride = cov.r_cells, cov.span_rows0, cov.row_stride
            R.stop_x, R.stop_y = (int(v) for v in cov.stop)
            arrays = [
                f64(a, a.shape, name) for a, name in ((cov.xs_pad, "xs"), (cov.ys_pad, "ys"), (cov.prefix, "prefix"))
            ]
            R.xs_pad, R.ys_pad, R.prefix = (self.ffi.from_buffer("double[]", a) for a in arrays)
            R.n_xs, R.n_ys, R.n_prefix = (len(a) for a in arrays)
            self._rasters = (cov, (R, arrays))
        return self._rasters[1][0]

    def _attach_rings(self, w: Work, target: shapely.Geometry, offsets: np.ndarray) -> bool:
        """Point ``w`` at the sensor arguments of this target and these offsets; False (and no
        sensor in C) when the target is not one polygon or the offsets do not fit the buffers."""
        if w.rings is not None and w.rings[0] is target and w.rings[1] is offsets:
            return w.rings[2]
        S = w.struct
        in_c = target.geom_type == "Polygon" and offsets.shape == (S.n_sensor, 2)
        if not in_c:
            S.ox = self.ffi.NULL
        else:
            if self._rings is None or self._rings[0] is not target or self._rings[1] is not offsets:
                self._rings = (target, offsets, self._ring_buffers(target, offsets))
            (S.ox, S.oy, S.ring_xy, S.ring_start, S.n_rings, S.box), _ = self._rings[2]
        w.rings = (target, offsets, in_c)
        return in_c

    def _ring_buffers(self, target: shapely.Polygon, offsets: np.ndarray) -> tuple[tuple, tuple]:
        """The constant sensor arguments for this target and these offsets, checked once
        (the pointers, and the arrays they point into, kept alive with them)."""
        rings = [np.asarray(target.exterior.coords)] + [np.asarray(r.coords) for r in target.interiors]
        xy = f64(np.concatenate(rings), (sum(map(len, rings)), 2), "rings")
        start = checked(np.cumsum([0] + [len(r) for r in rings]).astype(np.int64), I64, (len(rings) + 1,), "starts")
        m = len(offsets)
        ox = f64(offsets[:, 0], (m,), "ox")
        oy = f64(offsets[:, 1], (m,), "oy")
        box = f64(target.bounds, (4,), "box")
        p = self.ffi.from_buffer
        args = (p("double[]", ox), p("double[]", oy), p("double[]", xy), p("int64_t[]", start), len(rings))
        return (*args, p("double[]", box)), (ox, oy, xy, start, box)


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
