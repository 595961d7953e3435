"""The fast path's optional C kernel: neighbour tables, raster coverage, target sensor, observations.

``python -m sandbox.core.build_kernel`` compiles ``sandbox/_kernel.c`` with cffi (already
installed: pymunk depends on it) and the machine's C compiler into
``sandbox/_ddmdac_kernel*.so``; ``make demo``/``make test`` do this by
themselves. Each C function does what one Python function does, on the same
floats in the same order (see the C file's header), so results do not depend
on whether it is there: without it, or with ``DDMDAC_KERNEL=0`` in the
environment, or when the built file is older than the source, the numpy and
plain-Python code runs instead. :func:`status` says which, and why.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

SOURCE = Path(__file__).with_name("_kernel.c")
MODULE = "_ddmdac_kernel"

CDEF = """
struct ddm_raster {
    double h, radius, origin_x, origin_y, u0, slack;
    int64_t rc, stop_x, stop_y, span_rows0, row_stride, n_xs, n_ys, n_prefix;
    const double *xs_pad, *ys_pad, *prefix;
};
int64_t ddm_tables(const double *pv, int64_t n, double cr2, double cb2, double rr, int64_t k,
                   int64_t *labels, int64_t *edges, int64_t *n_edges, int64_t *pairs,
                   int64_t *n_pairs, int64_t *near);
int ddm_fill_obs(const double *pv, int64_t n, const int64_t *near, int64_t k,
                  const uint8_t *sensor, int64_t n_sensor, const double *own, double disk_area,
                  const double *comp, const int64_t *labels, int64_t count, double t_area,
                  const double *head, double radius, double comm_range, double vmax,
                  int64_t obs_size, float *out);
double ddm_raster(const struct ddm_raster *R, const double *pos, int64_t n, const int64_t *labels,
                  int64_t count, int want_total, int separated, double *comp, double *own);
void ddm_sensor(const double *pos, int64_t n, const double *ox, const double *oy, int64_t m,
                const double *xy, const int64_t *start, int64_t n_rings, const double *box, uint8_t *out);
const char *ddm_digest(void);
"""

#: Compiler flags: optimized, but no FMA contraction (it would change the floats).
CFLAGS = ["-O2", "-ffp-contract=off", "-fno-fast-math", "-std=c99"]


def source_digest() -> str:
    """Hash of what the built module is made from (C source, declarations, flags)."""
    h = hashlib.sha256(SOURCE.read_bytes())
    h.update(CDEF.encode())
    h.update(" ".join(CFLAGS).encode())
    return h.hexdigest()[:16]


def build(verbose: bool = False) -> Path:
    """Compile the kernel next to this file (atomically: a failed build leaves the old one)."""
    import cffi

    ffi = cffi.FFI()
    ffi.cdef(CDEF)
    digest = source_digest()
    src = SOURCE.read_text() + f'\nconst char *ddm_digest(void) {{ return "{digest}"; }}\n'
    ffi.set_source(MODULE, src, extra_compile_args=CFLAGS, libraries=["m"])
    here = Path(__file__).parent
    with tempfile.TemporaryDirectory(prefix="ddmdac-kernel-") as tmp:
        built = Path(ffi.compile(tmpdir=tmp, verbose=verbose))
        target = here / built.name
        part = here / (built.name + ".part")
        shutil.copyfile(built, part)
        os.replace(part, target)
    return target


_STATUS = "not loaded"


def _load() -> Any:
    global _STATUS
    if os.environ.get("DDMDAC_KERNEL", "1") == "0":
        _STATUS = "off (DDMDAC_KERNEL=0): numpy path"
        return None
    try:
        mod = importlib.import_module(f"{__package__}.{MODULE}")
    except ImportError:
        _STATUS = "not built (run `make kernel`): numpy path"
        return None
    built = mod.ffi.string(mod.lib.ddm_digest()).decode()
    if built != source_digest():
        _STATUS = "stale (older than sandbox/_kernel.c; run `make kernel`): numpy path"
        return None
    _STATUS = f"C kernel {built}"
    return mod


_mod = _load()
ffi = _mod.ffi if _mod is not None else None
lib = _mod.lib if _mod is not None else None


def available() -> bool:
    return lib is not None


def status() -> str:
    """One line: whether the C kernel runs, or why not."""
    return _STATUS


@contextlib.contextmanager
def disabled() -> Iterator[None]:
    """Run the numpy path inside the block (for side-by-side figures and tests)."""
    global lib
    saved, lib = lib, None
    try:
        yield
    finally:
        lib = saved


def _buf(ctype: str, arr: np.ndarray) -> Any:
    return ffi.from_buffer(ctype, arr)


def tables(
    pv: np.ndarray, comm_range: float, body_radius: float, k: int
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, np.ndarray]:
    """``env._small_tables_xy`` on (n, 4) rows of x, y, vx, vy: (edges (E, 2), labels,
    count, collision pairs (P, 2), neighbour table (n, k)) as int64 arrays."""
    pv = np.ascontiguousarray(pv, dtype=np.float64)
    n = len(pv)
    r = float(body_radius)
    cb = 2 * r
    m = max(n * (n - 1) // 2, 1)
    labels = np.empty(n, dtype=np.int64)
    edges = np.empty((m, 2), dtype=np.int64)
    pairs = np.empty((m, 2), dtype=np.int64)
    near = np.empty((n, k), dtype=np.int64)
    counts = np.zeros(2, dtype=np.int64)
    cnt = _buf("int64_t[]", counts)
    count = lib.ddm_tables(
        _buf("double[]", pv),
        n,
        comm_range * comm_range,
        cb * cb,
        r + r,
        k,
        _buf("int64_t[]", labels),
        _buf("int64_t[]", edges),
        cnt,
        _buf("int64_t[]", pairs),
        cnt + 1,
        _buf("int64_t[]", near),
    )
    if count < 0:
        raise MemoryError("ddm_tables: out of memory")
    ne, npairs = counts.tolist()
    return edges[:ne], labels, int(count), pairs[:npairs], near


def fill_obs(
    pv: np.ndarray,
    near: np.ndarray,
    sensor: np.ndarray,
    own: np.ndarray,
    disk_area: float,
    comp: np.ndarray,
    labels: np.ndarray,
    count: int,
    t_area: float,
    head: np.ndarray,
    radius: float,
    comm_range: float,
    vmax: float,
    obs_size: int,
) -> np.ndarray:
    """``env._fill_observations`` (bit for bit): group coverage is ``comp[labels] / t_area``,
    own coverage ``own / disk_area``; ``head`` is ``_obs_head``'s three arrays concatenated."""
    n, k = near.shape
    out = np.empty((n, obs_size), dtype=np.float32)
    sensor = np.ascontiguousarray(sensor, dtype=np.uint8).reshape(n, -1)
    status = lib.ddm_fill_obs(
        _buf("double[]", np.ascontiguousarray(pv, dtype=np.float64)),
        n,
        _buf("int64_t[]", np.ascontiguousarray(near, dtype=np.int64)),
        k,
        _buf("uint8_t[]", sensor),
        sensor.shape[1],
        _buf("double[]", np.ascontiguousarray(own, dtype=np.float64)),
        disk_area,
        _buf("double[]", np.ascontiguousarray(comp, dtype=np.float64)),
        _buf("int64_t[]", np.ascontiguousarray(labels, dtype=np.int64)),
        count,
        t_area,
        _buf("double[]", head),
        radius,
        comm_range,
        vmax,
        obs_size,
        _buf("float[]", out),
    )
    if status < 0:
        raise MemoryError("ddm_fill_obs: out of memory")
    return out


def polygon_rings(poly: Any) -> tuple:
    """A shapely Polygon as :func:`sensor` reads it: (vertices (V, 2), ring starts, bounding box)."""
    rings = [np.asarray(poly.exterior.coords, dtype=np.float64)]
    rings += [np.asarray(r.coords, dtype=np.float64) for r in poly.interiors]
    xy = np.ascontiguousarray(np.concatenate(rings))
    start = np.cumsum([0] + [len(r) for r in rings]).astype(np.int64)
    box = np.array(poly.bounds, dtype=np.float64)
    return (xy, start, box, _buf("double[]", xy), _buf("int64_t[]", start), len(rings), _buf("double[]", box))


def sensor(rings: tuple, pos: np.ndarray, ox: np.ndarray, oy: np.ndarray) -> np.ndarray:
    """``shapely.contains_xy(poly, pos[:, :1] + ox, pos[:, 1:2] + oy)`` as (n, m) bools, with
    ``rings`` from :func:`polygon_rings`. The same answers except, in principle, for points
    within rounding of an edge (shapely decides those with exact arithmetic)."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    n, m = len(pos), len(ox)
    out = np.empty((n, m), dtype=np.bool_)
    lib.ddm_sensor(
        _buf("double[]", pos),
        n,
        _buf("double[]", ox),
        _buf("double[]", oy),
        m,
        rings[3],
        rings[4],
        rings[5],
        rings[6],
        _buf("uint8_t[]", out),
    )
    return out


def raster_struct(cov: Any) -> Any:
    """A ``struct ddm_raster`` for a :class:`geometry.RasterCoverage` (keeps its arrays alive)."""
    R = ffi.new("struct ddm_raster *")
    R.h, R.radius = cov.h, cov.radius
    R.origin_x, R.origin_y = float(cov.origin[0]), float(cov.origin[1])
    R.u0, R.slack = cov._u0, cov._SLACK
    R.rc = cov._r_cells
    R.stop_x, R.stop_y = (int(v) for v in cov._c_stop)
    R.span_rows0 = int(cov._span_rows[0])
    R.row_stride = cov._row_stride
    keep = [np.ascontiguousarray(a, dtype=np.float64) for a in (cov._xs_pad, cov._ys_pad, cov._prefix)]
    bufs = [_buf("double[]", a) for a in keep]
    R.xs_pad, R.ys_pad, R.prefix = bufs
    R.n_xs, R.n_ys, R.n_prefix = (len(a) for a in keep)
    return (R, keep, bufs)


def raster_areas(
    handle: Any, pos: np.ndarray, labels: np.ndarray, count: int, total: bool, separated: bool
) -> tuple[np.ndarray, np.ndarray, float]:
    """``RasterCoverage.areas`` through the kernel (``handle`` from :func:`raster_struct`)."""
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    n = len(pos)
    comp = np.empty(count)
    own = np.empty(n)
    t = lib.ddm_raster(
        handle[0],
        _buf("double[]", pos),
        n,
        _buf("int64_t[]", np.ascontiguousarray(labels, dtype=np.int64)),
        count,
        bool(total),
        bool(separated),
        _buf("double[]", comp),
        _buf("double[]", own),
    )
    if t < 0:
        raise MemoryError("ddm_raster: out of memory")
    return comp, own, float(t)
