"""A timed motion pair of equal time steps, each robot at constant acceleration in each.

Robot r is at s_r[n] with speed v_r[n] = ṡ_r at t_n = n·dt and accelerates at
(v_r[n+1] − v_r[n]) / dt over the step, so that its velocity is continuous (the joint
velocity θ′ṡ never jumps) and its acceleration may jump at the knots. A robot at rest at a
corner of its path (v = 0 there) needs no stop of the other robot. As a coordination curve
σ ↦ (s1(σT), s2(σT)) over the makespan T = N·dt, with exact derivatives ds_r/dσ = T ṡ_r and
d²s_r/dσ² = T² s̈_r; every knot is a breakpoint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves.protocol import CurveSample
from coordspace.exceptions import CurveError

__all__ = ["StepCurve"]

#: Largest mismatch of a step's end position and the next knot's (lattice round-off).
POSITION_TOLERANCE = 1e-12


@dataclass(frozen=True, eq=False, repr=False)
class StepCurve:
    """Both robots at constant acceleration over each of N equal time steps.

    Attributes:
        dt: The time step [s], > 0.
        s: Positions at the knots, shape (2, N + 1): each from 0 to 1, nondecreasing.
        v: Speeds ṡ_r at the knots [1/s], shape (2, N + 1): ≥ 0, 0 at both ends.
        label: Human-readable name.

    Raises:
        CurveError: Shapes, ends or signs are wrong, or a step's end position misses the next
            knot's by more than :data:`POSITION_TOLERANCE` (s[n+1] = s[n] + (v[n] + v[n+1])
            dt / 2 at constant acceleration).
    """

    dt: float
    s: np.ndarray
    v: np.ndarray
    label: str

    def __post_init__(self) -> None:
        s = np.asarray(self.s, dtype=float)
        v = np.asarray(self.v, dtype=float)
        if not (np.isfinite(self.dt) and self.dt > 0):
            raise CurveError("dt", self.dt, "must be a positive time step [s]")
        if s.ndim != 2 or s.shape[0] != 2 or s.shape[1] < 2 or v.shape != s.shape:
            raise CurveError("s, v", f"{s.shape}, {v.shape}",
                             "must both have shape (2, N + 1) with N ≥ 1")
        if np.any(s[:, 0] != 0.0) or np.any(s[:, -1] != 1.0) or np.any(np.diff(s) < 0):
            raise CurveError("s", "ends or order", "must run from 0 to 1, nondecreasing")
        if np.any(v < 0) or np.any(v[:, [0, -1]] != 0.0):
            raise CurveError("v", "signs or ends", "must be ≥ 0 and 0 at both ends")
        miss = np.abs(s[:, :-1] + (v[:, :-1] + v[:, 1:]) * self.dt / 2 - s[:, 1:])
        if miss.max() > POSITION_TOLERANCE:
            raise CurveError("s", float(miss.max()),
                             f"steps must end at the next knot to {POSITION_TOLERANCE:g}")
        s.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "v", v)
        object.__setattr__(self, "dt", float(self.dt))

    def __repr__(self) -> str:
        return f"StepCurve({self.label!r}, {self.steps} steps of {self.dt:.6g} s)"

    def __str__(self) -> str:
        return self.label

    @property
    def steps(self) -> int:
        """N, the number of time steps."""
        return self.s.shape[1] - 1

    @property
    def makespan(self) -> float:
        """T = N·dt [s]."""
        return self.steps * self.dt

    @property
    def breakpoints(self) -> np.ndarray:
        """Every knot n/N (the accelerations may jump there)."""
        return np.arange(self.steps + 1) / self.steps

    corners = np.array([])

    def evaluate(self, sigma) -> CurveSample:
        """(s1, s2) and their σ-derivatives at ``sigma`` in [0, 1]."""
        sigma = np.asarray(sigma, dtype=float)
        N, T = self.steps, self.makespan
        n = np.clip(np.searchsorted(self.breakpoints, sigma, side="right") - 1, 0, N - 1)
        tau = np.clip(sigma * T - n * self.dt, 0.0, self.dt)
        out = []
        for r in (0, 1):
            s, v = self.s[r], self.v[r]
            a = (v[n + 1] - v[n]) / self.dt
            pos = s[n] + v[n] * tau + 0.5 * a * tau * tau
            # inside [s_n, s_n+1): near rest the position rounds onto the next knot early
            # (a corner there would show its other side)
            pos = np.clip(pos, s[n], np.maximum(s[n], np.nextafter(s[n + 1], -np.inf)))
            pos = np.where(sigma >= 1.0, 1.0, pos)
            out.append((pos, (v[n] + a * tau) * T, a * T * T))
        (s1, d1, dd1), (s2, d2, dd2) = out
        return CurveSample(s1, s2, d1, d2, dd1, dd2)

    def __call__(self, sigma):
        """(s1(σ), s2(σ))."""
        smp = self.evaluate(sigma)
        return smp.s1, smp.s2
