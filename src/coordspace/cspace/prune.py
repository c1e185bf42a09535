"""The collision region at full resolution, skipping blocks far from its boundary.

A coarse grid is evaluated first; on a block of b × b fine cells whose corners are all far
from d0 compared with the Lipschitz slack (L1 h1 + L2 h2)/2 of the block, every fine point
is decided without evaluating it: free when min corner − slack > d0, colliding when
max corner + slack ≤ d0. Only the remaining blocks are evaluated point by point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.cspace.space import CoordinationSpace
from coordspace.exceptions import ModelError
from coordspace.geometry.grid import capsule_distance_grid

__all__ = ["PrunedRegion", "pruned_collision_region"]


@dataclass(frozen=True)
class PrunedRegion:
    """The collision region {d ≤ d0} on a grid, computed with pruning.

    Attributes:
        s1: Grid of s1, shape (R1,).
        s2: Grid of s2, shape (R2,).
        collision: Whether each grid point is in the region, shape (R1, R2).
        evaluated_fraction: Fraction of the grid points whose distance was evaluated.
    """

    s1: np.ndarray
    s2: np.ndarray
    collision: np.ndarray
    evaluated_fraction: float


def pruned_collision_region(
    space: CoordinationSpace, resolution: int = 1000, block: int = 16
) -> PrunedRegion:
    """The collision region on a ``resolution``² grid, evaluating only near its boundary.

    Args:
        space: The coordination space.
        resolution: Grid points per axis.
        block: Fine cells per coarse block and axis.
    """
    if block < 1 or resolution < 2:
        raise ModelError("block", block, "must be ≥ 1 (and resolution ≥ 2)")
    s = np.linspace(0.0, 1.0, resolution)
    coarse = np.unique(np.append(np.arange(0, resolution, block), resolution - 1))
    p1, p2 = space.points(0, s), space.points(1, s)
    r1, r2 = space.radii
    d0 = space.safety_margin
    l1, l2 = space.lipschitz
    dc = capsule_distance_grid(p1[coarse], r1, p2[coarse], r2).distance
    collision = np.zeros((resolution, resolution), dtype=bool)
    evaluated = np.zeros((resolution, resolution), dtype=bool)
    h = np.diff(s[coarse])
    for a in range(len(coarse) - 1):
        i0, i1 = coarse[a], coarse[a + 1]
        for b in range(len(coarse) - 1):
            j0, j1 = coarse[b], coarse[b + 1]
            corners = dc[a:a + 2, b:b + 2]
            slack = (l1 * h[a] + l2 * h[b]) / 2
            if corners.min() - slack > d0:
                continue
            if corners.max() + slack <= d0:
                collision[i0:i1 + 1, j0:j1 + 1] = True
                continue
            d = capsule_distance_grid(p1[i0:i1 + 1], r1, p2[j0:j1 + 1], r2).distance
            collision[i0:i1 + 1, j0:j1 + 1] = d <= d0
            evaluated[i0:i1 + 1, j0:j1 + 1] = True
    evaluated[np.ix_(coarse, coarse)] = True
    return PrunedRegion(s, s, collision, float(evaluated.mean()))
