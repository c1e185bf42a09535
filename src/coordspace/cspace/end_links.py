"""End links on a grid: segment-intersection indices, region masks, the exact reference.

For segments P1–Q1 and P2–Q2 with D1 = Q1 − P1, D2 = Q2 − P2, W = P2 − P1 and
a × b = a_x b_y − a_y b_x, Cramer's rule for P1 + u D1 = P2 + v D2 gives DET = D1 × D2,
u = (W × D2) / DET and v = (W × D1) / DET; the segments intersect where both lie in [0, 1]
(Lee & Bien eq. 8-10, whose printed eq. 8-a is garbled).

:func:`end_link_intersection_region` samples the *exact* model: the exact inverse-kinematics
elbow at every cell centre, the end links as zero-radius segments. It is the reference that
GL1 (:mod:`coordspace.cspace.gl1`) approximates. It concerns end-link intersection only
(d0 = 0, zero radius); the exact distance map covers every link pair, radii and margins.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError, RegionGridError
from coordspace.geometry.intersection import intersection_numerators
from coordspace.robots.arm import check_link_count
from coordspace.scenario import Scenario

__all__ = [
    "RegionGridError",
    "RegionMask",
    "end_link_indices",
    "end_link_intersection_region",
    "grid_centres",
    "inside_unit_indices",
]




@dataclass(frozen=True)
class RegionMask:
    """A collision region rasterised on cell centres of the unit square.

    Attributes:
        s1: Cell centres along robot 1's path, shape (R1,).
        s2: Cell centres along robot 2's path, shape (R2,).
        mask: True where cell centre (s1[i], s2[j]) lies in the region, shape (R1, R2).
        elapsed: Wall time taken [s].
        method: What computed it, e.g. ``"analytic GL1, K=1"``.
    """

    s1: np.ndarray
    s2: np.ndarray
    mask: np.ndarray
    elapsed: float
    method: str

    @property
    def area(self) -> float:
        """Area of the region as a fraction of the unit square (cells in it / all cells)."""
        return float(self.mask.mean())

    def symmetric_difference(self, other: RegionMask) -> float:
        """Fraction of the unit square's cells in exactly one of the two regions.

        Raises:
            RegionGridError: The grids differ.
        """
        if self.mask.shape != other.mask.shape or not (
                np.array_equal(self.s1, other.s1) and np.array_equal(self.s2, other.s2)):
            raise RegionGridError(self.mask.shape, other.mask.shape)
        return float((self.mask != other.mask).mean())


def end_link_indices(p1, q1, p2, q2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """W × D2, W × D1 and DET [m²] of end links P1–Q1, P2–Q2 [m], shapes (..., 2), broadcast.

    The segments intersect where 0 ≤ u = first/DET ≤ 1 and 0 ≤ v = second/DET ≤ 1.
    """
    return intersection_numerators(p1, q1, p2, q2)


def grid_centres(resolution: int | tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres of an R1×R2 grid of the unit square, shapes (R1,) and (R2,)."""
    res = (resolution, resolution) if np.ndim(resolution) == 0 else tuple(resolution)
    ok = len(res) == 2 and all(isinstance(r, (int, np.integer)) and r >= 1 for r in res)
    if not ok:
        raise ModelError("resolution", resolution, "must be an integer ≥ 1 or a pair (R1, R2)")
    return tuple((np.arange(r) + 0.5) / r for r in res)  # type: ignore[return-value]


def end_link_intersection_region(scenario: Scenario,
                                 resolution: int | tuple[int, int] = 400) -> RegionMask:
    """Cells where the exact end links (exact elbow per cell, zero radius) intersect.

    Works for any paths the arms can follow (arcs too).

    Raises:
        ModelError: An arm has not 2 links.
    """
    s1, s2 = grid_centres(resolution)
    start = time.perf_counter()
    links = []
    for task, s in zip(scenario.robots, (s1, s2), strict=True):
        check_link_count(task.arm, 2, "the end-link intersection region")
        pts = task.joint_path.points(s)
        links.append((pts[:, 2], pts[:, 1]))
    (p1, q1), (p2, q2) = links
    mask = inside_unit_indices(*end_link_indices(p1[:, None], q1[:, None], p2[None, :],
                                                 q2[None, :]))
    return RegionMask(s1, s2, mask, time.perf_counter() - start, "exact end-link intersection")


def inside_unit_indices(num_u: np.ndarray, num_v: np.ndarray, det: np.ndarray) -> np.ndarray:
    """Where 0 ≤ u = num_u/det ≤ 1 and 0 ≤ v = num_v/det ≤ 1 (det ≠ 0), without dividing."""
    sign = np.sign(det)
    a, b, d = num_u * sign, num_v * sign, np.abs(det)
    return (d > 0) & (a >= 0) & (a <= d) & (b >= 0) & (b <= d)
