r"""The paper's analytic collision region GL1, for straight end-effector motions.

On a straight path piece the end effector P of a robot moves linearly in its run length s;
Lee & Bien *approximate* the elbow Q as moving linearly too, between its exact
inverse-kinematics positions at the piece's ends (eq. 11-12). The intersection indices of
the end links P–Q (:mod:`coordspace.cspace.end_links`),

.. math::

    u = \frac{W \times D_2}{\mathrm{DET}}, \quad v = \frac{W \times D_1}{\mathrm{DET}}, \quad
    \mathrm{DET} = D_1 \times D_2, \quad D_r = Q^r - P^r, \quad W = P^2 - P^1,

are then ratios of polynomials: DET bilinear in (s1, s2), W × D2 linear in s1 and quadratic
in s2, W × D1 the other way round. The GL1 region is {0 ≤ u ≤ 1, 0 ≤ v ≤ 1}, DET ≠ 0 (eq. 13;
DET = 0: parallel end links), bounded by pieces of the explicit curves u = 0, 1 and v = 0, 1
of :mod:`coordspace.cspace.gl1_curves` (eq. 19). All coefficients are in the **global** run
length s ∈ [0, 1] of each whole path, so that curves plot directly on the CS.

Paths of N and M straight pieces split the CS into N×M sub-squares (Fig. 6); ``refinement``
K splits every piece into K sub-pieces with exact elbow points at their ends (the end
effector stays exactly linear): (NK)×(MK) sub-squares, and an error against the exact end
links that falls roughly as 1/K² (:mod:`coordspace.cspace.gl1_compare`).

The region is exact by scanlines: for a fixed s1 every boundary crossing in s2 is a root of
a polynomial of degree ≤ 2 (u = 0, 1 quadratic; v = 0, 1 and DET = 0 linear), found in
closed form; the midpoints between the sorted roots are classified, giving exact s2
intervals, and a cell is in the region if its centre is.

Scope: GL1 covers intersection of the **end links only** (d0 = 0, zero link radius). The
exact distance map of :mod:`coordspace.cspace` covers every link pair, the capsule radii and
any safety margin d0.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from coordspace.cspace.end_links import (
    RegionMask,
    end_link_indices,
    grid_centres,
    inside_unit_indices,
)
from coordspace.cspace.gl1_curves import (
    BoundaryCurve,
    boundary_curves,
    index_polynomials,
    quadratic_roots,
)
from coordspace.exceptions import AnalyticMethodError, ModelError
from coordspace.paths.pieces import Line
from coordspace.scenario import Scenario

__all__ = [
    "AnalyticMethodError",
    "GL1Model",
    "GL1Region",
    "SubSquare",
    "gl1_model",
    "gl1_region",
    "gl1_sampled_region",
]

_CHUNK = 1 << 21  # elements per rasterisation chunk




@dataclass(frozen=True)
class SubSquare:
    """One pair of sub-pieces: robot 1 on ``s1_range``, robot 2 on ``s2_range``.

    Polynomials are coefficient arrays ``c`` of shape (3, 3), c[i, j] multiplying s1^i s2^j
    (global s), as :func:`numpy.polynomial.polynomial.polyval2d` reads them.

    Attributes:
        pieces: Path-piece indices (k, m) of robot 1 and robot 2.
        sub_pieces: Sub-piece indices after refinement.
        s1_range: (lower, upper) of s1.
        s2_range: (lower, upper) of s2.
        numerator_u: W × D2 [m²], shape (3, 3).
        numerator_v: W × D1 [m²], shape (3, 3).
        det: DET = D1 × D2 [m²], shape (3, 3).
    """

    pieces: tuple[int, int]
    sub_pieces: tuple[int, int]
    s1_range: tuple[float, float]
    s2_range: tuple[float, float]
    numerator_u: np.ndarray
    numerator_v: np.ndarray
    det: np.ndarray

    @property
    def curves(self) -> tuple[BoundaryCurve, ...]:
        """The explicit boundary curves u = 0, u = 1, v = 0, v = 1 of this sub-square."""
        return boundary_curves(self.numerator_u, self.numerator_v, self.det, self.s1_range,
                               self.s2_range)

    def indices(self, s1: np.ndarray, s2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of the linear-elbow model from the polynomials, shape of ``s1`` and ``s2``."""
        pv = np.polynomial.polynomial.polyval2d
        det = pv(s1, s2, self.det)
        return pv(s1, s2, self.numerator_u) / det, pv(s1, s2, self.numerator_v) / det


@dataclass(frozen=True)
class GL1Model:
    """GL1's linear-elbow model of one scenario at one refinement.

    Attributes:
        refinement: Sub-pieces K per path piece.
        knots: Per robot, s at the sub-piece ends, shapes (N K + 1,) and (M K + 1,).
        end_effector: Per robot, the end effector P at the knots [m], shape (·, 2).
        elbow: Per robot, the exact inverse-kinematics elbow Q at the knots [m], shape (·, 2).
        polynomials: W × D2, W × D1 and DET of every sub-square, shape (3, NK, MK, 3, 3).
        subsquares: The (NK)(MK) sub-squares, robot 1's sub-piece major.
    """

    refinement: int
    knots: tuple[np.ndarray, np.ndarray]
    end_effector: tuple[np.ndarray, np.ndarray]
    elbow: tuple[np.ndarray, np.ndarray]
    polynomials: np.ndarray
    subsquares: tuple[SubSquare, ...]
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def boundary_curves(self) -> tuple[BoundaryCurve, ...]:
        """Every sub-square's boundary curves (built on first use: the region needs none)."""
        if "curves" not in self._cache:
            self._cache["curves"] = tuple(c for sq in self.subsquares for c in sq.curves)
        return self._cache["curves"]

    def points(self, robot: int, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End effector P and model elbow Q (linear between knots) [m], shape s.shape + (2,)."""
        s = np.asarray(s, dtype=float)
        knots = self.knots[robot]
        p, q = self.end_effector[robot], self.elbow[robot]
        interp = [np.stack([np.interp(s, knots, x[:, c]) for c in (0, 1)], axis=-1) for x in (p, q)]
        return interp[0], interp[1]

    def indices(self, s1: np.ndarray, s2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Numerators W × D2, W × D1 and DET [m²] at broadcast (s1, s2), from the points.

        u = first / DET and v = second / DET; see :func:`end_link_indices`.
        """
        p1, q1 = self.points(0, s1)
        p2, q2 = self.points(1, s2)
        return end_link_indices(p1, q1, p2, q2)

    def _scanline(self, s1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sorted breakpoints (n, MK, 12) and inside flags (n, MK, 11) of rows ``s1`` (n,)."""
        k = _piece_of(self.knots[0], s1)
        powers = np.stack((np.ones_like(s1), s1, s1 * s1), axis=-1)
        nu, nv, det = np.einsum("pnmab,na->pnmb", self.polynomials[:, k], powers)
        roots = np.concatenate([quadratic_roots(c) for c in (nu, nu - det, nv, nv - det, det)],
                               axis=-1)
        lo, hi = self.knots[1][:-1, None], self.knots[1][1:, None]
        roots = np.where(np.isfinite(roots), np.clip(roots, lo, hi), hi)
        ends = np.broadcast_to(np.stack((lo, hi), axis=-1)[:, 0], (*roots.shape[:-1], 2))
        breaks = np.sort(np.concatenate((ends, roots), axis=-1), axis=-1)
        mid = 0.5 * (breaks[..., 1:] + breaks[..., :-1])

        def at(c):
            return c[..., :1] + mid * (c[..., 1:2] + mid * c[..., 2:3])

        return breaks, inside_unit_indices(at(nu), at(nv), at(det))

    def intervals(self, s1: float) -> np.ndarray:
        """Exact s2 intervals of the region on the scanline ``s1``, merged, shape (I, 2)."""
        breaks, inside = self._scanline(np.array([float(s1)]))
        lo, hi, flag = breaks[0, :, :-1].ravel(), breaks[0, :, 1:].ravel(), inside[0].ravel()
        keep = flag & (hi > lo)
        out: list[list[float]] = []
        for a, b in zip(lo[keep], hi[keep], strict=True):
            if out and a <= out[-1][1]:
                out[-1][1] = max(out[-1][1], b)
            else:
                out.append([a, b])
        return np.array(out, dtype=float).reshape(-1, 2)

    def rasterise(self, s1: np.ndarray, s2: np.ndarray) -> tuple[np.ndarray, float]:
        """Cells whose centre lies in the region, shape (R1, R2), and the scanline area.

        The scanline area is exact along s2 and the midpoint rule along s1 (cells of equal
        width assumed).
        """
        m = _piece_of(self.knots[1], s2)
        mask = np.empty((len(s1), len(s2)), dtype=bool)
        measure = np.empty(len(s1))
        rows = max(1, _CHUNK // (12 * len(s2)))
        for start in range(0, len(s1), rows):
            sl = slice(start, start + rows)
            breaks, inside = self._scanline(s1[sl])
            measure[sl] = (np.diff(breaks, axis=-1) * inside).sum(axis=(1, 2))
            col_breaks, col_inside = breaks[:, m, :], inside[:, m, :]
            idx = (col_breaks <= s2[None, :, None]).sum(axis=-1) - 1
            idx = np.clip(idx, 0, inside.shape[-1] - 1)
            mask[sl] = np.take_along_axis(col_inside, idx[..., None], axis=-1)[..., 0]
        return mask, float(measure.mean())


@dataclass(frozen=True)
class GL1Region(RegionMask):
    """The analytic GL1 region on a grid, with its model and boundary curves.

    Attributes:
        model: The linear-elbow model it was computed from.
        scanline_area: Area from the exact s2 intervals of each row (fraction of the CS).
    """

    model: GL1Model
    scanline_area: float

    @property
    def refinement(self) -> int:
        """Sub-pieces K per path piece."""
        return self.model.refinement

    @property
    def boundary_curves(self) -> tuple[BoundaryCurve, ...]:
        """Every sub-square's explicit boundary curves (eq. 19)."""
        return self.model.boundary_curves


def gl1_model(scenario: Scenario, refinement: int = 1) -> GL1Model:
    """Build GL1's linear-elbow model: knots, exact elbows at the knots, polynomials.

    Raises:
        AnalyticMethodError: An arm has not 2 links, or a path has a non-straight piece.
        ModelError: ``refinement`` is not an integer ≥ 1.
    """
    if not isinstance(refinement, (int, np.integer)) or isinstance(refinement, bool) \
            or refinement < 1:
        raise ModelError("refinement", refinement, "must be an integer ≥ 1")
    k_ref = int(refinement)
    knots, ends, elbows = [], [], []
    for task in scenario.robots:
        _check_task(task)
        breaks = task.path.breakpoints
        s = np.concatenate([np.linspace(a, b, k_ref + 1)[:-1]
                            for a, b in itertools.pairwise(breaks)] + [[1.0]])
        p = task.path.position(s)
        q = task.joint_path.points(s)[:, 1]
        for x in (s, p, q):
            x.setflags(write=False)
        knots.append(s)
        ends.append(p)
        elbows.append(q)
    polys = index_polynomials(knots, ends, elbows)
    polys.setflags(write=False)
    squares = []
    for i in range(polys.shape[1]):
        for j in range(polys.shape[2]):
            r1 = (float(knots[0][i]), float(knots[0][i + 1]))
            r2 = (float(knots[1][j]), float(knots[1][j + 1]))
            nu, nv, det = polys[:, i, j]
            squares.append(SubSquare(
                pieces=(i // k_ref, j // k_ref), sub_pieces=(i, j), s1_range=r1, s2_range=r2,
                numerator_u=nu, numerator_v=nv, det=det))
    return GL1Model(k_ref, tuple(knots), tuple(ends), tuple(elbows), polys, tuple(squares))


def gl1_region(scenario: Scenario, resolution: int | tuple[int, int] = 400,
               refinement: int = 1) -> GL1Region:
    """The analytic GL1 region, exact per scanline, rasterised onto cell centres.

    Args:
        scenario: Two 2-link arms on paths of straight pieces.
        resolution: R1 (or (R1, R2)) cells along s1 (and s2).
        refinement: Sub-pieces K per path piece; 1 is the paper's method.

    Returns:
        A :class:`GL1Region`; ``mask[i, j]`` is cell centre (s1[i], s2[j]).

    Raises:
        AnalyticMethodError: An arm has not 2 links, or a path has a non-straight piece.
    """
    s1, s2 = grid_centres(resolution)
    start = time.perf_counter()
    model = gl1_model(scenario, refinement)
    mask, area = model.rasterise(s1, s2)
    elapsed = time.perf_counter() - start
    return GL1Region(s1, s2, mask, elapsed, f"analytic GL1, K={model.refinement}",
                     model, area)


def gl1_sampled_region(scenario: Scenario, resolution: int | tuple[int, int] = 400,
                       refinement: int = 1) -> RegionMask:
    """The same linear-elbow model, with u and v evaluated at every cell centre ("graphical").

    Raises:
        AnalyticMethodError: An arm has not 2 links, or a path has a non-straight piece.
    """
    s1, s2 = grid_centres(resolution)
    start = time.perf_counter()
    model = gl1_model(scenario, refinement)
    mask = inside_unit_indices(*model.indices(s1[:, None], s2[None, :]))
    elapsed = time.perf_counter() - start
    return RegionMask(s1, s2, mask, elapsed, f"sampled linear-elbow GL1, K={model.refinement}")


def _check_task(task) -> None:
    if task.arm.n_joints != 2:
        raise AnalyticMethodError(task.name, "links", task.arm.n_joints,
                                  "GL1 needs 2-link arms (end link = second link)")
    for k, piece in enumerate(task.path.pieces):
        if not isinstance(piece, Line):
            raise AnalyticMethodError(
                task.name, f"path.pieces[{k}]", type(piece).__name__,
                "GL1 needs straight-line pieces (the end effector must move linearly in s); "
                "use the exact distance map for arcs")


def _piece_of(knots: np.ndarray, s: np.ndarray) -> np.ndarray:
    return np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(knots) - 2)
