"""``python -m sandbox.core.build_kernel [--force] [-v]``: compile the fast path's C kernel.

Does nothing when the built kernel matches its source (``make`` runs this
every time). A failed build prints one line and exits 1; the package still
works without the kernel, on the numpy path.
"""

from __future__ import annotations

import sys
from pathlib import Path

from . import kernel


def main(argv: list[str]) -> int:
    if kernel.available() and "--force" not in argv:
        print(f"sandbox.core.kernel: up to date ({kernel.status()})")
        return 0
    try:
        path = kernel.build(verbose="-v" in argv)
    except Exception as exc:  # no compiler, no Python headers
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        print(
            f"sandbox.core.kernel: build failed ({type(exc).__name__}: {first}); the numpy path will run",
            file=sys.stderr,
        )
        return 1
    where = path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path
    print(f"sandbox.core.kernel: built {where}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
