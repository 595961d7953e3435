"""``gif --load`` re-renders a saved run exactly; ``--compare`` and ``--grid`` put runs side by side."""

import imageio.v3 as iio
import numpy as np
import pytest

import main
from tests.helpers import ROOT, session


def _frames(path):
    return iio.imread(path, index=None)


def test_gif_load_writes_the_frames_of_the_session_that_made_the_run(tmp_path):
    sb = session("default", policy="random", seed=4)
    drawn = [sb.frame((160, 160))]
    for t in range(12):
        if t == 5:
            sb.kill(["uav_3"])
        if t == 7:
            sb.drag("uav_0", (0.4, 0.4))
        sb.step()
        drawn.append(sb.frame((160, 160)))
    run = sb.save(tmp_path / "run.json")
    out = tmp_path / "replay.gif"
    assert main.main(["gif", "--load", str(run), "--out", str(out), "--size", "160x160", "--quiet"]) == 0
    got = _frames(out)
    assert got.shape == (13, 160, 160, 3)
    # the session's own frames through the same encoder: the same GIF frames, pixel for pixel
    from sandbox.viewer.media import write_frames

    write_frames(tmp_path / "direct.gif", drawn, 10.0)
    assert np.array_equal(got, _frames(tmp_path / "direct.gif"))
    assert not np.array_equal(got[6], got[5])


def test_compare_writes_two_labelled_panels(tmp_path, capsys):
    out = tmp_path / "cmp.gif"
    rc = main.main(["gif", "paper-exp1-n8", "--compare", "lloyd,idle", "--steps", "10", "--size", "200x200",
                    "--kill", "5:uav_2", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0 and "lloyd, idle" in capsys.readouterr().out
    f = _frames(out)
    assert f.shape == (11, 200, 400, 3)
    left, right = f[-1][:, :200], f[-1][:, 200:]
    assert not np.array_equal(left, right)  # the two policies flew differently
    # each panel has its caption strip at the bottom, with light text on it
    for half in (left, right):
        assert (half[-14:, :80].max(axis=2) > 150).sum() > 20


def test_grid_of_actor_checkpoints(tmp_path):
    actor = ROOT / "assets" / "default_actor.pt"
    out = tmp_path / "grid.gif"
    rc = main.main(["gif", "default", "--grid", "--actor", str(actor), "--actor", str(actor), "--steps", "3",
                    "--size", "120x120", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    f = _frames(out)
    assert f.shape == (4, 120, 240, 3) and np.array_equal(f[-1][:, :120], f[-1][:, 120:])  # same actor, same run


def test_gif_with_a_fault(tmp_path):
    out = tmp_path / "f.gif"
    rc = main.main(["gif", "default", "--fault", "link_dropout:p=1", "--steps", "2", "--size", "96x96",
                    "--out", str(out), "--quiet", "--policy", "idle"])  # fmt: skip
    assert rc == 0 and _frames(out).shape[0] == 3


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--compare", "lloyd"], "--compare: name 2 to 4"),
        (["--grid", "--actor", "x.pt"], "--grid: give two or more"),
        (["--actor", "a.pt", "--actor", "b.pt"], "--actor: give it once"),
        (["--load", "run.json", "--compare", "lloyd,idle"], "give one of them"),
    ],
)
def test_bad_source_options_are_one_line(extra, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main.main(["gif", *extra, "--steps", "2", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert list(tmp_path.iterdir()) == []


def test_bad_run_file_through_the_cli_is_exit_2(tmp_path, capsys):
    bad = tmp_path / "run.json"
    bad.write_text("{not json")
    assert main.main(["gif", "--load", str(bad), "--out", str(tmp_path / "x.gif"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not valid JSON" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]
