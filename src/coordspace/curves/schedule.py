"""Each robot on its solo optimum, waiting at its rest points: a timed motion pair as a curve.

A robot's solo time-optimal motion stops at every corner of its path (and starts and ends
at rest). Waiting there costs nothing dynamically: the robot is at rest, its joint
velocity stays continuous. So a robot r with rest points at solo times τ_1 < … < τ_K (its
corners) and waits w_0 (at the start), w_1 … w_K (at the corners) arrives at rest point j
at A_j = τ_j + w_0 + … + w_{j−1} and leaves it at L_j = A_j + w_j; between L_j and
A_{j+1} it runs its solo motion shifted by w_0 + … + w_j. A start delay is w_0 alone
(:class:`~coordspace.curves.MotionCurve`).

As a coordination curve σ ↦ (s1(σT), s2(σT)) over the makespan T, with exact derivatives
ds_r/dσ = T ṡ_r and d²s_r/dσ² = T² s̈_r from the solo stages; a waiting robot has
ds_r/dσ = 0. Its breakpoints are every solo knot, shifted, and the ends of every wait.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves.protocol import CurveSample
from coordspace.exceptions import CurveError

__all__ = ["WaitCurve"]


@dataclass(frozen=True, eq=False, repr=False)
class WaitCurve:
    """Both robots on their solo optima, each waiting ``waits[r][j]`` [s] at rest point j.

    Attributes:
        solos: The two solo motions (:class:`~coordspace.planning.SoloMotion`): each has a
            ``duration`` [s] and a ``trajectory`` with knot times ``t`` [s] and a
            ``solution.state_at(t, stage=k)`` giving s, ṡ, s̈ at times t.
        rest_times: Per robot, the solo times τ_j [s] of its interior rest points (the
            corners of its path, where the solo motion is at rest), increasing, each a
            knot time of the solo; shape (K_r,).
        waits: Per robot, K_r + 1 waits [s] ≥ 0: at the start, then at each rest point.
        label: Human-readable name.

    Raises:
        CurveError: A wait is negative or not finite, or the counts do not match.
    """

    solos: tuple
    rest_times: tuple[np.ndarray, np.ndarray]
    waits: tuple[tuple[float, ...], tuple[float, ...]]
    label: str

    def __post_init__(self) -> None:
        rest = tuple(np.asarray(r, dtype=float).reshape(-1) for r in self.rest_times)
        waits = tuple(tuple(float(w) for w in ws) for ws in self.waits)
        for r in (0, 1):
            if len(waits[r]) != len(rest[r]) + 1:
                raise CurveError(f"waits[{r}]", len(waits[r]),
                                 f"must hold {len(rest[r]) + 1} waits (start and each of "
                                 f"robot {r + 1}'s {len(rest[r])} rest points)")
            bad = [w for w in waits[r] if not (np.isfinite(w) and w >= 0.0)]
            if bad:
                raise CurveError(f"waits[{r}]", bad[0], "must be finite and ≥ 0 [s]")
        object.__setattr__(self, "rest_times", rest)
        object.__setattr__(self, "waits", waits)

    def __repr__(self) -> str:
        return f"WaitCurve({self.label!r})"

    def __str__(self) -> str:
        return self.label

    @property
    def makespan(self) -> float:
        """Time until both have arrived [s]."""
        return max(so.duration + sum(w) for so, w in zip(self.solos, self.waits, strict=True))

    def _schedule(self, robot: int):
        """(rest solo times τ_0..τ_K, arrivals A_j, leaves L_j, shifts S_j) of one robot."""
        tau = np.concatenate(([0.0], self.rest_times[robot]))
        shift = np.cumsum(self.waits[robot])  # S_j = w_0 + … + w_j
        before = np.concatenate(([0.0], shift[:-1]))
        return tau, tau + before, tau + shift, shift

    def _knots(self, robot: int) -> np.ndarray:
        """Global σ at which each solo stage starts (the numbers of the breakpoints)."""
        tk = self.solos[robot].trajectory.t
        tau, _, _, shift = self._schedule(robot)
        segment = np.searchsorted(tau, tk, side="right") - 1
        return (tk + shift[segment]) / self.makespan

    @property
    def breakpoints(self) -> np.ndarray:
        """σ of every shifted solo knot and of both ends of every wait."""
        T = self.makespan
        pts = [[0.0, 1.0]]
        for r in (0, 1):
            _, arrive, leave, _ = self._schedule(r)
            pts += [self._knots(r), arrive / T, leave / T]
        return np.unique(np.clip(np.concatenate(pts), 0.0, 1.0))

    corners = np.array([])

    def evaluate(self, sigma) -> CurveSample:
        """(s1, s2) and their σ-derivatives at ``sigma`` in [0, 1]."""
        sigma = np.asarray(sigma, dtype=float)
        T = self.makespan
        t = sigma * T
        out = []
        for r, solo in enumerate(self.solos):
            out.append(self._robot(r, solo, sigma, t, T))
        (s1, d1, dd1), (s2, d2, dd2) = out
        s1 = np.where(sigma >= 1.0, 1.0, s1)
        s2 = np.where(sigma >= 1.0, 1.0, s2)
        return CurveSample(s1, s2, d1, d2, dd1, dd2)

    def _robot(self, r: int, solo, sigma: np.ndarray, t: np.ndarray, T: float):
        tau, arrive, leave, shift = self._schedule(r)
        # the last rest point left at or before t (-1: still waiting at the start)
        j = np.searchsorted(leave, t, side="right") - 1
        local = t - shift[np.maximum(j, 0)]
        nxt = np.minimum(j + 1, len(tau) - 1)
        resting = (j < 0) | ((j + 1 < len(tau)) & (t >= arrive[nxt]))
        rest_at = np.where(j < 0, 0.0, tau[nxt])
        local = np.where(resting, rest_at, local)
        sol, tk = solo.trajectory.solution, solo.trajectory.t
        # the stage is found in σ, on the numbers of the breakpoints (see MotionCurve)
        k = np.clip(np.searchsorted(self._knots(r), sigma, side="right") - 1, 0, len(tk) - 2)
        inside = np.clip(local, 0.0, tk[-1])
        s, v, a, _ = sol.state_at(inside, stage=k)
        # inside its stage's [σ_k, σ_k+1): near a stop s(t) is flat and rounds onto the
        # stage's end before the robot gets there; at a corner the path's next piece, with
        # its other tangent, would be seen with this stage's s̈ (the stage end itself, σ at a
        # knot, is the next stage's start)
        lo = sol.sigma[k]
        s = np.clip(s, lo, np.maximum(lo, np.nextafter(sol.sigma[k + 1], -np.inf)))
        done = local >= tk[-1]
        still = resting | done
        s = np.where(done, 1.0, s)
        s = np.where(resting & ~done, _rest_position(sol, rest_at), s)
        v = np.where(still, 0.0, v)
        a = np.where(still, 0.0, a)
        return s, v * T, a * T * T

    def __call__(self, sigma):
        """(s1(σ), s2(σ))."""
        smp = self.evaluate(sigma)
        return smp.s1, smp.s2


def _rest_position(solution, rest_at: np.ndarray) -> np.ndarray:
    """s of the solo at its rest instants (each a knot time: the knot's σ exactly)."""
    tk = solution.t
    k = np.clip(np.searchsorted(tk, rest_at, side="left"), 0, len(tk) - 1)
    return solution.sigma[k]
