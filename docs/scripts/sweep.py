"""Write the scenario sets of docs/training.md's section "The shipped free-form targets at other sizes".

python docs/scripts/sweep.py write DIR         # the sweep set: 4 freeform-* targets x 3, 12, 16, 32 UAVs x r 0.06, 0.08, 0.15
python docs/scripts/sweep.py write-held5 DIR   # held-out set 5: 6 held-out shapes x (3, r 0.06), (3, r 0.08), (5, r 0.06)
python docs/scripts/sweep.py write-held6 DIR   # held-out set 6: set 1's 6 shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)
python docs/scripts/sweep.py write-held7 DIR   # held-out set 7: 6 shapes of sets 2-3 x (3, 0.15), (12, 0.06), (16, 0.15), (32, 0.15)
python docs/scripts/sweep.py write-held8 DIR   # held-out set 8: 6 shapes x (3, 0.15), (12, 0.15), (16, 0.08), (32, 0.15)
python docs/scripts/sweep.py write-held9 DIR   # held-out set 9: 6 shapes x (3, 0.15), (12, 0.08), (16, 0.15), (32, 0.06)
python docs/scripts/sweep.py write-held10 DIR  # held-out set 10: set 6's shapes x (3, 0.15), (12, 0.08), (16, 0.15), (32, 0.06)
python docs/scripts/sweep.py write-held11 DIR  # held-out set 11: set 7's shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)
python docs/scripts/sweep.py write-held12 DIR  # held-out set 12: set 9's shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)
python docs/scripts/sweep.py write-held13 DIR  # held-out set 13: 6 new shapes x (3, 0.06), (12, 0.08), (16, 0.15), (32, 0.15)
python docs/scripts/sweep.py write-held14 DIR  # held-out set 14: 6 new shapes x (3, 0.08), (12, 0.15), (16, 0.08), (32, 0.15)
python docs/scripts/sweep.py write-held15 DIR  # held-out set 15: 6 new shapes x (3, 0.15), (12, 0.06), (16, 0.15), (32, 0.15)
python docs/scripts/sweep.py write-held16 DIR  # held-out set 16: 6 new shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)
python docs/scripts/sweep.py write-held17 DIR  # held-out set 17: 6 new shapes x (3, 0.06), (12, 0.15), (16, 0.08), (32, 0.15)
python docs/scripts/sweep.py write-held18 DIR  # held-out set 18: 6 new shapes x (3, 0.08), (12, 0.06), (16, 0.15), (32, 0.15)
python docs/scripts/sweep.py write-held19 DIR  # held-out set 19: 6 new shapes x (3, 0.15), (12, 0.08), (16, 0.06), (32, 0.15)
python docs/scripts/sweep.py write-held20 DIR  # held-out set 20: 6 new shapes x (3, 0.15), (12, 0.06), (16, 0.15), (32, 0.08)
python docs/scripts/sweep.py write-held21 DIR  # held-out set 21: 6 new shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)
python docs/scripts/sweep.py write-held22 DIR  # held-out set 22: 6 new shapes x (3, 0.06), (12, 0.08), (16, 0.15), (32, 0.08)
python docs/scripts/sweep.py write-held23 DIR  # held-out set 23: 6 new shapes x (3, 0.06), (12, 0.15), (16, 0.08), (32, 0.06)
python docs/scripts/sweep.py write-held24 DIR  # held-out set 24: 6 new shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)
python docs/scripts/sweep.py write-held25 DIR  # held-out set 25: 6 new shapes x (3, 0.06), (12, 0.08), (16, 0.15), (32, 0.06)
python docs/scripts/sweep.py write-held26 DIR  # held-out set 26: 6 new shapes x (3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)
python docs/scripts/sweep.py write-held27 DIR  # held-out set 27: 6 new shapes x (3, 0.15), (12, 0.08), (16, 0.06), (32, 0.08)
python docs/scripts/sweep.py write-held28 DIR  # held-out set 28: 6 new shapes x (3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)
python docs/scripts/sweep.py write-held29 DIR  # held-out set 29: 6 new shapes x (3, 0.06), (12, 0.06), (16, 0.15), (32, 0.08)
python docs/scripts/sweep.py write-held30 DIR  # held-out set 30: 6 new shapes x (3, 0.08), (12, 0.08), (16, 0.15), (32, 0.06)
python docs/scripts/sweep.py write-held31 DIR  # held-out set 31: 6 new shapes x (3, 0.06), (12, 0.15), (16, 0.08), (32, 0.08)
python docs/scripts/sweep.py write-held32 DIR  # held-out set 32: 6 new shapes x (3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)

Each file is the shipped scenario with ``count``, ``coverage_radius`` and ``name`` replaced, everything
else (target, comm range, episode) as shipped; the file names are ``sw-SHAPE-nN-rR.toml``. The shapes of
sets 13 to 32 (:data:`NEW_SHAPES`, :data:`SET14_SHAPES` to :data:`SET32_SHAPES`, sets 21-26 in
``drawn_shapes_21.py``, sets 27 to 30 in ``drawn_shapes_27.py``, sets 31 and 32 in ``drawn_shapes_31.py``) are no shipped
scenario's: each is ``holdout3-n8-r010-h`` with its target and comm range replaced.
"""

from __future__ import annotations

import sys
from pathlib import Path

from drawn_shapes import (
    NEW_SHAPES,
    SET14_SHAPES,
    SET15_SHAPES,
    SET16_SHAPES,
    SET17_SHAPES,
    SET18_SHAPES,
    SET19_SHAPES,
    SET20_SHAPES,
)
from drawn_shapes_21 import (
    SET21_SHAPES,
    SET22_SHAPES,
    SET23_SHAPES,
    SET24_SHAPES,
    SET25_SHAPES,
    SET26_SHAPES,
)
from drawn_shapes_27 import SET27_SHAPES, SET28_SHAPES, SET29_SHAPES, SET30_SHAPES
from drawn_shapes_31 import DRAWN, SET31_SHAPES, SET32_SHAPES

from sandbox.core.catalog import load
from sandbox.core.scenario import Scenario
from sandbox.core.scenario_toml import scenario_to_toml
from sandbox.files import atomic_write_bytes

#: held-out set 1's six shipped shapes, which sets 6 and 10 fly at other sizes
HELD1_SHAPES = (
    "holdout-n12-frame",
    "holdout-n16-cross",
    "holdout-n3-square",
    "holdout-n32-r006-rooms",
    "holdout-r008-n8-s",
    "holdout-r015-n4-hexagon",
)
#: held-out set 7's six shipped shapes, which set 11 flies at other sizes
HELD7_SHAPES = (
    "holdout2-n16-r006-frame",
    "holdout2-n20-r006-triangle",
    "holdout2-n32-r008-big-l",
    "holdout3-n12-r006-comb",
    "holdout3-n3-r015-rooms",
    "holdout3-n32-r006-plus",
)
#: held-out set 9's six shipped shapes, which set 12 flies at other sizes
HELD9_SHAPES = (
    "gen-n12-l",
    "gen-n16-square",
    "gen-n3-triangle",
    "gen-r015-n6",
    "paper-exp2-1x1",
    "holdout3-n20-r008-ring",
)


#: each command's set: the shipped scenarios whose targets it takes, and the (UAVs, radius) sizes it flies them at
SETS: dict[str, tuple[tuple[str, ...], list[tuple[int, float]]]] = {
    "write": (
        ("freeform-l-shape", "freeform-ring-lake", "freeform-star", "freeform-u-valley"),
        [(n, r) for n in (3, 12, 16, 32) for r in (0.06, 0.08, 0.15)],
    ),
    "write-held5": (
        ("holdout2-n3-r015-pentagon", "holdout2-n8-r010-dumbbell", "holdout2-n12-r008-zigzag",
         "holdout3-n8-r010-h", "holdout3-n16-r008-c-loop", "holdout3-n20-r008-ring"),
        [(3, 0.06), (3, 0.08), (5, 0.06)],
    ),
    "write-held6": (HELD1_SHAPES, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)]),
    "write-held7": (HELD7_SHAPES, [(3, 0.15), (12, 0.06), (16, 0.15), (32, 0.15)]),
    "write-held8": (
        ("gen-r006-n10", "gen-n32-r008", "holdout2-n12-r008-zigzag",
         "holdout2-n8-r010-dumbbell", "holdout3-n8-r010-h", "holdout3-n16-r008-c-loop"),
        [(3, 0.15), (12, 0.15), (16, 0.08), (32, 0.15)],
    ),
    "write-held9": (HELD9_SHAPES, [(3, 0.15), (12, 0.08), (16, 0.15), (32, 0.06)]),
    "write-held10": (HELD1_SHAPES, [(3, 0.15), (12, 0.08), (16, 0.15), (32, 0.06)]),
    "write-held11": (HELD7_SHAPES, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)]),
    "write-held12": (HELD9_SHAPES, [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)]),
    "write-held13": (tuple(NEW_SHAPES), [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.15)]),
    "write-held14": (tuple(SET14_SHAPES), [(3, 0.08), (12, 0.15), (16, 0.08), (32, 0.15)]),
    "write-held15": (tuple(SET15_SHAPES), [(3, 0.15), (12, 0.06), (16, 0.15), (32, 0.15)]),
    "write-held16": (tuple(SET16_SHAPES), [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
    "write-held17": (tuple(SET17_SHAPES), [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.15)]),
    "write-held18": (tuple(SET18_SHAPES), [(3, 0.08), (12, 0.06), (16, 0.15), (32, 0.15)]),
    "write-held19": (tuple(SET19_SHAPES), [(3, 0.15), (12, 0.08), (16, 0.06), (32, 0.15)]),
    "write-held20": (tuple(SET20_SHAPES), [(3, 0.15), (12, 0.06), (16, 0.15), (32, 0.08)]),
    "write-held21": (tuple(SET21_SHAPES), [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
    "write-held22": (tuple(SET22_SHAPES), [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.08)]),
    "write-held23": (tuple(SET23_SHAPES), [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.06)]),
    "write-held24": (tuple(SET24_SHAPES), [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.08)]),
    "write-held25": (tuple(SET25_SHAPES), [(3, 0.06), (12, 0.08), (16, 0.15), (32, 0.06)]),
    "write-held26": (tuple(SET26_SHAPES), [(3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)]),
    "write-held27": (tuple(SET27_SHAPES), [(3, 0.15), (12, 0.08), (16, 0.06), (32, 0.08)]),
    "write-held28": (tuple(SET28_SHAPES), [(3, 0.08), (12, 0.15), (16, 0.06), (32, 0.15)]),
    "write-held29": (tuple(SET29_SHAPES), [(3, 0.06), (12, 0.06), (16, 0.15), (32, 0.08)]),
    "write-held30": (tuple(SET30_SHAPES), [(3, 0.08), (12, 0.08), (16, 0.15), (32, 0.06)]),
    "write-held31": (tuple(SET31_SHAPES), [(3, 0.06), (12, 0.15), (16, 0.08), (32, 0.08)]),
    "write-held32": (tuple(SET32_SHAPES), [(3, 0.08), (12, 0.06), (16, 0.08), (32, 0.15)]),
}  # fmt: skip


def _shape(name: str) -> tuple[Scenario, str]:
    """The scenario whose target a set takes, and the short name its files carry."""
    for number, shapes in DRAWN.items():
        if name in shapes:
            outer, holes, comm = shapes[name]
            base = load("holdout3-n8-r010-h").with_changes(target=tuple(outer), holes=tuple(map(tuple, holes)))
            about = f"held-out set {number}'s {name}, comm range {comm}"
            return base.with_changes(comm_range=comm, description=about), name
    if name.startswith(("gen-", "paper-")):  # named by size, not by shape: keep the whole name
        return load(name), name
    return load(name), name.split("-", 1)[1] if name.startswith("freeform-") else name.rsplit("-", 1)[1]


def write(shapes: tuple[str, ...], sizes: list[tuple[int, float]], out: Path) -> list[Path]:
    """Write every shape x size into ``out``; returns the files."""
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for shape in shapes:
        shipped, short = _shape(shape)
        for count, radius in sizes:
            resized = shipped.with_changes(
                count=count, coverage_radius=radius, name=f"{shape} with {count} UAVs of r {radius}"
            )
            path = out / f"sw-{short}-n{count}-r{radius:.2f}.toml"
            files.append(atomic_write_bytes(path, scenario_to_toml(resized).encode()))
    return files


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[0] not in SETS:
        print("\n".join(line for line in __doc__.splitlines() if line.startswith("python ")), file=sys.stderr)
        return 2
    print(f"wrote {len(write(*SETS[argv[0]], Path(argv[1])))} scenarios to {argv[1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
