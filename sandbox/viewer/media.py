"""Writing what the viewer draws: frame recording, GIF/MP4 files (atomically).

Only ``pygame.display`` and ``pygame.font`` are ever initialised, with SDL's
dummy drivers when headless; files are written to a temporary name beside
the target and renamed into place.

GIFs are streamed: frames are drawn one at a time while the encoder runs
(imageio's pillow writer, handed a generator as pillow's ``append_images``),
and each frame is mapped at once onto one palette shared by the whole file,
so what stays in memory is pillow's one byte per pixel per frame, not the
RGB frames. The shared palette, ``optimize`` (unchanged pixels become
transparent) and ``disposal=1`` (each frame is drawn over the last) keep a
lesson GIF small: only the pixels that change cost bytes.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import UserError
from ..files import atomic_write

DEFAULT_SIZE = (480, 480)
DEFAULT_FPS = 10.0
#: Colours of the shared GIF palette: 128 keeps the anti-aliased edges smooth
#: (mean error about 0.25 of 255 per channel) and LZW codes a bit shorter than 256.
GIF_COLOURS = 128
#: Most pixels (frames x width x height) one recording may hold: the GIF
#: encoder keeps about one byte per pixel until the file is written.
MAX_PIXELS = 500_000_000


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


def check_budget(frames: int, size: tuple[int, int], arg: str = "--steps") -> None:
    """A UserError naming ``arg`` if ``frames`` frames of ``size`` exceed :data:`MAX_PIXELS`."""
    pixels = int(frames) * int(size[0]) * int(size[1])
    if pixels > MAX_PIXELS:
        most = MAX_PIXELS // (int(size[0]) * int(size[1]))
        raise UserError(
            f"{arg}: {frames} frames of {size[0]}x{size[1]} are {pixels / 1e6:.0f} M pixels, more than the "
            f"{MAX_PIXELS / 1e6:.0f} M one recording may hold (at most {most} frames at this size)"
        )


def iter_frames(
    session: Any, steps: int, size: tuple[int, int] = DEFAULT_SIZE, progress: bool = True
) -> Iterator[np.ndarray]:
    """Frames of a :class:`~sandbox.session.Session` run for ``steps`` steps, drawn as they are asked for.

    One frame per state: the current one, then one after every step (``steps + 1`` frames).
    """
    from tqdm import tqdm

    yield session.frame(size)
    bar = tqdm(total=steps, desc="recording", unit="step", disable=not progress, leave=False)
    try:
        for _ in range(steps):
            session.step()
            yield session.frame(size)
            bar.update(1)
    finally:
        bar.close()


def replay_frames(
    session: Any, steps: int, size: tuple[int, int] = DEFAULT_SIZE, progress: bool = True
) -> Iterator[np.ndarray]:
    """A saved run drawn again: the state at steps 0..``steps`` of its recorded branch (``seek``)."""
    from tqdm import tqdm

    bar = tqdm(total=steps, desc="replaying", unit="step", disable=not progress, leave=False)
    try:
        for t in range(steps + 1):
            session.seek(t)
            yield session.frame(size)
            if t:
                bar.update(1)
    finally:
        bar.close()


def panel_frames(
    sessions: Sequence[Any], labels: Sequence[str], steps: int, panel: tuple[int, int], progress: bool = True
) -> Iterator[np.ndarray]:
    """Several sessions stepped together, drawn side by side, each panel captioned with its label and
    its connected coverage."""
    from tqdm import tqdm

    bar = tqdm(total=steps, desc="recording", unit="step", disable=not progress, leave=False)
    try:
        for t in range(steps + 1):
            if t:
                for sb in sessions:
                    sb.step()
                bar.update(1)
            yield np.concatenate([captioned(sb, lab, panel) for sb, lab in zip(sessions, labels, strict=True)], 1)
    finally:
        bar.close()


def story_frames(session: Any, steps: int, size: tuple[int, int] = DEFAULT_SIZE) -> Iterator[np.ndarray]:
    """A session's run with a caption that tells it: the swarm forming, then each failure and the
    survivors re-forming (``steps + 1`` frames)."""
    for t in range(steps + 1):
        if t:
            session.step()
        kills = session.kills
        if kills:
            step, names = kills[-1]
            label = f"step {step}: {', '.join(names)} failed; the survivors re-form"
        else:
            label = f"{len(session.env.agents)} UAVs spread out and stay connected"
        yield captioned(session, label, size, coverage=False)


def captioned(session: Any, label: str, size: tuple[int, int], coverage: bool = True) -> np.ndarray:
    """The session's current state drawn at ``size`` with a caption strip at the bottom (``label``, and
    the connected coverage unless ``coverage=False``), as an ``(H, W, 3)`` array."""
    from .render import surface_to_array

    return surface_to_array(draw_captioned(session, label, size, coverage))


def draw_captioned(session: Any, label: str, size: tuple[int, int], coverage: bool = True) -> Any:
    """:func:`captioned` as the session's off-screen pygame Surface (valid until its next draw)."""
    from .theme import BACKGROUND, TEXT

    r = session.renderer(size)
    session.draw(r.surface, r)
    text = f"{label}: {100 * session.metrics()['connected_coverage']:.1f}%" if coverage else label
    font = max(11, size[1] // 28)
    caption = r.text(text, font, TEXT, bold=True)
    while caption.get_width() > size[0] - 12 and font > 9:  # a long caption gets a smaller font, not cut off
        font -= 1
        caption = r.text(text, font, TEXT, bold=True)
    h = caption.get_height() + 6
    r.surface.fill(BACKGROUND, (0, size[1] - h, size[0], h))  # over the footer: the panel's name
    r.surface.blit(caption, (6, size[1] - h + 3))
    return r.surface


def record(session: Any, steps: int, size: tuple[int, int] = DEFAULT_SIZE, progress: bool = True) -> list[np.ndarray]:
    """:func:`iter_frames` as a list (for a few frames; :func:`write_frames` streams them instead)."""
    return list(iter_frames(session, steps, size, progress))


def write_frames(
    path: str | os.PathLike[str],
    frames: Iterable[np.ndarray],
    fps: float = DEFAULT_FPS,
    extra_colours: Sequence[tuple[int, int, int]] | None = None,
) -> Path:
    """Write ``frames`` (``(H, W, 3)`` uint8 arrays) as a looping GIF, or an MP4 by suffix, atomically.

    ``frames`` is consumed one frame at a time while the file is encoded; a
    generator that draws them keeps memory flat. ``extra_colours`` (RGB
    triples; default: the viewer theme's) join the GIF palette, for colours
    that appear only later in the recording (wrecks, more components). A
    frame of another size than the first is a ValueError.
    """
    from .theme import theme_colours

    path = Path(path)
    check_format(path)
    if extra_colours is None:
        extra_colours = theme_colours()
    if path.suffix.lower() == ".mp4":
        atomic_write(path, lambda tmp: _write_mp4(tmp, frames, fps))
    else:
        atomic_write(path, lambda tmp: _write_gif(tmp, frames, fps, extra_colours))
    return path


def _same_size(frames: Iterator[np.ndarray], shape: tuple[int, ...]) -> Iterator[np.ndarray]:
    for k, frame in enumerate(frames, start=1):
        frame = np.asarray(frame)
        if frame.shape != shape:
            raise ValueError(f"frame {k} has shape {frame.shape}, the first frame {shape}")
        yield frame


def shared_palette(first: np.ndarray, extra_colours: Sequence = (), colours: int = GIF_COLOURS) -> Any:
    """A pillow "P" image whose palette (``colours`` entries) fits ``first`` and each of ``extra_colours``.

    Each extra colour enters as a block as large as 1/512 of the frame, so
    the quantizer gives it an entry of its own.
    """
    from PIL import Image

    rgb = np.ascontiguousarray(first, dtype=np.uint8)
    if len(extra_colours):
        w = rgb.shape[1]
        rows = max(2, rgb.shape[0] // 512)
        swatch = np.repeat(np.asarray(extra_colours, dtype=np.uint8)[None, :, :], w // len(extra_colours) + 1, 0)
        strip = np.repeat(swatch.transpose(1, 0, 2).reshape(1, -1, 3)[:, :w], rows * len(extra_colours), 0)
        rgb = np.concatenate([rgb, strip], axis=0)
    return Image.fromarray(rgb).quantize(colours, method=Image.Quantize.FASTOCTREE)


class PaletteMapper:
    """Maps RGB frames of one size onto one palette, fixed by the first frame (and ``extra_colours``)."""

    def __init__(self, first: np.ndarray, extra_colours: Sequence = ()) -> None:
        first = np.asarray(first)
        self.shape = first.shape
        self.palette = shared_palette(first, extra_colours)

    def __call__(self, rgb: np.ndarray) -> Any:
        """``rgb`` as a pillow "P" image on the shared palette; a frame of another size is a ValueError."""
        from PIL import Image

        rgb = np.asarray(rgb)
        if rgb.shape != self.shape:
            raise ValueError(f"a frame has shape {rgb.shape}, the first frame {self.shape}")
        return Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8)).quantize(
            palette=self.palette, dither=Image.Dither.NONE
        )

    @property
    def palette_bytes(self) -> bytes:
        return bytes(self.palette.getpalette()[: 3 * GIF_COLOURS])


class GifRecording:
    """Frames kept for a GIF written later (the app's G key), at one byte per pixel.

    Each appended RGB frame is mapped at once onto the palette the first one
    fixed, so 900 frames of 480x480 hold 207 MB rather than 622 MB.
    """

    def __init__(self, extra_colours: Sequence[tuple[int, int, int]] | None = None) -> None:
        from .theme import theme_colours

        self.extra_colours = theme_colours() if extra_colours is None else extra_colours
        self.mapper: PaletteMapper | None = None
        self.images: list[Any] = []

    def __len__(self) -> int:
        return len(self.images)

    def append(self, rgb: np.ndarray) -> None:
        if self.mapper is None:
            self.mapper = PaletteMapper(rgb, self.extra_colours)
        self.images.append(self.mapper(rgb))

    def save(self, path: str | os.PathLike[str], fps: float = DEFAULT_FPS) -> Path:
        """Write the frames as a looping GIF, atomically."""
        path = Path(path)
        if path.suffix.lower() != ".gif":
            raise UserError(f"{path}: a recording is written as a .gif")
        if self.mapper is None:
            raise ValueError("no frames to write")
        mapper = self.mapper
        atomic_write(path, lambda tmp: _encode_gif(tmp, iter(self.images), mapper.palette_bytes, fps))
        return path


def _write_gif(tmp: str, frames: Iterable[np.ndarray], fps: float, extra_colours: Sequence) -> None:
    it = iter(frames)
    try:
        first = np.asarray(next(it))
    except StopIteration:
        raise ValueError("no frames to write") from None
    mapper = PaletteMapper(first, extra_colours)
    _encode_gif(tmp, itertools.chain([mapper(first)], (mapper(f) for f in it)), mapper.palette_bytes, fps)


def _encode_gif(tmp: str, indexed: Iterator[Any], palette: bytes, fps: float) -> None:
    """Encode "P" images on one palette, drawn from ``indexed`` while the file is written."""
    import imageio.v3 as iio

    head = np.asarray(next(indexed))  # palette indices; the palette travels as pillow's ``palette`` option
    with iio.imopen(tmp, "w", plugin="pillow", extension=".gif") as writer:
        writer.write(
            head,
            is_batch=False,
            save_all=True,
            append_images=indexed,
            palette=palette,
            duration=int(round(1000.0 / fps)),
            loop=0,
            optimize=True,
            disposal=1,
        )


def _write_mp4(tmp: str, frames: Iterable[np.ndarray], fps: float) -> None:
    import imageio.v2 as iio2

    it = iter(frames)
    first = np.asarray(next(it))
    writer = iio2.get_writer(tmp, format="FFMPEG", mode="I", fps=fps)
    try:
        writer.append_data(first)
        for frame in _same_size(it, first.shape):
            writer.append_data(frame)
    finally:
        writer.close()
