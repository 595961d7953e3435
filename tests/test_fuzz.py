"""Fuzzing the command line: generated scenario files and arguments for ``check``, ``run`` and ``gif``.

Whatever comes in, a command exits 0 or 2 and never raises (a traceback
fails the test), each case within a few seconds. Scenario files are either
random TOML-ish text or near-valid documents (the base scenario with a few
fields pushed to or past their limits); arguments mix valid values with
the edge cases users type. Swarms stay small so a valid case runs quickly.
"""

from __future__ import annotations

import copy
import math
import time
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import main
from tests.core.scenario_docs import BASE, to_toml

#: Each test's budget: few examples, a per-example deadline of a few seconds.
FUZZ = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
CASE_SECONDS = 5.0

#: Pieces of TOML: punctuation, digits, words of the schema.
TOML_PIECES = st.sampled_from(
    list("[]{}=.,\"'#\n _-+0123456789eE") + ["inf", "nan", "true", "uav_1", "name", "world", "dt"]
)
EDGE_NUMBERS = st.sampled_from(
    [0, -1, 1, 2, 0.0, -0.0, 1e-18, 1e-4, 0.5, 0.9, 1.0, 1.5, 150, 10**6, 10**6 + 1, 2**63 - 1, math.nan, math.inf]
)
NUMBERS = st.one_of(EDGE_NUMBERS, st.floats(-2, 2, allow_nan=False), st.integers(-3, 200))
#: Fields of the base document and values to push into them.
FIELDS: list[tuple[str | None, str, st.SearchStrategy[Any]]] = [
    ("world", "dt", NUMBERS),
    ("world", "bounds", st.lists(NUMBERS, min_size=3, max_size=5)),
    ("agents", "count", st.integers(-2, 12)),
    ("agents", "body_radius", NUMBERS),
    ("agents", "coverage_radius", NUMBERS),
    ("agents", "comm_range", NUMBERS),
    ("episode", "max_steps", NUMBERS),
    ("target", "polygon", st.lists(st.lists(st.floats(-1.2, 1.2), min_size=2, max_size=2), max_size=8)),
    ("target", "placement", st.sampled_from(["fixed", "random", "x"])),
    ("target", "rotation", st.sampled_from(["fixed", "random", 3])),
    (
        None,
        "events",
        st.lists(
            st.fixed_dictionaries(
                {"step": NUMBERS, "kill": st.lists(st.sampled_from(["uav_0", "uav_2", "uav_9", "", "x"]), max_size=3)}
            ),
            max_size=3,
        ),
    ),
]


@st.composite
def near_valid(draw: st.DrawFn) -> str:
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(0, 2))):
        table, key, values = draw(st.sampled_from(FIELDS))
        (doc if table is None else doc[table])[key] = draw(values)
    return to_toml(doc)


random_text = st.lists(TOML_PIECES, max_size=80).map("".join)
scenario_files = st.one_of(near_valid(), near_valid(), random_text, st.just("name = " + "[" * 600 + "]" * 600))


def mostly(valid: list[str], invalid: list[str]) -> st.SearchStrategy[str]:
    """A valid value three times in four, else an edge case."""
    return st.one_of(st.sampled_from(valid), st.sampled_from(valid), st.sampled_from(valid), st.sampled_from(invalid))


SIZES = mostly(["96x96", "64x80", " 96 X 64 "], ["10x10", "big", "5000x5000", "96x"])
SEEDS = mostly(["0", "7", "4294967295"], ["-1", "4294967296", "x", "1e3"])
STEPS = mostly(["1", "2", "3"], ["0", "-3", "x", "100000000000"])
FPS = mostly(["10", "0.1", "100"], ["1e-9", "nan", "inf", "-1", "abc"])
KILLS = mostly(["1:uav_1", "0:0,2", "2:uav_0"], ["1:uav_99", "x:uav_1", "3:", "uav_1", "150:uav_0"])
POLICIES = mostly(["idle", "random", "lloyd"], ["genius", ""])


def _run(argv: list[str]) -> int:
    t0 = time.perf_counter()
    try:
        rc = main.main(argv)
    except SystemExit as exc:  # argparse refusals
        rc = exc.code
    took = time.perf_counter() - t0
    assert took < CASE_SECONDS, f"{argv} took {took:.1f} s"
    event(f"{argv[0]} exit {rc}")
    return rc


def _write(folder: Path, text: str) -> Path:
    path = folder / "fuzz.toml"
    path.write_text(text)
    return path


@FUZZ
@given(text=scenario_files)
def test_check_exits_0_or_2_on_any_file(tmp_path, capsys, text):
    path = _write(tmp_path, text)
    rc = _run(["check", str(path)])
    out = capsys.readouterr().out
    assert rc in (0, 2)
    assert out.startswith("ok   " if rc == 0 else "FAIL ") and len(out.splitlines()) == 1


@FUZZ
@given(text=scenario_files, policy=POLICIES, steps=STEPS, seed=SEEDS, kills=st.lists(KILLS, max_size=2))
def test_run_exits_0_or_2(tmp_path, capsys, text, policy, steps, seed, kills):
    path = _write(tmp_path, text)
    argv = ["run", str(path), "--policy", policy, "--steps", steps, "--seed", seed]
    for k in kills:
        argv += ["--kill", k]
    rc = _run(argv)
    err = capsys.readouterr().err
    assert rc in (0, 2)
    if rc == 2:
        assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")


@FUZZ
@given(
    text=st.one_of(st.just(None), scenario_files),
    size=SIZES,
    steps=STEPS,
    fps=FPS,
    seed=SEEDS,
    kills=st.lists(KILLS, max_size=1),
    out=st.sampled_from(["a.gif", "a.webm", "missing/a.gif", "."]),
)
def test_gif_exits_0_or_2_and_writes_only_its_file(tmp_path, capsys, text, size, steps, fps, seed, kills, out):
    folder = tmp_path / "case"
    folder.mkdir(exist_ok=True)
    for p in folder.iterdir():
        p.unlink()
    scenario = "default" if text is None else str(_write(tmp_path, text))
    argv = ["gif", scenario, "--policy", "random", "--size", size, "--steps", steps, "--fps", fps, "--seed", seed]
    argv += ["--out", str(folder / out), "--quiet"]
    for k in kills:
        argv += ["--kill", k]
    rc = _run(argv)
    err = capsys.readouterr().err
    assert rc in (0, 2)
    written = sorted(p.name for p in folder.iterdir())
    if rc == 0:
        assert written == ["a.gif"]
    else:
        assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")
        assert written == []
