"""``main.py gif``: frames on disk, atomic writes, and one-line errors for bad input."""

import os

import imageio.v3 as iio
import numpy as np
import pytest

import main
from sandbox.cli.args import parse_kill, parse_size
from sandbox.core.catalog import load
from sandbox.core.errors import UserError
from sandbox.core.scenario import Event
from sandbox.viewer.media import write_frames


def test_gif_reads_back_with_expected_frames_and_size(tmp_path, capsys):
    out = tmp_path / "lesson.gif"
    plot = tmp_path / "coverage.png"
    rc = main.main(
        [
            "gif",
            "default",
            "--out",
            str(out),
            "--steps",
            "6",
            "--policy",
            "random",
            "--seed",
            "3",
            "--size",
            "200x160",
            "--kill",
            "2:uav_1,uav_4",
            "--kill",
            "4:uav_0",
            "--plot",
            str(plot),
            "--quiet",
        ]
    )
    assert rc == 0
    frames = iio.imread(out, index=None)
    assert frames.shape == (7, 160, 200, 3)  # the start + one per step
    assert frames.dtype == np.uint8
    assert not np.array_equal(frames[0], frames[-1])
    meta = iio.immeta(out, index=0)
    assert meta.get("duration") == 100 and meta.get("loop") == 0
    png = iio.imread(plot)
    assert png.ndim == 3 and png.shape[0] > 200
    text = capsys.readouterr().out
    assert "7 frames 200x160" in text and "5 alive" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["coverage.png", "lesson.gif"]  # no temp files


def test_same_seed_same_gif(tmp_path):
    a, b = tmp_path / "a.gif", tmp_path / "b.gif"
    for out in (a, b):
        assert (
            main.main(
                [
                    "gif",
                    "default",
                    "--out",
                    str(out),
                    "--steps",
                    "4",
                    "--policy",
                    "random",
                    "--seed",
                    "5",
                    "--size",
                    "120x120",
                    "--quiet",
                ]
            )
            == 0
        )
    assert np.array_equal(iio.imread(a, index=None), iio.imread(b, index=None))


@pytest.mark.parametrize(
    "extra, arg",
    [
        (["--size", "big"], "--size"),
        (["--size", "10x10"], "--size"),
        (["--kill", "uav_1"], "--kill"),
        (["--kill", "x:uav_1"], "--kill"),
        (["--kill", "3:"], "--kill"),
        (["--kill", "3:uav_99"], "--kill"),
        (["--policy", "genius"], "--policy"),
        (["--steps", "0"], "--steps"),
        (["--fps", "0"], "--fps"),
        (["--out", "/nonexistent-dir/x.gif"], "--out"),
        (["--out", "x.webm"], "--out"),
        (["--plot", "/nonexistent-dir/p.png"], "--plot"),
    ],
)
def test_bad_input_is_one_line_naming_the_argument(extra, arg, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main.main(["gif", "default", "--steps", "2", "--quiet", *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and err.startswith(f"error: {arg}:")
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_mp4_needs_the_ffmpeg_plugin(tmp_path, capsys):
    import importlib.util

    rc = main.main(["gif", "default", "--out", str(tmp_path / "a.mp4"), "--steps", "2", "--size", "96x96", "--quiet"])
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        assert rc == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "ffmpeg" in err and err.startswith("error: --out:")
    else:
        assert rc == 0 and (tmp_path / "a.mp4").stat().st_size > 0


def test_unwritable_folder(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as root: permissions are not enforced")
        assert main.main(["gif", "default", "--out", str(ro / "a.gif"), "--steps", "2", "--quiet"]) == 2
        assert "permission denied" in capsys.readouterr().err
    finally:
        os.chmod(ro, 0o700)


def test_parsers():
    assert parse_size("640x480") == (640, 480)
    assert parse_kill("60:uav_1, uav_4", load("default")) == Event(60, ("uav_1", "uav_4"))
    assert parse_kill("60:1,4", load("default")) == Event(60, ("uav_1", "uav_4"))
    with pytest.raises(UserError, match="^--size"):
        parse_size("640*480")


def test_failed_write_leaves_nothing_behind(tmp_path):
    out = tmp_path / "bad.gif"
    with pytest.raises(ValueError):
        write_frames(out, [np.zeros((10, 10, 3), np.uint8), np.zeros((12, 10, 3), np.uint8)])
    assert list(tmp_path.iterdir()) == []


def test_lesson_gif_is_small_and_close_to_the_drawn_frames(tmp_path):
    """150 frames at 480x480 of ``failure-drill``: at most 600 KB (1.2 MB with one palette per frame).

    The size depends on how much moves between frames, so the policy is fixed: the imitation actor, whose
    swarm settles (the MAPPO actors keep correcting their hover: about 555 KB for the default, 680 KB for run W).
    """
    from sandbox.cli.args import policy_factory
    from sandbox.session import Session

    out = tmp_path / "drill.gif"
    argv = ["gif", "failure-drill", "--policy", "imitation", "--steps", "149", "--size", "480x480", "--out", str(out)]
    assert main.main([*argv, "--quiet"]) == 0
    assert out.stat().st_size <= 600_000, out.stat().st_size
    frames = iio.imread(out, index=None, mode="RGB")
    assert frames.shape == (150, 480, 480, 3)
    sb = Session(load("failure-drill"), policy=policy_factory("imitation", seed=0), seed=0)
    drawn = [sb.frame((480, 480))] + [(sb.run(1), sb.frame((480, 480)))[1] for _ in range(100)]
    for k in (0, 50, 100):  # before the failure, just before it, after it (wrecks drawn)
        err = np.abs(frames[k].astype(int) - drawn[k].astype(int))
        assert err.mean() < 1.0 and np.percentile(err, 99.9) < 60, (k, err.mean())


def test_write_frames_streams_a_generator_and_keeps_one_palette(tmp_path):
    made = []

    def frames():
        for k in range(5):
            made.append(k)
            f = np.full((40, 60, 3), 20, np.uint8)
            f[10:20, 5 + 8 * k : 15 + 8 * k] = (255, 196, 61)  # a moving amber block
            yield f

    out = write_frames(tmp_path / "moving.gif", frames(), 10.0)
    assert made == [0, 1, 2, 3, 4]
    back = iio.imread(out, index=None, mode="RGB")
    assert back.shape == (5, 40, 60, 3)
    near = lambda px, rgb: np.abs(px.astype(int) - rgb).max() <= 3  # noqa: E731 - one shared 128-colour palette
    assert near(back[4, 15, 40], (255, 196, 61)) and near(back[4, 15, 6], (20, 20, 20))
    assert near(back[0, 15, 6], (255, 196, 61)) and near(back[0, 15, 40], (20, 20, 20))


def test_frames_are_not_held_while_the_gif_is_written(tmp_path):
    """300 RGB frames of 320x320 are 92 MB; streamed, only a few exist at any time."""
    import tracemalloc

    def frames():
        for k in range(300):
            f = np.full((320, 320, 3), 30, np.uint8)
            f[k % 300 : k % 300 + 20, :40] = (77, 171, 247)
            yield f

    tracemalloc.start()
    try:
        write_frames(tmp_path / "long.gif", frames(), 10.0)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 20e6, f"{peak / 1e6:.0f} MB of numpy/Python memory at the peak"
    assert iio.improps(tmp_path / "long.gif", index=None).shape[0] == 300


def test_a_recording_keeps_one_byte_per_pixel_and_writes_what_it_kept(tmp_path):
    from sandbox.viewer.media import GifRecording

    rec = GifRecording()
    for k in range(4):
        f = np.full((50, 70, 3), 26, np.uint8)
        f[5:15, 10 * k : 10 * k + 10] = (235, 87, 87)
        rec.append(f)
    assert len(rec) == 4 and all(im.mode == "P" and im.size == (70, 50) for im in rec.images)
    with pytest.raises(ValueError):
        rec.append(np.zeros((10, 10, 3), np.uint8))
    out = rec.save(tmp_path / "rec.gif", 20.0)
    back = iio.imread(out, index=None, mode="RGB")
    assert back.shape == (4, 50, 70, 3)
    assert np.array_equal(back, np.stack([np.asarray(im.convert("RGB")) for im in rec.images]))
    assert np.abs(back[3, 10, 35].astype(int) - (235, 87, 87)).max() <= 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec.gif"]
