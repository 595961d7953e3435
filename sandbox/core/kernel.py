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

#: what Python calls, besides the structs it fills (:func:`cdef` adds those, read from the C sources)
ENTRY_POINTS = """
int64_t ddm_work_tables(struct ddm_work *W, int64_t n);
int64_t ddm_work_finish(struct ddm_work *W, int64_t n);
const char *ddm_digest(void);
"""
#: the structs Python allocates and fills, each declared once, in the C file that uses it
STRUCTS = (("_kernel.c", "ddm_raster"), ("_work_kernel.c", "ddm_work"))


def cdef() -> str:
    """cffi's declarations: the structs as the C sources declare them, then the entry points."""
    import re

    parts = []
    for name, struct in STRUCTS:
        text = Path(__file__).with_name(name).read_text()
        found = re.search(rf"^struct {struct} {{\n.*?^}};$", text, re.S | re.M)
        if found is None:
            raise RuntimeError(f"{name}: no declaration of struct {struct}")
        parts.append(found.group(0))
    return "\n".join(parts) + ENTRY_POINTS


CFLAGS = ["-O3", "-std=c99"]  # -O3 vectorizes the gap view's loops; no fast-math: numpy's results to the bit


def source_digest() -> str:
    """Hash of what the built module is made from (C source, declarations, flags)."""
    h = hashlib.sha256(b"".join(path.read_bytes() for path in SOURCES))
    h.update(cdef().encode())
    h.update(" ".join(CFLAGS).encode())
    return h.hexdigest()[:16]


def build(verbose: bool = False) -> Path:
    """Compile the kernel next to this file (atomically: a failed build leaves the old one)."""
    import cffi

    ffi = cffi.FFI()
    ffi.cdef(cdef())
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
