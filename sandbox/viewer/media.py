"""Writing what the viewer draws: frame recording, GIF/MP4 files (atomically).

Only ``pygame.display`` and ``pygame.font`` are ever initialised, with SDL's
dummy drivers when headless; files are written to a temporary name beside
the target and renamed into place.
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import UserError
from ..files import atomic_write

DEFAULT_SIZE = (480, 480)
DEFAULT_FPS = 10.0


def check_format(path: Path, arg: str = "--out") -> None:
    """A UserError naming ``arg`` unless ``path`` is a .gif (or an .mp4 with imageio's ffmpeg plugin)."""
    suffix = path.suffix.lower()
    if suffix == ".gif":
        return
    if suffix == ".mp4":
        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise UserError(
                f"{arg}: writing .mp4 needs imageio's ffmpeg plugin (pip install imageio-ffmpeg); use a .gif name"
            )
        return
    raise UserError(f"{arg}: unsupported file type {suffix or '(none)'!r}; use .gif (or .mp4 with imageio-ffmpeg)")


def record(session: Any, steps: int, size: tuple[int, int] = DEFAULT_SIZE, progress: bool = True) -> list[np.ndarray]:
    """Run ``steps`` steps of a :class:`~sandbox.session.Session`, one frame per state (``steps + 1`` frames)."""
    from tqdm import tqdm

    frames = [session.frame(size)]
    bar = tqdm(total=steps, desc="recording", unit="step", disable=not progress, leave=False)
    try:
        for _ in range(steps):
            session.step()
            frames.append(session.frame(size))
            bar.update(1)
    finally:
        bar.close()
    return frames


def write_frames(path: str | os.PathLike[str], frames: Sequence[np.ndarray], fps: float = DEFAULT_FPS) -> Path:
    """Write frames as a looping GIF (or MP4 by suffix), atomically."""
    import imageio.v3 as iio

    path = Path(path)
    check_format(path)
    stack = np.stack(frames)
    if path.suffix.lower() == ".mp4":
        atomic_write(path, lambda tmp: iio.imwrite(tmp, stack, fps=fps, extension=".mp4", plugin="FFMPEG"))
    else:
        duration = int(round(1000.0 / fps))
        atomic_write(path, lambda tmp: iio.imwrite(tmp, stack, duration=duration, loop=0, extension=".gif"))
    return path
