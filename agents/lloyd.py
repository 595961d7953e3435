"""The classical baseline: Lloyd / Voronoi coverage that never breaks a comm link.

Each step, :class:`LloydPolicy`

1. takes the live UAVs' positions, velocities and comm components from
   ``env.state_arrays()`` and picks the *main* component (most UAVs, ties:
   nearest to the target);
2. gives every UAV of the main component a goal: the centroid of its
   Voronoi cell (among main-component UAVs) clipped to ``env.target``,
   projected into the cell when a concave cell or a hole puts the centroid
   outside; a UAV whose cell misses the target heads for the nearest point of
   the target. UAVs of other components head for the nearest main-component
   UAV so they join it;
3. turns goals into discrete actions with the exact linear model of the
   pymunk step (:func:`step_model`): with damping, one step of thrust moves
   the point where a UAV would come to rest by a fixed pulse ``P`` along the
   thrust axis, whatever its velocity. So each UAV picks the action whose
   rest point ends nearest its goal, and stays unless a pulse brings it
   closer by more than a hysteresis band: momentum is accounted for and
   UAVs do not oscillate around their goals;
4. keeps links: the comm graph's minimum spanning forest is fixed for the
   step; UAVs decide in Prim order (parent before child), and a UAV only
   takes an action that keeps both its next position and its rest point
   within ``comm_range - margin`` of its parent's (the segment between the
   two is the coasting path, so if everyone stayed afterwards the link would
   hold for ever). Copying the parent's action always satisfies this, so a
   connected swarm stays connected (up to collision impulses). Actions whose
   next position or rest point comes within two body radii (plus a margin)
   of another UAV are avoided when possible.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import shapely
from shapely.ops import nearest_points

from sandbox.core.env import CoverageEnv
from sandbox.core.world import ACTION_VECTORS, MASS, RETENTION, STAY, SUBSTEPS, THRUST


@functools.cache
def step_model(dt: float) -> tuple[float, float, float, float, float]:
    """Coefficients of one env step of the pymunk integrator, per axis.

    Returns ``(A, B, C, D, coast)`` such that after one step with unit thrust
    direction ``u`` from velocity ``v``: displacement ``= A v + B u``, new
    velocity ``= C v + D u``; ``coast * v`` is how far a UAV drifts on
    "stay" from velocity ``v`` until it stops. Chipmunk integrates positions
    with the old velocity first, then damps and accelerates the velocity.
    """
    h = dt / SUBSTEPS
    q = RETENTION ** (h / 0.1)
    acc = THRUST / MASS
    p_v, v_v, p_u, v_u = 0.0, 1.0, 0.0, 0.0
    for _ in range(SUBSTEPS):
        p_v += h * v_v
        v_v = q * v_v
        p_u += h * v_u
        v_u = q * v_u + acc * h
    return p_v, p_u, v_v, v_u, h / (1.0 - q)


def predicted(
    pos: np.ndarray, vel: np.ndarray, thrust: np.ndarray, model: tuple[float, float, float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Where a UAV at ``pos`` moving at ``vel`` will be after one step of ``thrust`` (broadcast over
    leading axes), and where it comes to rest if it stays from then on, by :func:`step_model`'s ``model``."""
    A, B, _, D, coast = model
    return pos + A * vel + B * thrust, pos + coast * vel + (B + coast * D) * thrust


def spanning_forest(
    pos: np.ndarray, comm_range: float, labels: np.ndarray, roots: dict[int, int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum spanning forest of the comm graph (Prim, one tree per component).

    Returns ``(order, parent)``: every agent appears once in ``order`` after its
    parent; roots (one per component: ``roots[label]`` where given, else the
    member nearest the component's centroid) have parent -1. Shortest links
    are kept, so they have the most slack.
    """
    n = len(pos)
    diff = pos[:, None, :] - pos[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    dist[dist > comm_range] = np.inf
    np.fill_diagonal(dist, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    order: list[int] = []
    done = np.zeros(n, dtype=bool)
    for k in np.unique(labels):
        members = np.flatnonzero(labels == k)
        if roots is not None and int(k) in roots:
            root = int(roots[int(k)])
        else:
            centre = pos[members].mean(axis=0)
            root = int(members[np.argmin(np.hypot(*(pos[members] - centre).T))])
        best = np.full(n, np.inf)
        via = np.full(n, -1, dtype=np.int64)
        node = root
        while True:
            done[node] = True
            order.append(node)
            closer = ~done & (dist[node] < best)
            best[closer] = dist[node][closer]
            via[closer] = node
            cand = np.where(done, np.inf, best)
            nxt = int(np.argmin(cand))
            if not np.isfinite(cand[nxt]):
                break
            parent[nxt] = via[nxt]
            node = nxt
    return np.array(order, dtype=np.int64), parent


def longest_link(pos: np.ndarray) -> float:
    """The longest link of the minimum spanning tree of all of ``pos`` (n, 2), every pair linkable; 0 for one
    UAV. How far a swarm stretches: its links cannot all be shorter."""
    _, parent = spanning_forest(pos, np.inf, np.zeros(len(pos), dtype=int))
    child = np.flatnonzero(parent >= 0)
    return float(np.hypot(*(pos[child] - pos[parent[child]]).T).max()) if len(child) else 0.0


def _separate(pos: np.ndarray, eps: float = 1e-4) -> np.ndarray:
    """Nudge coincident points apart (deterministically) so a Voronoi diagram exists."""
    pos = np.asarray(pos, dtype=float).copy()
    for i in range(1, len(pos)):
        for _ in range(8):
            d = np.hypot(*(pos[:i] - pos[i]).T)
            if d.min() >= eps:
                break
            ang = 2.399963 * i  # golden angle: distinct directions for each index
            pos[i] += 2 * eps * np.array([math.cos(ang), math.sin(ang)])
    return pos


class LloydPolicy:
    """Connectivity-preserving Lloyd coverage with the env's five discrete actions.

    ``margin`` is the slack kept below ``comm_range`` on spanning-tree links,
    ``hysteresis`` (a fraction of the pulse length) how much closer to its
    goal a move must bring a UAV before it leaves "stay".
    """

    name = "lloyd"

    def __init__(
        self,
        margin: float | None = None,
        hysteresis: float = 0.05,
        collision_margin: float = 0.02,
        iterations: int = 10,
        tolerance: float = 0.002,
        fine: bool = False,
    ) -> None:
        self.fine = fine
        if fine:  # also half and quarter thrust along each axis, applied as thrust vectors
            self.name = "lloyd-fine"
            self.candidates = np.concatenate([ACTION_VECTORS, 0.5 * ACTION_VECTORS[:4], 0.25 * ACTION_VECTORS[:4]])
        else:
            self.candidates = ACTION_VECTORS
        self.iterations = iterations
        self.tolerance = tolerance
        self.margin = margin
        self.hysteresis = hysteresis
        self.collision_margin = collision_margin
        self._model: tuple[float, float, float, float, float] | None = None
        self._dt: float | None = None

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        """Deterministic: nothing is random; only the step model is cached."""
        self._dt = env.scenario.dt
        self._model = step_model(env.scenario.dt)

    # -- goals ------------------------------------------------------------
    def goals(self, env: CoverageEnv, st: dict[str, Any] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Goal of each live UAV (rows follow ``live_index``) and the main-component mask
        (``st``: ``env.state_arrays()`` when the caller has it already)."""
        if st is None:
            st = env.state_arrays()
        live = st["live_index"]
        pos = st["positions"][live]
        labels = np.asarray(st["labels"])
        target = st["target"]
        n = len(live)
        goals = pos.copy()
        if n == 0:
            return goals, np.zeros(0, dtype=bool)
        main = self._main_component(pos, labels, target)
        in_main = labels == main
        idx = np.flatnonzero(in_main)
        if self._model is not None:  # start from where the UAVs would come to rest
            start = pos[idx] + self._model[4] * st["velocities"][live][idx]
        else:
            start = pos[idx]
        goals[idx] = self.lloyd_points(start, target, st["bounds"], st["coverage_radius"])
        others = np.flatnonzero(~in_main)
        if len(others):
            rc = st["comm_range"]
            for k in others:
                d = np.hypot(*(pos[idx] - pos[k]).T)
                j = idx[int(np.argmin(d))]
                off = pos[k] - pos[j]
                norm = float(np.hypot(*off))
                keep = 0.6 * rc
                goals[k] = pos[j] + off * (keep / norm) if norm > keep else pos[k]
        return goals, in_main

    def lloyd_points(
        self, points: np.ndarray, target: shapely.Geometry, bounds: tuple[float, ...], radius: float
    ) -> np.ndarray:
        """``iterations`` Lloyd iterations (centroids of the Voronoi cells clipped to the target).

        Looking several iterations ahead gives goals beyond one action's pulse,
        so the quantized UAVs keep moving until the partition is centroidal
        instead of freezing where each one-step centroid is closer than half a pulse.
        """
        x = np.asarray(points, dtype=float).copy()
        for _ in range(max(1, self.iterations)):
            cells = self._cells(x, target, bounds)
            new = np.array([self._cell_goal(x[k], cell, target, radius) for k, cell in enumerate(cells)])
            shift = float(np.abs(new - x).max())
            x = new
            if shift < self.tolerance:
                break
        return x

    @staticmethod
    def _main_component(pos: np.ndarray, labels: np.ndarray, target: shapely.Geometry) -> int:
        sizes = np.bincount(labels)
        biggest = np.flatnonzero(sizes == sizes.max())
        if len(biggest) == 1:
            return int(biggest[0])
        d = shapely.distance(target, shapely.points(pos))
        return int(min(biggest, key=lambda k: (float(d[labels == k].min()), int(k))))

    @staticmethod
    def _cells(pos: np.ndarray, target: shapely.Geometry, bounds: tuple[float, ...]) -> list[shapely.Geometry]:
        """Each point's Voronoi cell intersected with the target."""
        if len(pos) == 1:
            return [target]
        x0, y0, x1, y1 = bounds
        tx0, ty0, tx1, ty1 = target.bounds
        env_box = shapely.box(min(x0, tx0) - 1, min(y0, ty0) - 1, max(x1, tx1) + 1, max(y1, ty1) + 1)
        pos = _separate(pos)
        vor = shapely.voronoi_polygons(shapely.MultiPoint(pos), extend_to=env_box, ordered=True)
        polys = list(vor.geoms)
        if len(polys) != len(pos):  # GEOS merged near-duplicates: match by containment
            pts = shapely.points(pos)
            polys = [next((c for c in vor.geoms if c.covers(p)), shapely.Polygon()) for p in pts]
        cells = np.array(polys, dtype=object)
        try:
            return list(shapely.intersection(cells, target))
        except shapely.errors.GEOSException:
            # cocircular points (a symmetric swarm) can give self-intersecting Voronoi cells, which the
            # overlay refuses: repair those cells and intersect again
            bad = ~shapely.is_valid(cells)
            cells[bad] = shapely.make_valid(cells[bad])
            return list(shapely.intersection(cells, target))

    @staticmethod
    def _cell_goal(p: np.ndarray, region: shapely.Geometry, target: shapely.Geometry, radius: float) -> np.ndarray:
        if region.is_empty or region.area < 1e-12:
            region = target  # the cell misses the target: head for its nearest point
            q = nearest_points(region, shapely.Point(p))[0]
            return np.array(q.coords[0])
        c = region.centroid
        if region.contains(c):
            return np.array(c.coords[0])
        for depth in (radius, 0.5 * radius):  # as deep inside as the cell allows
            inner = region.buffer(-depth)
            if not inner.is_empty:
                return np.array(nearest_points(inner, c)[0].coords[0])
        return np.array(nearest_points(region, c)[0].coords[0])

    # -- actions -----------------------------------------------------------
    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        """One action per live agent: 0 north, 1 west, 2 south, 3 east, 4 stay."""
        if self._model is None or self._dt != env.scenario.dt:
            self.reset(env)
        assert self._model is not None
        st = env.state_arrays()
        live = st["live_index"]
        n = len(live)
        if n == 0:
            return {}
        _, B, _, D, coast = self._model
        pulse = B + coast * D  # how far one step of thrust moves the rest point
        pos = st["positions"][live]
        vel = st["velocities"][live]
        labels = np.asarray(st["labels"])
        goals, _ = self.goals(env, st)
        rc = float(st["comm_range"])
        margin = self.margin if self.margin is not None else max(0.02, 0.06 * rc)
        safe = rc - margin
        gap = 2.0 * float(st["body_radius"]) + self.collision_margin

        u = self.candidates  # (K, 2); index STAY is the zero vector
        nxt, rest = predicted(pos[:, None, :], vel[:, None, :], u[None, :, :], self._model)  # (n, K, 2) each
        err = np.hypot(*(rest - goals[:, None, :]).transpose(2, 0, 1))  # (n, K)
        err[:, STAY] -= self.hysteresis * pulse  # a move must beat staying by a margin

        order, parent = spanning_forest(pos, rc, labels)
        chosen = np.full(n, STAY, dtype=np.int64)
        pred_n = nxt[:, STAY].copy()
        pred_r = rest[:, STAY].copy()
        for i in order.tolist():
            cn, cr = nxt[i], rest[i]
            viol = np.zeros(len(u))
            j = parent[i]
            if j >= 0:
                dn = np.hypot(*(cn - pred_n[j]).T)
                dr = np.hypot(*(cr - pred_r[j]).T)
                viol = np.maximum(0.0, np.maximum(dn, dr) - safe)
            hit = np.zeros(len(u))
            if n > 1:
                others = np.arange(n) != i
                dn_all = np.hypot(*(cn[:, None, :] - pred_n[None, others, :]).transpose(2, 0, 1)).min(axis=1)
                dr_all = np.hypot(*(cr[:, None, :] - pred_r[None, others, :]).transpose(2, 0, 1)).min(axis=1)
                hit = np.maximum(0.0, gap - np.minimum(dn_all, dr_all))
            # lexicographic: keep the link, then avoid contact, then approach the goal
            k = int(np.lexsort((err[i], np.round(hit, 9), np.round(viol, 9)))[0])
            chosen[i] = k
            pred_n[i], pred_r[i] = cn[k], cr[k]

        names = [f"uav_{g}" for g in live.tolist()]
        alive_names = set(env.agents)
        if env.continuous or self.fine:
            return {a: u[chosen[k]].astype(np.float32) for k, a in enumerate(names) if a in alive_names}
        return {a: int(chosen[k]) for k, a in enumerate(names) if a in alive_names}


def rest_pulse(dt: float = 0.1) -> float:
    """How far one step of thrust from rest moves a UAV once it has stopped."""
    _, B, _, D, coast = step_model(dt)
    return B + coast * D


__all__ = ["LloydPolicy", "step_model", "predicted", "spanning_forest", "rest_pulse"]
