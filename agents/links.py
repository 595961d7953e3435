"""``learned-links``, ``learned-compact`` and ``learned-compact-small``: a learned actor flown with its comm links kept.

The learned actors learn to stay connected only through the reward, and at
the edge of the comm range a link can break for a step or for good: on
small swarms with large disks, where spreading out puts neighbours just
inside the range, a swarm often ends the episode in pieces (docs/training.md,
"Keeping the links at flight time"). :class:`LinkKeptPolicy` flies the actor's
thrust through :func:`keep_links`, the rule ``lloyd`` keeps its links by:
over the comm graph's minimum spanning forest, a UAV's step may not take its
next position or its rest point farther than ``comm_range - margin`` from its
parent's (here a margin of :data:`SLACK` of the range). It is applied only
where the actor's thrust would split a group, and only to the UAVs that
would leave its largest piece (the rest fly as the actor asks, so a dense
swarm keeps its spread): each of those flies the blend of its own thrust and
its tree parent's (already kept) thrust with the most of its own that keeps
the link, the tree rooted in the largest piece. Its parent's thrust alone
keeps the link whenever it held at rest before the step. A UAV touching
another flies as asked: the step model has no contact, and under contact it
predicts splits that do not happen. What a UAV needs for this is what the
paper's Algorithm 1 gives it: the states of the UAVs it reaches, and its
parent's decision passed down the tree.

``learned-compact`` holds each link within :data:`HOLD` disk diameters as
well (3r, or the comm range less the slack where that is shorter). Disks
farther apart than 2r do not overlap, so a wider spacing covers nothing
more; the actors still stretch a small swarm's links to the range, and on
a band the chain's ends are then held where the band bends away
(docs/training.md, "Small swarms stretched to the comm range"). A dense
swarm, spaced under 2r, is not held at all. What the hold costs: a link
across a gap of the target wider than 3r, and a long thin swarm, which
the actor keeps pushing apart, bunches under 2r against it (which is why
``learned-links`` stays the default).

``learned-compact-small`` holds the links within 3r only while the swarm
has at most :data:`SMALL` live UAVs, and flies as ``learned-links`` above
that: the hold lifts the 3-UAV band cells and costs the swarms of 12 and
more, and between the two the flights found no difference that counts
(docs/training.md, "The 3r hold for small swarms only"). The swarm is
counted every step, so a swarm that grows past :data:`SMALL` is let go,
and one cut down to it is held. ``learned-sym`` keeps the links of the
actor flown over the square's symmetries (agents/symmetric.py) the same way.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sandbox.core.env import CoverageEnv
from sandbox.core.graph import collision_pairs, components

from .learned import LearnedPolicy
from .lloyd import predicted, spanning_forest, step_model

#: the shares of its own thrust a UAV tries, most first, before flying its parent's alone
BLENDS = np.array([1.0, 0.75, 0.5, 0.25, 0.0])
#: the slack kept under the comm range, as a share of it: the step model is exact but for collisions and
#: forces from faults, and a wider slack (``lloyd``'s 6%) holds a spread swarm tighter than the actor flies it
SLACK = 0.01
#: how near two bodies' surfaces count as touching (plane units): such UAVs fly as the actor asks
CONTACT = 0.01
#: ``learned-compact``'s longest link, in disk diameters (2r)
HOLD = 1.5
#: the most live UAVs ``learned-compact-small`` holds within 3r
SMALL = 8


def keep_links(
    pos: np.ndarray,
    vel: np.ndarray,
    labels: np.ndarray,
    thrust: np.ndarray,
    comm_range: float,
    model: tuple[float, float, float, float, float],
    touching: np.ndarray | None = None,
    hold: float = np.inf,
) -> np.ndarray:
    """``thrust`` (n, 2) with each UAV's step kept within its spanning-tree link.

    ``pos``, ``vel`` (n, 2) and ``labels`` (n,) are the live UAVs' positions,
    velocities and comm components (labels 0..K-1), ``model``
    :func:`agents.lloyd.step_model`'s coefficients. A component whose UAVs'
    next positions and rest points under ``thrust`` stay one group within
    ``safe = min(comm_range * (1 - SLACK), hold)`` flies ``thrust``
    unchanged: links may break there while others hold the group together. In
    a component that would split, its largest piece flies as asked and the
    spanning tree is rooted in it (:func:`_leaving`); in Prim order (parent
    first) each UAV of the other pieces gets the first blend
    ``b * own + (1 - b) * parent's`` of :data:`BLENDS` whose next position and
    rest point (:func:`agents.lloyd.predicted`) both lie within
    ``safe`` of its parent's, or the blend that overshoots least. A UAV marked
    in ``touching`` (n,) flies its own thrust: the step model has no contact,
    so what it predicts for a UAV pressed against another is not to be trusted.
    """
    thrust = np.asarray(thrust, dtype=float)
    out = thrust.copy()
    if len(pos) < 2:
        return out
    safe = min(comm_range * (1.0 - SLACK), hold)
    nxt, rest = predicted(pos, vel, out, model)
    leaving, roots = _leaving(nxt, rest, labels, safe)
    if touching is not None:
        leaving &= ~np.asarray(touching, dtype=bool)
    if not leaving.any():
        return out
    order, parent = spanning_forest(pos, comm_range, labels, roots)
    for i in order.tolist():
        j = parent[i]
        if j < 0 or not leaving[i]:
            continue
        blends = BLENDS[:, None] * thrust[i] + (1.0 - BLENDS[:, None]) * out[j]
        cn, cr = predicted(pos[i], vel[i], blends, model)
        over = np.maximum(np.hypot(*(cn - nxt[j]).T), np.hypot(*(cr - rest[j]).T)) - safe
        fits = np.flatnonzero(over <= 0.0)
        k = int(fits[0]) if len(fits) else int(np.argmin(over))
        out[i] = blends[k]
        nxt[i], rest[i] = cn[k], cr[k]
    return out


def _leaving(nxt: np.ndarray, rest: np.ndarray, labels: np.ndarray, safe: float) -> tuple[np.ndarray, dict[int, int]]:
    """Which UAVs the thrust would take out of their group, and a root in each group's largest piece.

    Two UAVs stay linked if both their next positions and their rest points lie
    within ``safe``. In each comm component the largest piece of that graph (ties:
    the one holding the lowest index) keeps flying as asked; the UAVs of its other
    pieces are leaving. Returns the mask and, per component that would split, a
    member of its largest piece to root its spanning tree at.
    """
    leaving = np.zeros(len(labels), dtype=bool)
    roots: dict[int, int] = {}
    for k in np.unique(labels).tolist():
        members = np.flatnonzero(labels == k)
        if len(members) < 2:
            continue
        a, b = nxt[members], rest[members]
        dn = np.hypot(*(a[:, None, :] - a[None, :, :]).transpose(2, 0, 1))
        dr = np.hypot(*(b[:, None, :] - b[None, :, :]).transpose(2, 0, 1))
        i, j = np.nonzero(np.triu(np.maximum(dn, dr) <= safe, 1))
        piece, count = components(len(members), np.stack([i, j], axis=1))
        if count == 1:
            continue
        main = int(np.argmax(np.bincount(piece)))
        leaving[members] = piece != main
        roots[k] = int(members[np.flatnonzero(piece == main)[0]])
    return leaving, roots


#: each link-keeping policy's name and the most live UAVs it holds within 3r
HELD_UPTO = {"learned-links": 0, "learned-compact": np.inf, "learned-compact-small": SMALL, "learned-sym": SMALL}


class InnerActorView:
    """What a policy built on a learned one shows of it: its checkpoint's ``meta``, and for the inspector the
    actor's own weights, action names and withheld actions (what it asked for before any rule changed it)."""

    inner: Any

    @property
    def meta(self) -> dict[str, Any]:
        return self.inner.meta

    def weights(self, obs: np.ndarray) -> np.ndarray:
        return self.inner.weights(obs)

    def action_labels(self) -> tuple[str, ...]:
        return self.inner.action_labels()

    def withheld(self, obs: np.ndarray) -> np.ndarray:
        return self.inner.withheld(obs)


class LinkKeptPolicy(InnerActorView):
    """A learned actor (the default unless one is given) whose thrust goes through :func:`keep_links`,
    flown as ``name`` (:data:`HELD_UPTO`): with the links held within :data:`HOLD` disk diameters too while
    the swarm has no more live UAVs than that policy holds."""

    def __init__(self, inner: LearnedPolicy, name: str = "learned-links") -> None:
        if name not in HELD_UPTO:
            raise ValueError(f"{name!r} is not one of {', '.join(HELD_UPTO)}")
        self.inner, self.upto = inner, HELD_UPTO[name]
        self.name = self.label = name
        self._model: tuple[float, float, float, float, float] | None = None
        self._dt: float | None = None

    def reset(self, env: CoverageEnv, seed: int | None = None) -> None:
        self.inner.reset(env, seed)
        self._dt, self._model = env.scenario.dt, step_model(env.scenario.dt)

    def act(self, env: CoverageEnv, obs: dict[str, np.ndarray]) -> dict[str, Any]:
        acts = self.inner.act(env, obs)
        if self._model is None or self._dt != env.scenario.dt:
            self._dt, self._model = env.scenario.dt, step_model(env.scenario.dt)
        names = [f"uav_{g}" for g in env.live_index.tolist()]
        if len(names) < 2 or not acts:
            return acts
        thrust = np.array([np.asarray(acts.get(a, np.zeros(2)), dtype=float) for a in names])
        kept = kept_thrust(env, thrust, self._model, len(names) <= self.upto)
        return {a: kept[k].astype(np.float32) for k, a in enumerate(names) if a in acts}


def kept_thrust(
    env: CoverageEnv, thrust: np.ndarray, model: tuple[float, float, float, float, float], compact: bool = False
) -> np.ndarray:
    """:func:`keep_links` on ``env``'s live UAVs now: ``thrust`` (n, 2) in ``env.live_index`` order, touching
    UAVs exempt, each link held within :data:`HOLD` disk diameters too where ``compact``; what
    ``learned-links`` (``learned-compact``) flies and what ``train --keep-links`` (``--compact-links``)
    applies to the sampled thrust."""
    live = env.live_index
    if len(live) < 2:
        return np.asarray(thrust, dtype=float)
    positions, velocities = env.world.state()
    pos = positions[live]
    touching = np.zeros(len(live), dtype=bool)
    touching[collision_pairs(pos, env.scenario.body_radius + CONTACT / 2).ravel()] = True
    s = env.scenario
    hold = HOLD * 2.0 * s.coverage_radius if compact else np.inf
    return keep_links(pos, velocities[live], env.graph.labels, thrust, s.comm_range, model, touching, hold)
