"""Every class of bad input: one line naming the file or argument, exit status 2, nothing on disk changed."""

from __future__ import annotations

import errno
import hashlib
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import main
from sandbox.core.scenario import MAX_EVENTS, MAX_FILE_BYTES, MAX_VERTICES
from tests.helpers import ROOT

DEFAULT_TEXT = (ROOT / "scenarios" / "default.toml").read_text()


def snapshot(folder: Path) -> dict[str, tuple[int, str]]:
    """Every regular file under ``folder``: size and content hash."""
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file() and not p.is_symlink() and p.stat().st_size < 50_000_000:
            out[str(p.relative_to(folder))] = (p.stat().st_size, hashlib.sha256(p.read_bytes()).hexdigest())
    return out


def one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


def cli(capsys, *args: str) -> tuple[int, str, str]:
    try:
        rc = main.main(list(args))
    except SystemExit as exc:  # argparse
        rc = exc.code
    out = capsys.readouterr()
    return rc, out.out, out.err


def star(n: int, r: float = 0.8) -> list[list[float]]:
    """A valid ``n``-vertex star-shaped polygon."""
    pts = []
    for k in range(n):
        a = 2 * math.pi * k / n
        rr = r * (0.85 + 0.15 * math.cos(7 * a))
        pts.append([round(rr * math.cos(a), 9), round(rr * math.sin(a), 9)])
    return pts


def scenario_text(polygon: str = "[[-0.5, -0.25], [0.5, -0.25], [0.5, 0.25], [-0.5, 0.25]]", extra: str = "") -> str:
    return (
        'name = "t"\n[world]\nbounds = [-1.0, -1.0, 1.0, 1.0]\n'
        "[agents]\ncount = 8\ncoverage_radius = 0.2\ncomm_range = 0.6\n"
        f"[target]\npolygon = {polygon}\n{extra}"
    )


# -- scenario files through ``check`` ----------------------------------------------------------

BAD_FILES = {
    "nested-array": (
        "name = " + "[" * 500 + "]" * 500 + "\n",
        "invalid TOML (arrays or inline tables nested too deeply)",
    ),
    "nested-table": ("name = " + "{a = " * 500 + "1" + "}" * 500 + "\n", "nested too deeply"),
    "tiny-dt": (DEFAULT_TEXT.replace("dt = 0.1", "dt = 1e-18"), "world.dt: must be in [0.0001, 1] seconds, got 1e-18"),
    "huge-steps": (
        DEFAULT_TEXT.replace("max_steps = 150", "max_steps = 9200000000000000000"),
        "episode.max_steps: at most 1000000 steps supported, got 9200000000000000000",
    ),
    "late-event": (
        DEFAULT_TEXT + '\n[[events]]\nstep = 150\nkill = ["uav_1"]\n',
        "events[0].step: step 150 is after the episode's last step (episode.max_steps is 150",
    ),
    "big-bodies": (
        DEFAULT_TEXT.replace("body_radius = 0.03", "body_radius = 0.9"),
        "agents.body_radius: 8 bodies of radius 0.9 cover 509% of the world; at most 30% leaves them room to move",
    ),
    "crowd": (
        DEFAULT_TEXT.replace("count = 8", "count = 5000").replace("body_radius = 0.03", "body_radius = 0.0299"),
        "agents.body_radius: 5000 bodies of radius 0.0299 cover 351% of the world",
    ),
    "too-many-events": (
        DEFAULT_TEXT + '\n[[events]]\nstep = 5\nkill = ["uav_1"]\n' * (MAX_EVENTS + 1),
        f"events: has {MAX_EVENTS + 1} events; at most {MAX_EVENTS} supported",
    ),
    "too-many-vertices": (
        scenario_text(str(star(MAX_VERTICES + 1))),
        f"target.polygon: has {MAX_VERTICES + 1} vertices: over the limit of {MAX_VERTICES}",
    ),
    "vertices-with-holes": (
        scenario_text(str(star(MAX_VERTICES - 2)), "holes = [[[0, 0], [0.01, 0], [0, 0.01]]]\n"),
        f"target.holes[0]: has 3 vertices: over the limit of {MAX_VERTICES}",
    ),
}


@pytest.mark.parametrize("name", list(BAD_FILES))
def test_bad_scenario_file_is_one_line_and_exit_2(name, tmp_path, capsys):
    text, problem = BAD_FILES[name]
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    before = snapshot(tmp_path)
    t0 = time.perf_counter()
    rc, out, err = cli(capsys, "check", str(path))
    assert time.perf_counter() - t0 < 5
    assert rc == 2
    line = one_line(out)
    assert line.startswith(f"FAIL {path}: ") and problem in line, line
    assert snapshot(tmp_path) == before
    # the same file given to a command that runs it: the same one line on stderr
    rc, out, err = cli(capsys, "run", str(path), "--policy", "idle", "--steps", "1")
    assert rc == 2 and one_line(err) == f"error: {line[5:]}"


@pytest.mark.parametrize(
    "path, problem",
    [
        ("/dev/zero", "not a regular file (a character device)"),
        ("/dev/null", "not a regular file (a character device)"),
        (".", "not a regular file (a folder)"),
    ],
)
def test_non_regular_files_are_refused_without_reading(path, problem, capsys):
    rc, out, _ = cli(capsys, "check", path)
    assert rc == 2 and one_line(out) == f"FAIL {path}: {problem}"


def test_a_fifo_is_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    res = subprocess.run(
        [sys.executable, str(ROOT / "main.py"), "check", str(fifo)], capture_output=True, text=True, timeout=60
    )
    assert res.returncode == 2
    assert one_line(res.stdout) == f"FAIL {fifo}: not a regular file (a FIFO)"


def test_an_oversized_file_is_refused_by_its_size(tmp_path, capsys):
    path = tmp_path / "big.toml"
    path.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    rc, out, _ = cli(capsys, "check", str(path))
    assert rc == 2
    assert one_line(out) == f"FAIL {path}: file is {MAX_FILE_BYTES + 1} bytes; a scenario file may have at most 4194304"


def test_a_20000_vertex_polygon_is_accepted(tmp_path, capsys):
    """At the vertex limit a file still checks (its time is a bench figure: ``bench`` prints it)."""
    from sandbox.core.scenario import load_scenario

    path = tmp_path / "detailed.toml"
    path.write_text(scenario_text(str(star(MAX_VERTICES))))
    s = load_scenario(path)
    assert len(s.target) == MAX_VERTICES
    rc, out, _ = cli(capsys, "check", str(path))
    assert rc == 0 and one_line(out).startswith(f"ok   {path}: t: 8 UAVs")


# -- command-line arguments --------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["play", "run", "gif", "eval", "bench"])
def test_negative_seed_is_refused_by_every_command(command, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, out, err = cli(capsys, command, "--seed", "-1")
    assert rc == 2
    assert one_line(err) == "error: --seed: must be in 0..4294967295, got -1"
    assert list(tmp_path.iterdir()) == []


def test_train_refuses_a_negative_seed_too(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, _, err = cli(capsys, "train", "default", "--out", "run", "--seed", "-1")
    assert rc == 2 and one_line(err) == "error: --seed: must be in 0..4294967295, got -1"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--fps", "1e-9"], "error: --fps: must be in 0.1..100 frames per second, got 1e-09"),
        (["--fps", "nan"], "error: --fps: must be in 0.1..100 frames per second, got nan"),
        (["--fps", "1000"], "error: --fps: must be in 0.1..100 frames per second, got 1000"),
        (
            ["--steps", "1500", "--size", "4096x4096"],
            "error: --steps: 1501 frames of 4096x4096 are 25183 M pixels, more than the 500 M one recording may hold "
            "(at most 29 frames at this size)",
        ),
        (
            ["--actor", "x.pt", "--policy", "lloyd"],
            "error: --actor: only used with --policy learned or learned-rally or learned-links or learned-compact or learned-compact-small or learned-sym or learned-polish or learned-hold or learned-fill or learned-relocate, not 'lloyd'",
        ),
        (
            ["--actor", "x.pt", "--compare", "lloyd,lloyd-fine"],
            "error: --actor: only used with --policy learned or learned-rally or learned-links or learned-compact or learned-compact-small or learned-sym or learned-polish or learned-hold or learned-fill or learned-relocate, not 'lloyd', 'lloyd-fine'",
        ),
        (["--kill", "150:uav_1"], "error: --kill: step must be in 0..149 (the episode length), got 150 in '150:uav_1'"),
        (["--steps", "x"], "error: argument --steps: invalid int value: 'x' (see main.py gif --help)"),
    ],
)
def test_gif_argument_refusals(extra, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "old.gif").write_bytes(b"GIF89a old")
    before = snapshot(tmp_path)
    rc, _, err = cli(capsys, "gif", "default", "--out", "old.gif", "--quiet", *extra)
    assert rc == 2 and one_line(err) == message
    assert snapshot(tmp_path) == before


def test_unwritable_out_is_refused_before_recording(tmp_path, capsys, monkeypatch):
    import sandbox.session

    def never(*a, **k):
        raise AssertionError("recording started")

    monkeypatch.setattr(sandbox.session.Session, "__init__", never)
    rc, _, err = cli(capsys, "gif", "default", "--out", str(tmp_path / "missing" / "a.gif"), "--quiet")
    assert rc == 2 and one_line(err).startswith("error: --out: cannot write ")
    assert list(tmp_path.iterdir()) == []


def test_full_disk_during_gif_is_one_line_and_keeps_the_old_file(tmp_path, capsys, monkeypatch):
    from PIL import GifImagePlugin

    real = GifImagePlugin._write_frame_data
    written = []

    def fill_up(fp, im_frame, offset, params):
        if len(written) == 3:  # the disk fills after three frames
            raise OSError(errno.ENOSPC, "No space left on device")
        written.append(1)
        return real(fp, im_frame, offset, params)

    monkeypatch.setattr(GifImagePlugin, "_write_frame_data", fill_up)
    out = tmp_path / "lesson.gif"
    out.write_bytes(b"GIF89a the old lesson")
    before = snapshot(tmp_path)
    rc, _, err = cli(capsys, "gif", "default", "--out", str(out), "--steps", "6", "--size", "96x96", "--quiet")
    assert written == [1, 1, 1]
    assert rc == 2
    assert one_line(err) == f"error: --out: cannot write {str(out)!r}: No space left on device"
    assert snapshot(tmp_path) == before


def test_policy_and_actor_rules_hold_for_run(capsys):
    rc, _, err = cli(capsys, "run", "default", "--actor", "x.pt")
    assert (
        rc == 2
        and one_line(err)
        == "error: --actor: only used with --policy learned or learned-rally or learned-links or learned-compact or learned-compact-small or learned-sym or learned-polish or learned-hold or learned-fill or learned-relocate, not 'lloyd'"
    )
    rc, _, err = cli(capsys, "run", "default", "--policy", "genius")
    assert rc == 2 and one_line(err).startswith("error: --policy: unknown policy 'genius'")


# -- interrupts --------------------------------------------------------------------------------------


def _default_sigint() -> None:
    """In the child: SIGINT back to its default, so Python installs Ctrl-C's handler even when the test
    run itself ignores SIGINT (a job a non-interactive shell started with ``&`` inherits SIG_IGN)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_gif(out: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy")
    cmd = [sys.executable, str(ROOT / "main.py"), "gif", "default", "--policy", "random", "--steps", "100000"]
    cmd += ["--size", "64x64", "--out", str(out), "--quiet"]
    return subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, preexec_fn=_default_sigint
    )


def _wait_for_temp_file(folder: Path, proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 60
    while not [p for p in folder.iterdir() if p.name.startswith(".")]:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the recording never started"
        time.sleep(0.05)
    time.sleep(0.3)  # well inside the encoding loop


@pytest.mark.parametrize("sig, code, word", [("SIGTERM", 143, "terminated"), ("SIGINT", 130, "interrupted")])
def test_a_signal_while_encoding_acts_fast_and_leaves_no_temporary_file(sig, code, word, tmp_path):
    import signal

    out = tmp_path / "lesson.gif"
    out.write_bytes(b"GIF89a the old lesson")
    proc = _start_gif(out)
    try:
        _wait_for_temp_file(tmp_path, proc)
        t0 = time.monotonic()
        proc.send_signal(getattr(signal, sig))
        _, err = proc.communicate(timeout=30)
        took = time.monotonic() - t0
    finally:
        proc.kill()
    assert proc.returncode == code
    assert took < 10.0, f"{took:.1f} s to act on {sig}"  # a hang guard: it used to take 14 s
    assert one_line(err) == word
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lesson.gif"]
    assert out.read_bytes() == b"GIF89a the old lesson"


def test_sigterm_handler_is_only_installed_while_a_command_runs(capsys):
    import signal

    before = signal.getsignal(signal.SIGTERM)
    assert cli(capsys, "check", "default")[0] == 0
    assert signal.getsignal(signal.SIGTERM) is before


def test_argparse_errors_are_one_line(capsys):
    rc, _, err = cli(capsys, "run", "--steps")
    assert rc == 2
    assert re.fullmatch(r"error: argument --steps: expected one argument \(see main.py run --help\)", one_line(err))
