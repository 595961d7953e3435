"""The target's place in an episode: moved by the scenario's ``motion`` each step, or by hand between steps."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely
import shapely.affinity

from .inputs import check_point
from .observation import make_frame


class MovingTarget:
    """The part of :class:`~sandbox.core.env.CoverageEnv` that places the target (``target_offset``)."""

    scenario: Any
    world_center: np.ndarray
    world_half: np.ndarray
    vmax: float
    _local_target: shapely.Geometry
    _local_meet: np.ndarray  # the meeting point of _local_target (sandbox.core.observation.meeting_point)

    def _set_offset(self, offset: np.ndarray) -> None:
        """Put the (rotated) target at ``offset`` from where the scenario has it: the target drawn and
        observed moves; the coverage objects stay in the target's own frame."""
        s = self.scenario
        self.target_offset = np.asarray(offset, dtype=float)
        self.target = shapely.affinity.translate(self._local_target, *self.target_offset)
        shapely.prepare(self.target)
        self.target_area = float(self.target.area)
        self._frame = make_frame(
            self.target,
            self.world_center,
            self.world_half,
            self.vmax,
            s.coverage_radius,
            s.comm_range,
            self._local_meet + self.target_offset,
        )

    def move_target(self, offset: tuple[float, float]) -> None:
        """Move the whole target to ``offset`` (its translation from the scenario's position) between steps;
        it must stay inside the world bounds."""
        self._set_offset(np.array(self.check_target_offset(offset)))
        self._evaluate_quiet()

    def check_target_offset(self, offset: tuple[float, float]) -> tuple[float, float]:
        """``offset`` as floats if the moved target stays inside the world; else ValueError."""
        dx, dy = check_point("offset", offset)
        bx0, by0, bx1, by1 = self._local_target.bounds
        xmin, ymin, xmax, ymax = self.scenario.bounds
        if bx0 + dx < xmin or by0 + dy < ymin or bx1 + dx > xmax or by1 + dy > ymax:
            raise ValueError(f"offset: {(dx, dy)} moves the target outside the world bounds {self.scenario.bounds}")
        return dx, dy
