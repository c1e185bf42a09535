"""Precedence as difference constraints: "the leader leaves a before the other reaches b".

Each robot's lag (how much later than its solo optimum it is, cumulated along its path) is
a nondecreasing chain of unknowns; a precedence between the two robots is one difference
x[v] ≥ x[u] + w. The least solution of such a system is the longest paths from a zero
node (Bellman–Ford); a positive cycle (through the zero node: an unknown forced below 0)
proves the system infeasible. Used by :mod:`coordspace.planning.mixed` for both the
relaxation bounds and the waits at rest points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ChainGraph", "longest_paths", "precedence_edges"]


def longest_paths(n: int, edges: np.ndarray, weights: np.ndarray,
                   chains: list[tuple[int, int]]) -> np.ndarray | None:
    """Least solution x ≥ 0 of x[v] ≥ x[u] + w (node 0 is fixed at 0), None if none.

    Args:
        n: Number of nodes (0 is the zero node).
        edges: (E, 2) pairs (u, v).
        weights: (E,) weights w.
        chains: Node ranges [first, last) that are nondecreasing chains (x[k] ≥ x[k−1]).
    """
    x = np.full(n, -np.inf)
    x[0] = 0.0
    for first, _ in chains:
        x[first] = max(x[first], 0.0)
    for _ in range(n + 1):
        old = x.copy()
        for first, last in chains:
            x[first:last] = np.maximum.accumulate(np.maximum(x[first:last], 0.0))
        if len(edges):
            np.maximum.at(x, edges[:, 1], x[edges[:, 0]] + weights)
        if x[0] > 0.0:
            return None  # x[zero] > 0: a positive cycle through the zero node
        if np.array_equal(old, x):
            return x
    return None


def precedence_edges(points: np.ndarray, leader: int, profiles,
                     index_of) -> tuple[np.ndarray, np.ndarray] | None:
    """Edges of "leader leaves a before the other arrives at b" for (a, b) points.

    Args:
        points: (P, 2) the points (s1, s2) that the leader must leave first (for the
            leader's coordinate, the largest s it must have left; for the other's, the
            least s it must not have reached).
        leader: 0 or 1.
        profiles: Has ``arrival(robot, s)``: the solo arrival time t*_r(s) [s].
        index_of: (robot, s, leaving) ↦ node indices (0 for "none": at its start).

    Returns:
        (edges, weights), or None if a point asks the leader to leave s = 1.
    """
    other = 1 - leader
    a, b = points[:, leader], points[:, other]
    if np.any(a >= 1.0):
        return None  # the leader never leaves its goal
    u = index_of(leader, a, True)
    v = index_of(other, b, False)
    w = profiles.arrival(leader, a) - profiles.arrival(other, b)
    return np.stack((u, v), axis=1), w


class ChainGraph:
    """Node numbering of one system: node 0 is zero, then each robot's chain."""

    def __init__(self, sizes: tuple[int, int]):
        self.start = (1, 1 + sizes[0])
        self.n = 1 + sizes[0] + sizes[1]
        self.chains = [(self.start[0], self.start[0] + sizes[0]),
                       (self.start[1], self.start[1] + sizes[1])]

    def node(self, robot: int, k: np.ndarray) -> np.ndarray:
        """Node of chain element k (k = -1: the zero node)."""
        return np.where(k < 0, 0, self.start[robot] + k)

    def solve(self, systems: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray | None:
        """The least solution of the chains and the (edges, weights) ``systems``, or None.

        Of several constraints on one edge only the largest weight binds.
        """
        edges = np.concatenate([e for e, _ in systems]) if systems else np.empty((0, 2), int)
        weights = np.concatenate([w for _, w in systems]) if systems else np.empty(0)
        # the largest weight per edge is the one that binds
        if len(edges):
            key = edges[:, 0] * self.n + edges[:, 1]
            order = np.lexsort((-weights, key))
            key, edges, weights = key[order], edges[order], weights[order]
            first = np.concatenate(([True], key[1:] != key[:-1]))
            edges, weights = edges[first], weights[first]
        return longest_paths(self.n, edges.astype(np.int64), weights, self.chains)
