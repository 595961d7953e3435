"""The swarm's pairwise structure: comm graph, reachable sets, collisions, neighbours.

Everything is a pure function of positions (an ``(N, 2)`` float array) and
scalars. Paper references are to DDMDAC (``shared/paper/ddmdac.md``):

* Eq. 2: agents i and j can talk when ``|A_i A_j| <= R_c`` (:func:`comm_edges`);
* Algorithm 1: the set ``G_i^C`` of agents reachable from i through those links,
  for every agent at once as component labels (:func:`components`);
* Eqs. 7-8: two bodies collide when ``f_i + f_j > d_ij`` (:func:`collision_pairs`);
* Section 2.4: a UAV observes only agents it can reach, here its ``k`` nearest
  (:func:`neighbour_table`).

:func:`tables` computes all of them from one search for close pairs; it is the
numpy reference that the optional C backend is tested against.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
import shapely

#: Up to this many agents every pair is examined (a dense distance matrix); above it a
#: shapely STRtree finds the pairs within a radius, so the cost grows with the links, not N^2.
DENSE_LIMIT = 128


class Graph(NamedTuple):
    """The communication graph of Eq. 2 and its connected components."""

    edges: np.ndarray  # (E, 2) int64, i < j, d_ij <= comm_range
    labels: np.ndarray  # (N,) component id per agent, 0..K-1 in order of each component's lowest index
    count: int  # K, the number of components


class Tables(NamedTuple):
    """What one evaluation needs of the swarm's pairs (see :func:`tables`)."""

    graph: Graph
    pairs: np.ndarray  # (P, 2) int64, i < j: the colliding pairs of Eq. 8
    near: np.ndarray  # (N, k) int64: up to k reachable agents, nearest first, -1 pads


def close_pairs(pos: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pairs (i, j), i < j, with ``d_ij <= radius``, and their squared distances.

    Sorted by (i, j). ``radius`` may be ``inf`` (every pair).
    """
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    if n < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0)
    if n <= DENSE_LIMIT or not np.isfinite(radius):
        i, j = _upper_pairs(n) if n <= DENSE_LIMIT else np.triu_indices(n, 1)
    else:
        pts = shapely.points(pos)
        i, j = shapely.STRtree(pts).query(pts, predicate="dwithin", distance=radius)
        keep = i < j
        order = np.lexsort((j[keep], i[keep]))
        i, j = i[keep][order], j[keep][order]
    diff = pos[i] - pos[j]
    d2 = np.einsum("ij,ij->i", diff, diff)
    if np.isfinite(radius):
        keep = d2 <= radius * radius
        i, j, d2 = i[keep], j[keep], d2[keep]
    return i.astype(np.int64), j.astype(np.int64), d2


@functools.lru_cache(maxsize=DENSE_LIMIT + 1)
def _upper_pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.triu_indices(n, 1)`` for ``n <= DENSE_LIMIT``, read-only and kept per ``n``
    (building them costs more than the pair search itself)."""
    i, j = np.triu_indices(n, 1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def comm_edges(pos: np.ndarray, comm_range: float) -> np.ndarray:
    """Eq. 2: the pairs (i, j), i < j, with ``|A_i A_j| <= comm_range``, as an (E, 2) array."""
    i, j, _ = close_pairs(pos, comm_range)
    return np.stack([i, j], axis=1)


def components(n: int, edges: np.ndarray) -> tuple[np.ndarray, int]:
    """Algorithm 1's result for every agent at once: component labels and their count.

    Two agents share a label exactly when one is reachable from the other
    through the comm graph. Vectorized union-find (each edge hooks the larger
    root onto the smaller, then pointer jumping) instead of one DFS per agent.
    Labels are numbered 0..K-1 in order of each component's lowest index.
    """
    parent = np.arange(n)
    if len(edges):
        a, b = edges[:, 0], edges[:, 1]
        while True:
            ra, rb = parent[a], parent[b]
            differ = ra != rb
            if not differ.any():
                break
            np.minimum.at(parent, np.maximum(ra[differ], rb[differ]), np.minimum(ra[differ], rb[differ]))
            while True:  # pointer jumping until every node points at a root
                grand = parent[parent]
                if np.array_equal(grand, parent):
                    break
                parent = grand
    root = parent == np.arange(n)  # each component's root is its lowest index
    number = np.cumsum(root) - 1  # roots numbered in ascending order
    return number[parent].astype(np.int64), int(np.count_nonzero(root))


def comm_graph(pos: np.ndarray, comm_range: float) -> Graph:
    """Eq. 2 links plus the reachable sets (Algorithm 1) as labels."""
    edges = comm_edges(pos, comm_range)
    labels, count = components(len(pos), edges)
    return Graph(edges, labels, count)


def collision_pairs(pos: np.ndarray, body_radius: float | np.ndarray) -> np.ndarray:
    """Eq. 8's test: pairs (i, j), i < j, with ``f_i + f_j > d_ij`` (one radius, or one per agent)."""
    pos = np.asarray(pos, dtype=float)
    radii = np.broadcast_to(np.asarray(body_radius, dtype=float), (len(pos),))
    if len(pos) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    i, j, d2 = close_pairs(pos, 2 * float(radii.max()))
    hit = radii[i] + radii[j] > np.sqrt(d2)
    return np.stack([i[hit], j[hit]], axis=1)


def neighbour_table(n: int, i: np.ndarray, j: np.ndarray, d2: np.ndarray, labels: np.ndarray, k: int) -> np.ndarray:
    """For each agent, up to ``k`` agents of its component among the candidate pairs, nearest first.

    ``(i, j, d2)`` are candidate pairs with i < j (from :func:`close_pairs`).
    Equal distances are ordered by agent index; rows are padded with -1.
    """
    out = np.full((n, k), -1, dtype=np.int64)
    same = labels[i] == labels[j]
    src = np.concatenate([i[same], j[same]])
    dst = np.concatenate([j[same], i[same]])
    dist = np.concatenate([d2[same], d2[same]])
    order = np.lexsort((dst, dist, src))
    src, dst = src[order], dst[order]
    rank = np.arange(len(src)) - np.searchsorted(src, src)
    sel = rank < k
    out[src[sel], rank[sel]] = dst[sel]
    return out


def _candidate_radius(n: int, comm_range: float, body_radius: float) -> float:
    """How far :func:`tables` looks for pairs: everywhere for a small swarm, else twice the longer range."""
    return np.inf if n <= DENSE_LIMIT else 2.0 * max(comm_range, body_radius)


def tables(pos: np.ndarray, comm_range: float, body_radius: float, k: int) -> Tables:
    """Comm graph (Eq. 2, Algorithm 1), collision pairs (Eq. 8) and neighbour table, from one pair search.

    Up to :data:`DENSE_LIMIT` agents the neighbours are the ``k`` nearest of the
    whole component; above it only agents within ``2 * comm_range`` are candidates.
    """
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    i, j, d2 = close_pairs(pos, _candidate_radius(n, comm_range, body_radius))
    linked = d2 <= comm_range * comm_range
    edges = np.stack([i[linked], j[linked]], axis=1)
    labels, count = components(n, edges)
    hit = 2.0 * body_radius > np.sqrt(d2)
    pairs = np.stack([i[hit], j[hit]], axis=1)
    return Tables(Graph(edges, labels, count), pairs, neighbour_table(n, i, j, d2, labels, k))


def without_links(
    tab: Tables, pos: np.ndarray, failed: np.ndarray, comm_range: float, body_radius: float, k: int
) -> Tables:
    """``tab`` with the comm links ``failed`` (a mask over ``tab.graph.edges``) removed: the reachable
    sets (Algorithm 1) and the neighbour table follow the graph that is left; collisions do not change."""
    edges = tab.graph.edges[~failed]
    n = len(pos)
    labels, count = components(n, edges)
    i, j, d2 = close_pairs(pos, _candidate_radius(n, comm_range, body_radius))
    return Tables(Graph(edges, labels, count), tab.pairs, neighbour_table(n, i, j, d2, labels, k))


def component_key(sizes: np.ndarray, areas: np.ndarray | None = None) -> np.ndarray:
    """The order of "largest": agents per component, plus under 0.5 for covered area
    (so area only breaks ties of size); ``argmax`` picks the lowest id among equal keys."""
    if areas is None or not len(sizes):
        return np.asarray(sizes, dtype=float)
    areas = np.asarray(areas, dtype=float)
    return sizes + areas * (0.5 / (areas.max() + 1.0))


def largest_component(labels: np.ndarray, count: int, areas: np.ndarray | None = None) -> int:
    """The component with most agents (ties: more covered area, then lower id); -1 when there is none."""
    if count == 0:
        return -1
    return int(np.argmax(component_key(np.bincount(labels, minlength=count), areas)))


def component_rank(labels: np.ndarray, count: int, areas: np.ndarray | None = None) -> np.ndarray:
    """Each component's place in :func:`largest_component`'s order (0: the largest)."""
    order = np.lexsort((np.arange(count), -component_key(np.bincount(labels, minlength=count), areas)))
    rank = np.empty(count, dtype=np.int64)
    rank[order] = np.arange(count)
    return rank
