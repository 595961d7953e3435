"""Reading scenario files: regular files of bounded size, and typed TOML fields.

Every reader raises :class:`ScenarioError` naming the file, the key and
the problem in one line; arrays are measured against their limit before
any element is converted, so an oversized file is refused in constant time.
"""

from __future__ import annotations

import math
import os
import stat
import tomllib
from typing import Any

from .errors import UserError

Point = tuple[float, float]
Ring = tuple[Point, ...]

#: Largest scenario file read (a real one is a few kB; tomllib reads about 4 MB/s).
MAX_FILE_BYTES = 4 * 1024 * 1024
#: Most vertices of the target, outer ring and holes together.
MAX_VERTICES = 20_000
#: Most holes in the target.
MAX_HOLES = 1_000


class ScenarioError(UserError, ValueError):
    """A scenario file is unreadable or invalid; ``str()`` is one line."""

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        where = f"{source}: {key}: " if key else f"{source}: "
        super().__init__(where + problem)


def read_text(path: str | os.PathLike[str], source: str) -> str:
    """The UTF-8 text of a regular file of at most MAX_FILE_BYTES."""
    raw = _read_regular_file(path, source)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(source, "", f"not UTF-8 text (byte {exc.start})") from None


def _read_regular_file(path: str | os.PathLike[str], source: str) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most MAX_FILE_BYTES."""
    try:
        # O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise ScenarioError(source, "", f"cannot read file ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ScenarioError(source, "", f"not a regular file ({_file_kind(info.st_mode)})")
        if info.st_size > MAX_FILE_BYTES:
            raise ScenarioError(
                source, "", f"file is {info.st_size} bytes; a scenario file may have at most {MAX_FILE_BYTES}"
            )
        chunks, total = [], 0
        while total <= MAX_FILE_BYTES:  # the file may grow while it is read
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > MAX_FILE_BYTES:
            raise ScenarioError(source, "", f"file has more than {MAX_FILE_BYTES} bytes (the most a scenario may have)")
        return b"".join(chunks)
    except OSError as exc:
        raise ScenarioError(source, "", f"cannot read file ({exc.strerror or exc})") from None
    finally:
        os.close(fd)


def _file_kind(mode: int) -> str:
    for test, kind in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return kind
    return "not a plain file"


def read_toml(text: str, source: str) -> dict[str, Any]:
    """TOML text as a dict; too long, malformed or too deeply nested text is a ScenarioError."""
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError(
            source, "", f"text has {len(text)} characters; a scenario may have at most {MAX_FILE_BYTES}"
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(source, "", f"invalid TOML ({exc})") from None
    except RecursionError:  # tomllib recurses once per level of nested arrays and inline tables
        raise ScenarioError(source, "", "invalid TOML (arrays or inline tables nested too deeply)") from None


def type_name(v: Any) -> str:
    return {dict: "table", list: "array", str: "string", bool: "boolean", int: "integer", float: "float"}.get(
        type(v), type(v).__name__
    )


def read_str(v: Any, key: str, src: str) -> str:
    if not isinstance(v, str):
        raise ScenarioError(src, key, f"must be a string, got {type_name(v)}")
    return v


def read_int(v: Any, key: str, src: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ScenarioError(src, key, f"must be an integer, got {type_name(v)}")
    return v


def read_number(v: Any, key: str, src: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ScenarioError(src, key, f"must be a number, got {type_name(v)}")
    if not math.isfinite(v):
        raise ScenarioError(src, key, f"must be finite, got {v}")
    return float(v)


def read_array(v: Any, key: str, src: str, most: int | None = None, what: str = "entries") -> list[Any]:
    if not isinstance(v, list):
        raise ScenarioError(src, key, f"must be an array, got {type_name(v)}")
    if most is not None and len(v) > most:
        raise ScenarioError(src, key, f"has {len(v)} {what}; at most {most} supported")
    return v


def read_numbers(v: Any, key: str, src: str, length: int) -> list[float]:
    items = read_array(v, key, src)
    if len(items) != length:
        raise ScenarioError(src, key, f"must have {length} numbers, got {len(items)}")
    return [read_number(x, f"{key}[{i}]", src) for i, x in enumerate(items)]


def read_holes(v: Any, outer: Any, src: str) -> tuple[Ring, ...]:
    """``target.holes``, with the vertex budget shared with the outer ring ``outer``."""
    items = read_array(v, "target.holes", src, most=MAX_HOLES, what="holes")
    left = MAX_VERTICES - (len(outer) if isinstance(outer, list) else 0)
    holes = []
    for i, h in enumerate(items):
        key = f"target.holes[{i}]"
        ring = read_ring(h, key, src, most=max(left, 0))
        left -= len(ring)
        holes.append(ring)
    return tuple(holes)


def read_ring(v: Any, key: str, src: str, most: int = MAX_VERTICES) -> Ring:
    if isinstance(v, list) and len(v) > most:
        raise ScenarioError(
            src,
            key,
            f"has {len(v)} vertices: over the limit of {MAX_VERTICES} for the whole target (polygon and holes together)",
        )
    pts = read_array(v, key, src)
    ring = tuple(tuple(read_numbers(p, f"{key}[{i}]", src, length=2)) for i, p in enumerate(pts))
    if len(ring) > 1 and ring[0] == ring[-1]:
        ring = ring[:-1]
    return ring  # type: ignore[return-value]


def read_choice(v: Any, key: str, src: str, options: tuple[str, ...]) -> str:
    s = read_str(v, key, src)
    if s not in options:
        raise ScenarioError(src, key, f"must be one of {', '.join(repr(o) for o in options)}, got {s!r}")
    return s
