r"""Certification between samples: cells of the map and coordination curves.

With the Lipschitz bound of :mod:`coordspace.cspace.space`, every point of a cell of size
h1 × h2 lies within (h1/2, h2/2) of one of its corners, so

.. math:: d \ge \min_{\text{corners}} d - (L_1 h_1 + L_2 h_2)/2

on the whole cell. A cell is **free** when that bound exceeds d0, **colliding** when one of
its samples is in collision (d ≤ d0), and **uncertain** otherwise; uncertain cells are split
in four (a quadtree) until they are decided or smaller than the tolerance.

"Colliding" says that a cell *contains* a collision, not that it lies in the collision region
everywhere: a curve may still cross it. The same bound from above,

.. math:: d \le \max_{\text{corners}} d + (L_1 h_1 + L_2 h_2)/2,

certifies the cells that lie in the collision region everywhere (``upper_bound ≤ d0``), which
no collision-free curve can touch: what proves that no curve exists.
On a monotone curve between two samples, :math:`d \ge (d_k + d_{k+1} - L_1 Δs_1 - L_2 Δs_2)/2`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from coordspace.cspace.space import CoordinationSpace, DistanceMap
from coordspace.curves import Curve, as_curve
from coordspace.exceptions import ModelError

__all__ = [
    "COLLIDING",
    "FREE",
    "UNCERTAIN",
    "CellCertificate",
    "CurveClearance",
    "certify_cells",
    "clearance_along",
    "decided_clearance",
]

FREE, COLLIDING, UNCERTAIN = 0, 1, 2

#: Decrease of s between samples still taken as rounding in a monotone curve.
MONOTONE_SLACK = 1e-12


@dataclass(frozen=True)
class CellCertificate:
    """Status of each cell of a distance map's grid.

    Attributes:
        status: FREE, COLLIDING or UNCERTAIN per cell, shape (R1 − 1, R2 − 1); cell (i, j)
            spans [s1[i], s1[i+1]] × [s2[j], s2[j+1]].
        lower_bound: Certified lower bound of d over each cell [m], shape (R1 − 1, R2 − 1)
            (after refinement; for colliding cells, the smallest sample).
        evaluations: Distance evaluations spent on refinement.
        tolerance: Smallest refined cell size in s.
        upper_bound: Certified upper bound of d over each cell [m], shape (R1 − 1, R2 − 1)
            (largest corner plus the Lipschitz slack); None when not computed.
    """

    status: np.ndarray
    lower_bound: np.ndarray
    evaluations: int
    tolerance: float
    upper_bound: np.ndarray | None = None

    def solid(self, safety_margin: float) -> np.ndarray | None:
        """Cells certified to lie in the collision region d ≤ d0 everywhere, or None.

        Args:
            safety_margin: d0 [m].
        """
        return None if self.upper_bound is None else self.upper_bound <= safety_margin

    def count(self, status: int) -> int:
        """Number of cells with ``status``."""
        return int(np.count_nonzero(self.status == status))


def _corner_min(d: np.ndarray) -> np.ndarray:
    out = np.minimum(d[:-1, :-1], d[1:, :-1])
    np.minimum(out, d[:-1, 1:], out=out)
    return np.minimum(out, d[1:, 1:], out=out)


def _corner_max(d: np.ndarray) -> np.ndarray:
    out = np.maximum(d[:-1, :-1], d[1:, :-1])
    np.maximum(out, d[:-1, 1:], out=out)
    return np.maximum(out, d[1:, 1:], out=out)


def _corner_certificate(dmap: DistanceMap):
    """Each cell certified from its corner samples alone.

    Returns:
        status, lower bound [m], upper bound [m] and the smallest corner sample [m] of every
        cell, each of shape (R1 − 1, R2 − 1).
    """
    d0 = dmap.safety_margin
    l1, l2 = dmap.lipschitz
    h1, h2 = np.diff(dmap.s1), np.diff(dmap.s2)
    # slack (L1 h1 + L2 h2)/2 added by rows and columns: no array of R × R for it
    slack1, slack2 = (l1 * h1 / 2)[:, None], (l2 * h2 / 2)[None, :]
    corner_min = _corner_min(dmap.distance)
    upper = _corner_max(dmap.distance)
    upper += slack1
    upper += slack2
    lower = corner_min - slack1
    lower -= slack2
    status = np.full(corner_min.shape, UNCERTAIN, dtype=np.int8)
    status[lower > d0] = FREE
    colliding = corner_min <= d0
    status[colliding] = COLLIDING
    lower[colliding] = corner_min[colliding]
    return status, lower, upper, corner_min


class _Cells(NamedTuple):
    """Cells of the quadtree still to decide, K of them, each field of shape (K,)."""

    #: Index of the map cell each lies in (into the uncertain cells).
    owner: np.ndarray
    #: Lower-left corner in s1.
    x0: np.ndarray
    #: Lower-left corner in s2.
    y0: np.ndarray
    #: Width in s1.
    wx: np.ndarray
    #: Height in s2.
    wy: np.ndarray
    #: Smallest sampled d at its corners [m].
    cmin: np.ndarray

    def where(self, mask: np.ndarray) -> _Cells:
        """The cells where ``mask`` holds."""
        return _Cells(self.owner[mask], self.x0[mask], self.y0[mask], self.wx[mask],
                      self.wy[mask], self.cmin[mask])


def _split_level(space: CoordinationSpace, cells: _Cells, lipschitz, d0: float,
                 leaf_lower: np.ndarray, decided_colliding: np.ndarray) -> tuple[_Cells, int]:
    """Split every cell in four and decide the children.

    Colliding and free children update ``decided_colliding`` and ``leaf_lower`` (per owner,
    in place).

    Returns:
        The undecided children of owners not known to collide, and the distance
        evaluations spent.
    """
    l1, l2 = lipschitz
    owner, x0, y0, wx, wy = cells.owner, cells.x0, cells.y0, cells.wx, cells.wy
    hx, hy = wx / 2, wy / 2
    # children: 4 per cell; sample their 9-point lattice once per parent
    ox = np.array([0, 1, 0, 1]) * 1.0
    oy = np.array([0, 0, 1, 1]) * 1.0
    cx = (x0[:, None] + ox * hx[:, None]).ravel()
    cy = (y0[:, None] + oy * hy[:, None]).ravel()
    chx, chy = np.repeat(hx, 4), np.repeat(hy, 4)
    own = np.repeat(owner, 4)
    lat = np.arange(3) / 2.0
    px = (x0[:, None, None] + lat[None, :, None] * wx[:, None, None]) + 0 * lat[None, None, :]
    py = (y0[:, None, None] + 0 * lat[None, :, None]) + lat[None, None, :] * wy[:, None, None]
    vals = space.distance(np.clip(px.ravel(), 0, 1), np.clip(py.ravel(), 0, 1)).distance
    evaluations = vals.size
    vals = vals.reshape(-1, 3, 3)
    child_min = np.stack([
        np.minimum.reduce([vals[:, a, b], vals[:, a + 1, b], vals[:, a, b + 1],
                           vals[:, a + 1, b + 1]])
        for a, b in ((0, 0), (1, 0), (0, 1), (1, 1))
    ], axis=1).ravel()
    child_lower = child_min - (l1 * chx + l2 * chy) / 2
    coll = child_min <= d0
    np.logical_or.at(decided_colliding, own[coll], True)
    np.minimum.at(leaf_lower, own[coll], child_min[coll])
    free = child_lower > d0
    np.minimum.at(leaf_lower, own[free], child_lower[free])
    keep = ~(coll | free)
    children = _Cells(own[keep], cx[keep], cy[keep], chx[keep], chy[keep], child_min[keep])
    # children of parents already known to collide need no further work
    return children.where(~decided_colliding[children.owner]), evaluations


def _refine(space: CoordinationSpace, dmap: DistanceMap, idx: np.ndarray, cmin: np.ndarray,
            tolerance: float, max_evaluations: int):
    """The quadtree over the uncertain cells ``idx`` (K × 2), level by level, vectorised.

    Returns:
        Per uncertain cell, shape (K,): whether a child collides, the smallest bound of its
        decided and unresolved children [m] (inf where none), whether children remain
        undecided; and the distance evaluations spent.
    """
    l1, l2 = dmap.lipschitz
    h1, h2 = np.diff(dmap.s1), np.diff(dmap.s2)
    cells = _Cells(np.arange(len(idx)), dmap.s1[idx[:, 0]], dmap.s2[idx[:, 1]],
                   h1[idx[:, 0]], h2[idx[:, 1]], cmin)
    leaf_lower = np.full(len(idx), np.inf)
    decided_colliding = np.zeros(len(idx), bool)
    evaluations = 0
    while len(cells.owner) and evaluations < max_evaluations:
        split = (cells.wx > tolerance) | (cells.wy > tolerance)
        if not split.any():
            break
        cells, spent = _split_level(space, cells.where(split), (l1, l2), dmap.safety_margin,
                                    leaf_lower, decided_colliding)
        evaluations += spent
    unresolved = np.zeros(len(idx), bool)
    unresolved[cells.owner] = True
    if len(cells.owner):
        np.minimum.at(leaf_lower, cells.owner, cells.cmin - (l1 * cells.wx + l2 * cells.wy) / 2)
    return decided_colliding, leaf_lower, unresolved, evaluations


def certify_cells(
    space: CoordinationSpace,
    dmap: DistanceMap,
    tolerance: float = 1e-3,
    max_evaluations: int = 4_000_000,
) -> CellCertificate:
    """Certify every cell of ``dmap`` free, colliding or uncertain, refining adaptively.

    Args:
        space: The coordination space that computed ``dmap``.
        dmap: The distance map.
        tolerance: Cells are not split below this size in s.
        max_evaluations: Budget of distance evaluations for refinement.
    """
    if not tolerance > 0:
        raise ModelError("tolerance", tolerance, "must be > 0")
    status, lower, upper, corner_min = _corner_certificate(dmap)
    idx = np.argwhere(status == UNCERTAIN)
    cmin = corner_min[idx[:, 0], idx[:, 1]]
    del corner_min
    decided_colliding, leaf_lower, unresolved, evaluations = _refine(
        space, dmap, idx, cmin, tolerance, max_evaluations)
    sub = np.where(decided_colliding, COLLIDING, np.where(unresolved, UNCERTAIN, FREE))
    status[idx[:, 0], idx[:, 1]] = sub
    lower[idx[:, 0], idx[:, 1]] = np.where(np.isfinite(leaf_lower), leaf_lower,
                                           lower[idx[:, 0], idx[:, 1]])
    return CellCertificate(status, lower, evaluations, float(tolerance), upper)


@dataclass(frozen=True)
class CurveClearance:
    """Certified clearance along a coordination curve.

    Attributes:
        lower_bound: Guaranteed lower bound of d over the whole curve [m].
        sampled_minimum: Smallest d at the samples [m] (an upper bound of the true minimum).
        sigma: Curve parameter where the sampled minimum occurs.
        s1: s1 there.
        s2: s2 there.
        link1: Link of robot 1 closest there (0-based).
        link2: Link of robot 2 closest there (0-based).
        evaluations: Distance evaluations used.
    """

    lower_bound: float
    sampled_minimum: float
    sigma: float
    s1: float
    s2: float
    link1: int
    link2: int
    evaluations: int

    def is_clear(self, margin: float) -> bool:
        """Whether the whole curve is certified to keep more than ``margin`` [m]."""
        return self.lower_bound > margin


def clearance_along(
    space: CoordinationSpace,
    curve: Curve | object,
    tolerance: float = 1e-5,
    samples: int = 257,
    max_evaluations: int = 2_000_000,
    margin: float | None = None,
) -> CurveClearance:
    """A guaranteed lower bound of the clearance along a monotone coordination curve.

    Between two samples a and b the curve stays in the box they span (it is monotone), so
    its distance is at least (d_a + d_b − L1 |Δs1| − L2 |Δs2|) / 2 with the space's
    Lipschitz constants; intervals whose bound is low are halved until it is within
    ``tolerance`` of the sampled minimum. Given a ``margin``, only the intervals that do not
    yet clear it are refined, and the refinement stops at the first sample at or below it:
    the answer then decides ``is_clear(margin)`` (bound above the margin) or proves a
    collision (``sampled_minimum`` at or below it), unless both are within ``tolerance``.

    Args:
        space: The coordination space.
        curve: The curve, both coordinates non-decreasing in σ: a
            :class:`~coordspace.curves.Curve`, or what :func:`~coordspace.curves.as_curve`
            accepts (an expression of s1, (K, 2) points, a function σ ↦ (s1(σ), s2(σ)) on
            σ arrays in [0, 1]).
        tolerance: Refine until the bound is within this of the sampled minimum [m].
        samples: Initial number of samples.
        max_evaluations: Budget of distance evaluations.
        margin: Decide against this clearance [m] (see above); None: bound the minimum.

    Raises:
        ModelError: The sampled curve decreases or leaves the unit square.
    """
    sigma = np.linspace(0.0, 1.0, samples)
    curve = as_curve(curve)

    def evaluate(sig):
        smp = curve.evaluate(sig)
        s1, s2 = (np.asarray(v, dtype=float) * np.ones_like(sig) for v in (smp.s1, smp.s2))
        if np.any((s1 < 0) | (s1 > 1) | (s2 < 0) | (s2 > 1)):
            raise ModelError("curve", "leaves the unit square", "must stay in [0, 1]²")
        return s1, s2, space.distance(s1, s2)

    s1, s2, res = evaluate(sigma)
    d, k1, k2 = res.distance, res.link1, res.link2
    l1, l2 = space.lipschitz
    evaluations = len(sigma)
    while True:
        ds1, ds2 = np.diff(s1), np.diff(s2)
        if np.any(ds1 < -MONOTONE_SLACK) or np.any(ds2 < -MONOTONE_SLACK):
            raise ModelError("curve", "decreasing", "must be non-decreasing in both s1 and s2")
        bound = (d[:-1] + d[1:] - l1 * np.abs(ds1) - l2 * np.abs(ds2)) / 2
        target = d.min() - tolerance
        low = bound < target
        if margin is not None:
            if d.min() <= margin:  # a sample proves the collision
                break
            low &= bound <= margin
        refine = np.flatnonzero(low)
        if not len(refine) or evaluations >= max_evaluations:
            break
        mid = (sigma[refine] + sigma[refine + 1]) / 2
        m1, m2, mres = evaluate(mid)
        evaluations += len(mid)
        order = np.argsort(np.concatenate((sigma, mid)), kind="stable")
        sigma = np.concatenate((sigma, mid))[order]
        s1, s2 = np.concatenate((s1, m1))[order], np.concatenate((s2, m2))[order]
        d = np.concatenate((d, mres.distance))[order]
        k1 = np.concatenate((k1, mres.link1))[order]
        k2 = np.concatenate((k2, mres.link2))[order]
    i = int(np.argmin(d))
    return CurveClearance(float(min(bound.min(), d.min())), float(d[i]), float(sigma[i]),
                          float(s1[i]), float(s2[i]), int(k1[i]), int(k2[i]), evaluations)


def decided_clearance(space: CoordinationSpace, curve: Curve | object,
                      margin: float | None = None) -> CurveClearance:
    """:func:`clearance_along` that also decides against the margin where it can.

    The bound of the default tolerance (1e-5 m) first; where it does not clear ``margin``
    (the space's safety margin by default) but every sample does, the curve is refined
    again until the certificate decides (tolerance 1e-12 m): a curve that keeps the margin
    by a few µm is then certified instead of reported as undecided.
    """
    d0 = space.safety_margin if margin is None else float(margin)
    cl = clearance_along(space, curve)
    if cl.lower_bound > d0 or cl.sampled_minimum <= d0:
        return cl
    return clearance_along(space, curve, tolerance=1e-12, margin=d0)
