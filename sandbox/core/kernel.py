"""Building and loading the optional C kernel (``sandbox/core/_kernel.c``).

``python -m sandbox.core.build_kernel`` compiles it with cffi (installed with
pymunk) and the machine's C compiler into ``sandbox/core/_ddmdac_kernel*.so``.
Nothing is loaded at import: :func:`load` is called once, when an env is built
with ``backend="auto"`` or ``"c"`` (see :mod:`sandbox.core.backend`, the only
caller of the C functions).
"""

from __future__ import annotations

import hashlib
import importlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

#: every C file of the module, compiled as one unit in this order
SOURCES = tuple(Path(__file__).with_name(name) for name in ("_kernel.c", "_gap_kernel.c", "_work_kernel.c"))
MODULE = "_ddmdac_kernel"

CDEF = """
struct ddm_raster {
    double h, radius, origin_x, origin_y, u0, slack;
    int64_t rc, stop_x, stop_y, span_rows0, row_stride, n_xs, n_ys, n_prefix;
    const double *xs_pad, *ys_pad, *prefix;
};
struct ddm_work {
    int64_t cap, dense_cap, k, n_sensor, obs_size;
    int64_t obs_stride, n_gap;
    const float *gap_x, *gap_y;
    double gap_area;
    double cr2, cb2, rr;
    double offset_x, offset_y, disk_area, target_area, radius, comm_range, vmax;
    const double *head;
    const struct ddm_raster *raster;
    const double *ox, *oy, *ring_xy, *box;
    const int64_t *ring_start;
    int64_t n_rings;
    double *pos, *pv, *local;
    int64_t *labels, *edges, *pairs, *near, *sizes;
    double *comp, *own, *scalars;
    uint8_t *sensor;
    float *obs;
    int64_t *hits;
    double *reward;
    int64_t max_pairs;
    double discount;
    int64_t count, n_edges, n_pairs, largest;
    double total;
};
int64_t ddm_work_tables(struct ddm_work *W, int64_t n);
int64_t ddm_work_finish(struct ddm_work *W, int64_t n);
const char *ddm_digest(void);
"""

CFLAGS = ["-O3", "-std=c99"]  # -O3 vectorizes the gap view's loops; no fast-math: numpy's results to the bit


def source_digest() -> str:
    """Hash of what the built module is made from (C source, declarations, flags)."""
    h = hashlib.sha256(b"".join(path.read_bytes() for path in SOURCES))
    h.update(CDEF.encode())
    h.update(" ".join(CFLAGS).encode())
    return h.hexdigest()[:16]


def build(verbose: bool = False) -> Path:
    """Compile the kernel next to this file (atomically: a failed build leaves the old one)."""
    import cffi

    ffi = cffi.FFI()
    ffi.cdef(CDEF)
    src = "\n".join(path.read_text() for path in SOURCES)
    src += f'\nconst char *ddm_digest(void) {{ return "{source_digest()}"; }}\n'
    ffi.set_source(MODULE, src, extra_compile_args=CFLAGS, libraries=["m"])
    here = Path(__file__).parent
    with tempfile.TemporaryDirectory(prefix="ddmdac-kernel-") as tmp:
        built = Path(ffi.compile(tmpdir=tmp, verbose=verbose))
        target = here / built.name
        part = here / (built.name + ".part")
        shutil.copyfile(built, part)
        os.replace(part, target)
    return target


_loaded: tuple[Any, str] | None = None


def load() -> tuple[Any, str]:
    """(the compiled module or None, one line saying which and why), found once per process.

    None when ``DDMDAC_KERNEL=0`` is set, when the kernel is not built, or when
    the built file is older than the source.
    """
    global _loaded
    if _loaded is None:
        _loaded = _find()
    return _loaded


def _find() -> tuple[Any, str]:
    if os.environ.get("DDMDAC_KERNEL", "1") == "0":
        return None, "off (DDMDAC_KERNEL=0): numpy backend"
    try:
        mod = importlib.import_module(f"{__package__}.{MODULE}")
    except ImportError:
        return None, "not built (run `make kernel`): numpy backend"
    built = mod.ffi.string(mod.lib.ddm_digest()).decode()
    if built != source_digest():
        return None, "stale (older than its C sources; run `make kernel`): numpy backend"
    return mod, f"C kernel {built}"


def available() -> bool:
    """Whether the built kernel can be loaded."""
    return load()[0] is not None


def status() -> str:
    """One line: whether the C kernel can run, or why not."""
    return load()[1]
