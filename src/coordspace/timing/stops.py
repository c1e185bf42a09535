r"""Where a coordination curve takes each robot through the junctions and corners of its path.

Along a curve σ ↦ (s1(σ), s2(σ)) robot r's joint velocity is
:math:`\dot q_r = \theta_r'(s_r)\, s_r'(\sigma)\, \dot\sigma`. At a **corner** c of its path
(a waypoint where the tangent turns) θ′ jumps, so the velocity jumps unless the robot is at
rest there: wherever the curve reaches s_r = c with s_r′ > 0 the time scaling must stop,
σ̇ = 0 (both robots stop, since they move along one curve). A curve may instead reach the
corner with s_r′ = 0 — robot r waits at its corner while the other robot moves, or a
time-optimal motion pair where robot r halts there on its own — and then needs no stop.
At a **junction** without a turn (a line meeting a tangent arc) only θ″ jumps: the
coefficients of the coupled system jump there, so it is a breakpoint of the time scaling.

Because s_r is non-decreasing in σ, the curve is at c on an interval
[σ_in, σ_out] (a single point unless robot r waits there). Both ends are found by
bisection on s_r(σ) to the last bit. Where the curve reaches c tangentially (s_r′ → 0), the
floating-point crossing lies up to ~1e-8 before the exact touching point; when a breakpoint
of the curve lies where s_r = c to :data:`SNAP`, the passage is taken there, so that the
one-sided slopes are those of the touching point itself.

:func:`curve_events` gives the breakpoints, the stops and the passages of a curve on two
joint paths; :class:`~coordspace.timing.system.CoupledSystem` computes them once per curve,
and every time-scaling method, the grids and the audit use them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves import Curve

__all__ = ["REST_SLOPE", "SNAP", "CornerPassage", "CurveEvents", "curve_events"]

#: A robot whose ds_r/dσ is at most this where it reaches its corner counts as at rest
#: there (its joint velocity is at most |θ′| · 1e-12 · σ̇, far below any tolerance).
REST_SLOPE = 1e-12
#: |s_r − c| within which a breakpoint of the curve counts as being at the corner c.
SNAP = 1e-12
#: Largest distance in σ over which a passage is moved onto a breakpoint of the curve.
_SNAP_SIGMA = 1e-6
_BISECTIONS = 64
#: A passage shorter than this in σ is a single point.
_POINT = 1e-12


@dataclass(frozen=True)
class CornerPassage:
    """Where the curve takes robot ``robot`` through a breakpoint of its path.

    Attributes:
        robot: Robot index, 0 or 1.
        s: The path breakpoint (corner or junction), normalised arc length.
        corner: Whether the path's tangent turns there (θ′ jumps).
        sigma_in: First σ at s (where the robot arrives).
        sigma_out: Last σ at s (where it leaves; equal to ``sigma_in`` unless it waits).
        slope_in: ds_r/dσ just before ``sigma_in`` (0 when the robot arrives at rest).
        slope_out: ds_r/dσ just after ``sigma_out``.
    """

    robot: int
    s: float
    corner: bool
    sigma_in: float
    sigma_out: float
    slope_in: float
    slope_out: float

    @property
    def stops(self) -> tuple[float, ...]:
        """σ where σ̇ must be 0: a corner reached or left with ds_r/dσ > :data:`REST_SLOPE`."""
        if not self.corner:
            return ()
        out = []
        if self.slope_in > REST_SLOPE:
            out.append(self.sigma_in)
        if self.slope_out > REST_SLOPE and self.sigma_out not in out:
            out.append(self.sigma_out)
        return tuple(out)

    @property
    def waits(self) -> bool:
        """Whether the robot stays at the corner over an interval of σ."""
        return self.sigma_out > self.sigma_in


@dataclass(frozen=True)
class CurveEvents:
    """The breakpoints and stops of a curve on two joint paths.

    Attributes:
        breakpoints: σ where the coupled system's coefficients may jump, sorted, from 0 to 1:
            the curve's breakpoints and corners, and the passages through the paths'
            junctions and corners.
        stops: Interior σ where σ̇ must be 0, sorted: the curve's corners and every corner
            of a path reached or left with ds_r/dσ > 0.
        passages: Every passage of a robot through a breakpoint of its path.
    """

    breakpoints: np.ndarray
    stops: np.ndarray
    passages: tuple[CornerPassage, ...]

    def corner_passages(self, robot: int | None = None) -> tuple[CornerPassage, ...]:
        """The passages through corners (of one robot, or of both)."""
        return tuple(p for p in self.passages
                     if p.corner and (robot is None or p.robot == robot))


def _coordinate(curve, sigma: np.ndarray, robot: int) -> tuple[np.ndarray, np.ndarray]:
    smp = curve.evaluate(np.asarray(sigma, dtype=float))
    return ((smp.s1, smp.ds1) if robot == 0 else (smp.s2, smp.ds2))


def _bisect(curve, robots: np.ndarray, targets: np.ndarray, strict: np.ndarray) -> np.ndarray:
    """Per entry: the smallest σ with s_r(σ) ≥ target, or (``strict``) the largest ≤ target.

    s_r is non-decreasing with s_r(0) = 0 and s_r(1) = 1; targets lie in (0, 1). All entries
    are bisected together, one curve evaluation per step.
    """
    lo = np.zeros(len(targets))
    hi = np.ones(len(targets))
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        smp = curve.evaluate(mid)
        s = np.where(robots == 0, smp.s1, smp.s2)
        right = np.where(strict, s > targets, s >= targets)
        hi = np.where(right, mid, hi)
        lo = np.where(right, lo, mid)
    return np.where(strict, lo, hi)


def _snap(sigma: float, target: float, candidates: np.ndarray, s_at: np.ndarray,
          forward: bool) -> float:
    """``sigma`` moved onto a curve breakpoint at the corner, ahead (or behind) by ≤ 1e-6."""
    near = np.abs(s_at - target) <= SNAP
    gap = (candidates - sigma) if forward else (sigma - candidates)
    ok = near & (gap >= 0) & (gap <= _SNAP_SIGMA)
    if not ok.any():
        return sigma
    return float(candidates[ok][np.argmin(gap[ok])])


def curve_events(curve: Curve, paths) -> CurveEvents:
    """The breakpoints, stops and path passages of ``curve`` for two joint paths.

    Args:
        curve: The coordination curve (its ``evaluate``, ``breakpoints`` and ``corners``).
        paths: Robot 1's and robot 2's joint paths (``breakpoints``, ``corners`` in s).

    Returns:
        The :class:`CurveEvents`.
    """
    own = np.unique(np.clip(np.concatenate((
        [0.0, 1.0], np.asarray(curve.breakpoints, dtype=float),
        np.asarray(curve.corners, dtype=float))), 0.0, 1.0))
    stops = [float(c) for c in np.asarray(curve.corners, dtype=float)
             if 0.0 < c < 1.0]
    points = list(own)
    passages: list[CornerPassage] = []
    robots, targets = [], []
    for r, path in enumerate(paths):
        inner = np.asarray(path.breakpoints, dtype=float)[1:-1]
        robots += [r] * len(inner)
        targets += list(inner)
    if targets:
        robots_a, targets_a = np.array(robots * 2), np.array(targets * 2)
        strict = np.repeat([False, True], len(targets))
        ends = _bisect(curve, robots_a, targets_a, strict).reshape(2, -1)
        s_own = _coordinate(curve, own, 0)[0], _coordinate(curve, own, 1)[0]
        corners = [set(np.asarray(p.corners, dtype=float).tolist()) for p in paths]
        for r, b, a, z in zip(robots, targets, ends[0], ends[1], strict=True):
            a = _snap(float(a), b, own, s_own[r], forward=True)
            z = max(_snap(float(z), b, own, s_own[r], forward=False), a)
            if z - a <= _POINT:
                z = a  # a crossing, not a wait: first and last σ are neighbouring floats
            before = np.nextafter(a, -np.inf) if a > 0 else a
            _, slopes = _coordinate(curve, np.array([before, z]), r)
            passage = CornerPassage(r, float(b), float(b) in corners[r], a, z,
                                    max(float(slopes[0]), 0.0), max(float(slopes[1]), 0.0))
            passages.append(passage)
            points += [a, z]
            stops += list(passage.stops)
    breakpoints = np.unique(np.clip(np.array(points), 0.0, 1.0))
    stop_array = np.unique(np.array([s for s in stops if 0.0 < s < 1.0], dtype=float))
    return CurveEvents(breakpoints, stop_array, tuple(passages))
