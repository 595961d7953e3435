"""The target being edited, as plain geometry: closed rings (boundary, then holes) and an open draft.

No pygame here: the editor turns mouse events into these operations and
draws the result. A vertex is named by a :data:`Ref` ``(ring, index)``,
with ``ring == DRAFT`` for the polygon still being drawn. Problems a user
can fix (too few vertices, deleting the boundary under its holes) are
:class:`~sandbox.core.errors.UserError` with a message to show.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import shapely
from shapely.validation import explain_validity

from ..core.errors import UserError

Point = tuple[float, float]
Ref = tuple[int, int]
#: The ring number of the polygon being drawn.
DRAFT = -1


class Sketch:
    """Closed rings (``rings[0]`` the outer boundary, the rest holes) and the ``draft`` being drawn."""

    def __init__(
        self,
        target: Sequence[Sequence[float]] = (),
        holes: Sequence[Sequence[Sequence[float]]] = (),
        digits: int | None = None,
    ) -> None:
        #: Decimals a placed or moved vertex is rounded to (None: kept as given), so a
        #: saved file reads 0.6 where the mouse gave 0.6000000000000001.
        self.digits = digits
        self.rings: list[list[Point]] = []
        if len(target):
            self.rings.append(_points(target))
            self.rings.extend(_points(h) for h in holes)
        self.draft: list[Point] = []
        self.version = 0  # bumped on every change, so cached checks know when to redo
        self._problems: tuple[int, dict[int, str]] | None = None

    def touch(self) -> None:
        """Note a change made from outside (the editor deleting a ring or clearing the draft)."""
        self.version += 1

    # -- reading ----------------------------------------------------------------------------
    def outer(self) -> tuple[Point, ...]:
        return tuple(self.rings[0]) if self.rings else ()

    def holes(self) -> tuple[tuple[Point, ...], ...]:
        return tuple(tuple(r) for r in self.rings[1:])

    def ring(self, r: int) -> list[Point]:
        return self.draft if r == DRAFT else self.rings[r]

    def copy_rings(self) -> list[list[Point]]:
        return [list(r) for r in self.rings]

    def pick(self, p: Point, radius: float) -> Ref | None:
        """The vertex nearest ``p`` within ``radius`` (world units), the draft's first on a tie; None if none."""
        best: Ref | None = None
        best_d = radius
        for r in (DRAFT, *range(len(self.rings))):
            for i, (x, y) in enumerate(self.ring(r)):
                d = math.hypot(x - p[0], y - p[1])
                if d <= best_d and (best is None or d < best_d):
                    best, best_d = (r, i), d
        return best

    def hole_at(self, p: Point) -> int | None:
        """The ring number of the hole containing ``p``, if any."""
        pt = shapely.Point(p)
        for r in range(1, len(self.rings)):
            if len(self.rings[r]) >= 3 and shapely.Polygon(self.rings[r]).contains(pt):
                return r
        return None

    def problems(self) -> dict[int, str]:
        """Ring number -> what is wrong with it (crossing edges, a hole outside the boundary), for drawing."""
        if self._problems is not None and self._problems[0] == self.version:
            return self._problems[1]
        out: dict[int, str] = {}
        outer = None
        for r, ring in enumerate(self.rings):
            poly = shapely.Polygon(ring)
            if not poly.is_valid:
                out[r] = explain_validity(poly)
            elif r == 0:
                outer = poly
            elif outer is not None and not outer.contains(poly):
                out[r] = "not inside the boundary"
        self._problems = (self.version, out)
        return out

    # -- changing ---------------------------------------------------------------------------
    def add(self, p: Point) -> None:
        """Add a vertex at the end of the draft."""
        self.draft.append(self._round(p))
        self.touch()

    def close(self) -> str:
        """Close the draft into the boundary (first) or a hole; returns what happened, to show."""
        n = len(self.draft)
        if n < 3:
            raise UserError(f"a polygon needs at least 3 vertices; this one has {n}: click to add more")
        self.rings.append(self.draft)
        self.draft = []
        self.touch()
        r = len(self.rings) - 1
        if r == 0:
            return f"closed the boundary ({n} vertices): draw holes inside it, or Ctrl+S to save"
        problem = self.problems().get(r)
        if problem is not None:
            return f"closed hole {r} ({n} vertices), but it is {problem}: Ctrl+S will refuse it"
        return f"closed hole {r} ({n} vertices)"

    def move(self, ref: Ref, p: Point) -> None:
        """Put the vertex ``ref`` at ``p``."""
        r, i = ref
        self.ring(r)[i] = self._round(p)
        self.touch()

    def delete(self, ref: Ref) -> str:
        """Delete the vertex ``ref``; a closed ring left with fewer than 3 goes away. Returns what happened."""
        r, i = ref
        ring = self.ring(r)
        if r == DRAFT or len(ring) > 3:
            del ring[i]
            self.touch()
            return "deleted a vertex"
        if r == 0 and len(self.rings) > 1:
            raise UserError("the boundary needs 3 vertices while it has holes: remove the holes first")
        del self.rings[r]
        self.touch()
        return "removed the boundary" if r == 0 else f"removed hole {r}"

    def translate_from(self, rings: Sequence[Sequence[Point]], shift: Point, bounds: Sequence[float]) -> None:
        """Set the rings to ``rings`` shifted by ``shift``, cut short so the target stays inside ``bounds``."""
        pts = [p for ring in rings for p in ring]
        if not pts:
            return
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        xmin, ymin, xmax, ymax = bounds
        dx = min(max(shift[0], xmin - min(xs)), xmax - max(xs))
        dy = min(max(shift[1], ymin - min(ys)), ymax - max(ys))
        self.rings = [[self._round((x + dx, y + dy)) for x, y in ring] for ring in rings]
        self.touch()

    def _round(self, p: Sequence[float]) -> Point:
        x, y = float(p[0]), float(p[1])
        if self.digits is None:
            return (x, y)
        return (round(x, self.digits) + 0.0, round(y, self.digits) + 0.0)  # + 0.0: no -0.0 in files


def _points(ring: Sequence[Sequence[float]]) -> list[Point]:
    return [(float(p[0]), float(p[1])) for p in ring]
