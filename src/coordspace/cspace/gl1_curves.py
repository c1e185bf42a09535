r"""GL1's polynomials and explicit boundary curves (the paper's eq. 19), per sub-square.

With P and Q linear in s on each sub-piece, the index numerators W × D2, W × D1 and DET are
polynomials in (s1, s2) (:func:`index_polynomials`).

On one sub-square, u = c (c = 0 or 1) reads W × D2 − c DET = 0, a polynomial linear in s1:
α(s2) s1 + β(s2) = 0 with α of degree ≤ 1 and β of degree ≤ 2 in s2. Dividing β by α,

.. math::

    s_1 = -\frac{\beta(s_2)}{\alpha(s_2)} = A s_2 + B + \frac{E}{C s_2 + D},

and likewise v = c gives s2 = A s1 + B + E/(C s1 + D). (The paper's eq. 15-18 mix up s1 and
s2; this is the derivation.) Degenerate cases:

* C = 0 (α constant): no asymptote; the curve is the polynomial F x² + A x + B (E = 0).
  F is 0 whenever C ≠ 0.
* α ≡ 0: the index does not depend on the solved variable, and the curve is one or two lines
  of constant free variable, returned as curves solved for the *other* variable (A = C = E = 0).
* E = 0 with C ≠ 0 (β divisible by α): the zero set is the line s = A x + B *and* the line
  x = −D/C; the second is returned as a constant curve too.
* α ≡ β ≡ 0: the index is identically c on the sub-square; no curve.

All coefficients are in global s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from coordspace.exceptions import ModelError

__all__ = ["BoundaryCurve", "boundary_curves", "index_polynomials", "quadratic_roots"]

Kind = Literal["u=0", "u=1", "v=0", "v=1"]
Variable = Literal["s1", "s2"]

#: Coefficients below this fraction of a polynomial's largest one are rounding noise.
_RELATIVE_ZERO = 1e-13


@dataclass(frozen=True)
class BoundaryCurve:
    """One explicit GL1 boundary curve on one sub-square, in global s.

    The curve is ``value = −(n0 + n1 x + n2 x²) / (d0 + d1 x)`` with x the free variable,
    i.e. ``value = F x² + A x + B + E / (C x + D)`` (eq. 19; F = 0 unless C = 0).
    :meth:`evaluate` uses the ratio, which stays accurate when C is small.

    Attributes:
        kind: Which index equation: ``"u=0"``, ``"u=1"``, ``"v=0"`` or ``"v=1"``.
        solved_for: The variable the curve gives, ``"s1"`` or ``"s2"``.
        numerator: (n0, n1, n2).
        denominator: (d0, d1), not both zero.
        s1_range: The sub-square's (lower, upper) s1.
        s2_range: The sub-square's (lower, upper) s2.
    """

    kind: Kind
    solved_for: Variable
    numerator: tuple[float, float, float]
    denominator: tuple[float, float]
    s1_range: tuple[float, float]
    s2_range: tuple[float, float]

    @classmethod
    def from_coefficients(cls, kind: Kind, solved_for: Variable, A: float, B: float, C: float,
                          D: float, E: float, s1_range: tuple[float, float] = (0.0, 1.0),
                          s2_range: tuple[float, float] = (0.0, 1.0),
                          F: float = 0.0) -> BoundaryCurve:
        """The curve value = F x² + A x + B + E / (C x + D); F must be 0 when C ≠ 0."""
        if C == 0 and D == 0:
            raise ModelError("C, D", (C, D), "must not both be 0")
        if C != 0 and F != 0:
            raise ModelError("F", F, f"must be 0 when C ≠ 0 (C = {C!r})")
        num = (-(B * D + E), -(A * D + B * C), -(A * C + F * D))
        return cls(kind, solved_for, num, (D, C), s1_range, s2_range)

    # ------------------------------------------------------------ eq. 19 form
    @property
    def C(self) -> float:
        """Slope of the denominator."""
        return float(self.denominator[1])

    @property
    def D(self) -> float:
        """Constant of the denominator."""
        return float(self.denominator[0])

    def _division(self) -> tuple[float, float, float, float]:
        n0, n1, n2 = self.numerator
        c, d = self.C, self.D
        if c == 0:
            return -n1 / d, -n0 / d, 0.0, -n2 / d
        p = n2 / c
        q = (n1 - p * d) / c
        return -p, -q, -(n0 - q * d), 0.0

    @property
    def A(self) -> float:
        """Slope of the oblique asymptote."""
        return self._division()[0]

    @property
    def B(self) -> float:
        """Intercept of the oblique asymptote."""
        return self._division()[1]

    @property
    def E(self) -> float:
        """Numerator of the hyperbolic term (0 when C = 0)."""
        return self._division()[2]

    @property
    def F(self) -> float:
        """Quadratic coefficient, non-zero only when C = 0."""
        return self._division()[3]

    @property
    def asymptote(self) -> float | None:
        """The free variable's value −D/C at the vertical asymptote; None when there is none."""
        if self.C == 0 or self.E == 0:
            return None
        return -self.D / self.C

    # ------------------------------------------------------------ evaluation
    @property
    def free_variable(self) -> Variable:
        """The variable x the curve is a function of."""
        return "s2" if self.solved_for == "s1" else "s1"

    @property
    def free_range(self) -> tuple[float, float]:
        """The sub-square's range of the free variable."""
        return self.s2_range if self.solved_for == "s1" else self.s1_range

    @property
    def solved_range(self) -> tuple[float, float]:
        """The sub-square's range of the solved variable."""
        return self.s1_range if self.solved_for == "s1" else self.s2_range

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """The solved variable at free-variable values ``x``, shape of ``x`` (±inf at -D/C)."""
        x = np.asarray(x, dtype=float)
        n0, n1, n2 = self.numerator
        with np.errstate(divide="ignore", invalid="ignore"):
            return -(n0 + x * (n1 + x * n2)) / (self.D + self.C * x)

    def points(self, n: int = 128) -> np.ndarray:
        """Points (s1, s2) of the curve inside its sub-square, shape (n', 2).

        Rows of NaN separate branches and mark where the curve leaves the sub-square.
        """
        lo, hi = self.free_range
        x = np.linspace(lo, hi, n)
        asym = self.asymptote
        if asym is not None and lo < asym < hi:
            x = np.sort(np.append(x, asym))
        y = self.evaluate(x)
        slo, shi = self.solved_range
        slack = 1e-12 * max(1.0, abs(shi - slo))
        y[~((y >= slo - slack) & (y <= shi + slack))] = np.nan
        if asym is not None:
            y[x == asym] = np.nan
        pts = np.stack((y, x), axis=1) if self.solved_for == "s1" else np.stack((x, y), axis=1)
        pts[np.isnan(y)] = np.nan
        return pts


def boundary_curves(numerator_u: np.ndarray, numerator_v: np.ndarray, det: np.ndarray,
                    s1_range: tuple[float, float],
                    s2_range: tuple[float, float]) -> tuple[BoundaryCurve, ...]:
    """The curves u = 0, u = 1, v = 0, v = 1 of one sub-square.

    Args:
        numerator_u: W × D2 as coefficients c[i, j] of s1^i s2^j [m²], shape (3, 3).
        numerator_v: W × D1, shape (3, 3).
        det: D1 × D2, shape (3, 3).
        s1_range: The sub-square's s1 range.
        s2_range: The sub-square's s2 range.
    """
    nu, nv, det = (np.asarray(x, dtype=float) for x in (numerator_u, numerator_v, det))
    out: list[BoundaryCurve] = []
    for kind, poly, solved in (("u=0", nu, "s1"), ("u=1", nu - det, "s1"),
                               ("v=0", nv, "s2"), ("v=1", nv - det, "s2")):
        out += _curves_of(kind, poly.tolist(), solved, s1_range, s2_range)
    return tuple(out)


def index_polynomials(knots, end_effector, elbow) -> np.ndarray:
    """W × D2, W × D1 and DET of every sub-square, for P and Q linear between knots.

    Args:
        knots: Per robot, s at the sub-piece ends, shapes (n1 + 1,) and (n2 + 1,).
        end_effector: Per robot, P at the knots [m], shapes (n1 + 1, 2) and (n2 + 1, 2).
        elbow: Per robot, Q at the knots [m], same shapes.

    Returns:
        Coefficients c[i, j] of s1^i s2^j (global s) [m²], shape (3, n1, n2, 3, 3).
    """
    p1, q1 = (_linear(knots[0], x, 0)[:, None] for x in (end_effector[0], elbow[0]))
    p2, q2 = (_linear(knots[1], x, 1)[None, :] for x in (end_effector[1], elbow[1]))
    d1, d2, w = q1 - p1, q2 - p2, p2 - p1
    return np.stack((_cross(w, d2), _cross(w, d1), _cross(d1, d2)))


def _curves_of(kind, f: list[list[float]], solved, s1_range, s2_range) -> list[BoundaryCurve]:
    """The curves of one polynomial f (nested lists, c[i][j] of s1^i s2^j) = 0."""
    scale = max(abs(x) for row in f for x in row)
    if scale == 0:
        return []
    tol = _RELATIVE_ZERO * scale
    f = [[x if abs(x) > tol else 0.0 for x in row] for row in f]
    if solved == "s1":  # f = α(s2) s1 + β(s2)
        alpha, beta, free_range, other = f[1][:2], f[0], s2_range, "s2"
    else:  # f = α(s1) s2 + β(s1)
        alpha, beta, free_range, other = [f[0][1], f[1][1]], [row[0] for row in f], s1_range, "s1"

    def line(x0: float) -> BoundaryCurve:  # the line "free variable = x0"
        return BoundaryCurve(kind, other, (-float(x0), 0.0, 0.0), (1.0, 0.0), s1_range, s2_range)

    lo, hi = free_range
    if not any(alpha):
        if not any(beta):
            return []
        roots = quadratic_roots(np.array(beta))
        return [line(x) for x in np.unique(roots[np.isfinite(roots)]) if lo <= x <= hi]
    curves = [BoundaryCurve(kind, solved, tuple(beta), tuple(alpha), s1_range, s2_range)]
    if alpha[1] != 0:
        x_star = -alpha[0] / alpha[1]
        remainder = beta[0] + x_star * (beta[1] + x_star * beta[2])
        if abs(remainder) <= tol * (1 + x_star * x_star) and lo <= x_star <= hi:
            curves.append(line(x_star))
    return curves


def quadratic_roots(c: np.ndarray) -> np.ndarray:
    """Real roots of c0 + c1 x + c2 x², c of shape (..., 3); shape (..., 2), non-finite if none.

    The stable form q = −(c1 + sign(c1) √disc)/2, roots q/c2 and c0/q, which also gives the
    root of a linear polynomial (c2 = 0) and no root of a constant one.
    """
    c0, c1, c2 = c[..., 0], c[..., 1], c[..., 2]
    with np.errstate(all="ignore"):
        q = -0.5 * (c1 + np.copysign(np.sqrt(c1 * c1 - 4 * c2 * c0), c1))
        return np.stack((q / c2, c0 / q), axis=-1)


def _linear(s: np.ndarray, x: np.ndarray, robot: int) -> np.ndarray:
    """Per sub-piece, x(s) = x0 + x1 s as a (3, 3, 2) polynomial in (s1, s2); shape (n, 3, 3, 2)."""
    slope = np.diff(x, axis=0) / np.diff(s)[:, None]
    out = np.zeros((len(s) - 1, 3, 3, 2))
    out[:, 0, 0] = x[:-1] - s[:-1, None] * slope
    if robot == 0:
        out[:, 1, 0] = slope
    else:
        out[:, 0, 1] = slope
    return out


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of polynomials (..., 3, 3) in (s1, s2), truncated to degree 2 in each."""
    shape = np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    out = np.zeros((*shape, 5, 5))
    for i in range(3):
        for j in range(3):
            out[..., i:i + 3, j:j + 3] += a[..., i, j, None, None] * b
    return out[..., :3, :3]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of vector polynomials (..., 3, 3, 2)."""
    return _mul(a[..., 0], b[..., 1]) - _mul(a[..., 1], b[..., 0])
