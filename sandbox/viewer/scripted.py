"""Scripted input for the app loops: a frame's events are the queue's plus the script's for that frame.

Tests and headless runs drive the app, the editor and the compare window
with ``run(frames, script)``; ``script`` maps a frame index (counted from
the start of that ``run`` call) to extra events, or is a function of it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

Script = Mapping[int, Sequence[Any]] | Callable[[int], Sequence[Any]]


def frame_events(pg: Any, script: Script | None, k: int) -> list[Any]:
    """The events of frame ``k``: pygame's queue (when a display is open), then the script's."""
    events: list[Any] = list(pg.event.get()) if pg.display.get_init() else []
    if script is not None:
        events.extend(script(k) if callable(script) else script.get(k, ()))
    return events
