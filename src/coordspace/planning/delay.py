"""The exact least start delay of each pure passing order, certified.

Within the pure order where one robot (the leader) passes every collision component first,
the optimum is the leader on its solo optimum and the follower on its own, started later by
the least delay Δ* that keeps them clear (``docs/optimality.md``, after Shin & Zheng 1992).
A delayed pair that collides proves Δ < Δ*; every Δ ≥ Δ* is clear. So Δ* is bracketed,

    lo < Δ* ≤ hi,    hi − lo ≤ ``tolerance`` (1e-6 s),

where the pair delayed by lo holds a sampled configuration closer than the margin and the
pair delayed by hi is certified clear along the whole motion: the Lipschitz bound between
samples of :func:`~coordspace.cspace.clearance_along`, refined along the motion until it
decides against the margin (never a map's cell bound).

The search starts where the order is pure by construction, the follower starting when the
leader has arrived, and scans the delays downwards for the first sampled collision, then
bisects. Delays below that collision may be clear again (a mixed order, several
components): those belong to other orders and are not this order's Δ*. A collision window
narrower than one scan step (the leader's duration / ``steps``) can be missed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.cspace import CurveClearance, clearance_along
from coordspace.cspace.space import CoordinationSpace
from coordspace.exceptions import DelayError
from coordspace.planning.motion import MotionCurve
from coordspace.planning.solo import SoloMotion

__all__ = ["DELAY_TOLERANCE", "LeastDelay", "least_delay"]

#: Width of the bracket lo < Δ* ≤ hi [s].
DELAY_TOLERANCE = 1e-6
#: The certificate refines until its bound is within this of the sampled minimum [m], or
#: until it decides against the margin.
CERTIFICATE_TOLERANCE = 1e-10
#: Clearance the returned motion keeps above the margin [m], so that every later check
#: certifies it too: :func:`~coordspace.cspace.decided_clearance` and the verifier's
#: certificate between export samples (it resolves ~0.4 µm at 250 Hz).
CERTIFIED_BUFFER = 3e-6


@dataclass(frozen=True)
class LeastDelay:
    """The least start delay of one pure order and the motion it gives.

    Attributes:
        leader: The robot that passes every collision component first (0-based); the other
            robot (the follower) starts ``delay`` later.
        delay: The follower's delay in the returned motion [s]: the least (to
            ``tolerance``) that keeps :data:`CERTIFIED_BUFFER` above the margin, certified.
        bracket: (lo, hi) [s] with lo < Δ* ≤ hi, Δ* the least delay that keeps the margin
            itself: the pair delayed by lo holds a sampled configuration at or below the
            margin (0.0 where none is needed), the pair delayed by hi is certified clear.
        curve: The delayed motion pair.
        clearance: Its certified clearance (``lower_bound`` > the margin); ``sigma``, ``s1``
            and ``s2`` locate the least sampled clearance (the binding point).
        makespan: max(T_leader, delay + T_follower) [s], the audited solo durations.
        lower_bound: max(T*_leader, lo + T*_follower) [s], with the exact solo optima: no
            motion in this order that keeps the margin finishes sooner.
        evaluations: Distance evaluations used by the search.
    """

    leader: int
    delay: float
    bracket: tuple[float, float]
    curve: MotionCurve
    clearance: CurveClearance
    makespan: float
    lower_bound: float
    evaluations: int

    @property
    def follower(self) -> int:
        """The robot whose start is delayed (0-based)."""
        return 1 - self.leader

    @property
    def binding_time(self) -> float:
        """t [s] of the binding point (least sampled clearance along the motion)."""
        return float(self.clearance.sigma * self.curve.makespan)

    @property
    def gap(self) -> float:
        """(makespan − lower_bound) / lower_bound: how far from this order's optimum, at most."""
        return (self.makespan - self.lower_bound) / self.lower_bound

    def describe(self) -> str:
        """One line: order, Δ* bracket, makespan and bound, binding point and clearance."""
        cl = self.clearance
        lo, hi = self.bracket
        return (f"robot {self.leader + 1} first: robot {self.follower + 1} starts "
                f"{self.delay:.6f} s later (Δ* in ({lo:.6f}, {hi:.6f}] s), makespan "
                f"{self.makespan:.6f} s ≥ {self.lower_bound:.6f} s; binding at "
                f"s1 = {cl.s1:.4f}, s2 = {cl.s2:.4f}, t = {self.binding_time:.4f} s, "
                f"clearance {cl.sampled_minimum * 1e3:.4f} mm")


class _Search:
    """The delayed pairs of one order and their clearance decisions."""

    def __init__(self, space: CoordinationSpace, solos: tuple[SoloMotion, SoloMotion],
                 leader: int):
        self.space, self.solos, self.leader = space, solos, leader
        self.margin = space.safety_margin
        self.evaluations = 0

    def motion(self, delay: float) -> MotionCurve:
        follower = 1 - self.leader
        starts = (0.0, delay) if self.leader == 0 else (delay, 0.0)
        return MotionCurve(self.solos, starts,
                           f"delay: robot {follower + 1} starts {delay:.6f} s later")

    def decide(self, delay: float, buffer: float = 0.0) -> tuple[str, CurveClearance]:
        """``"clear"`` (certified), ``"collides"`` or ``"undecided"`` against margin + buffer.

        ``"collides"``: a sample at or below the margin + ``buffer`` [m].
        """
        threshold = self.margin + buffer
        cl = clearance_along(self.space, self.motion(delay), tolerance=CERTIFICATE_TOLERANCE,
                             margin=threshold)
        self.evaluations += cl.evaluations
        if cl.lower_bound > threshold:
            return "clear", cl
        return ("collides" if cl.sampled_minimum <= threshold else "undecided"), cl

    def first_collision_below(self, top: float, steps: int) -> tuple[int, float]:
        """The largest j < ``steps`` whose delay j·top/steps collides at a sample.

        Returns j and the least sampled distance there minus the margin [m]; (-1, nan)
        where no delay collides.

        Sampled in time every top / (steps · 10): the robots' joint points are computed
        once, a delay of the follower shifts its samples by whole steps.
        """
        per = 10
        h = top / (steps * per)
        solos, leader, follower = self.solos, self.leader, 1 - self.leader
        horizon = max(solos[0].duration, solos[1].duration)
        count = int(np.ceil(horizon / h)) + 1
        t = np.minimum(np.arange(count) * h, horizon)
        s = MotionCurve(solos, (0.0, 0.0), "solo optima together")(t / horizon)
        points = (self.space.points(0, s[0]), self.space.points(1, s[1]))
        k = np.arange(count + steps * per)
        self.evaluations += 2 * count
        for j in range(steps - 1, -1, -1):
            lead = np.minimum(k, count - 1)
            follow = np.clip(k - j * per, 0, count - 1)
            pair = [None, None]
            pair[leader], pair[follower] = points[leader][lead], points[follower][follow]
            d, _ = self.space.pair_distance(pair[0], pair[1])
            self.evaluations += len(d)
            if d.min() <= self.margin:
                return j, float(d.min() - self.margin)
        return -1, float("nan")


def least_delay(space: CoordinationSpace, solos: tuple[SoloMotion, SoloMotion], leader: int,
                steps: int = 60, tolerance: float = DELAY_TOLERANCE) -> LeastDelay:
    """The least start delay of the follower in the pure order where ``leader`` passes first.

    Args:
        space: The coordination space (its safety margin is the one to keep).
        solos: Both robots' solo time-optimal motions.
        leader: The robot that passes every component first (0 or 1).
        steps: Delays scanned from the leader's duration down to 0.
        tolerance: Width of the bracket of Δ* [s].

    Returns:
        The bracket, the certified motion and its bounds (:class:`LeastDelay`).

    Raises:
        DelayError: The order is impossible (with the follower starting when the leader has
            arrived, the pair still collides: ``certified=False``), or no delay of it can be
            certified clear (``certified=True``).
    """
    search = _Search(space, solos, leader)
    top = float(solos[leader].duration)
    verdict, top_cl = search.decide(top, CERTIFIED_BUFFER)
    if verdict != "clear":
        exact, _ = search.decide(top)
        raise DelayError(leader, top, certified=exact != "collides")
    j, depth = search.first_collision_below(top, steps)
    if j < 0:  # no sampled collision down to 0: no delay may be needed
        verdict, zero_cl = search.decide(0.0, CERTIFIED_BUFFER)
        if verdict == "clear":
            return _result(search, 0.0, (0.0, 0.0), zero_cl)
        j, depth = 0, min(zero_cl.sampled_minimum - search.margin, 0.0)
    lo = j * top / steps
    hi, hi_cl, lo, proven, depth = _first_certified(search, (j + 1) * top / steps, top,
                                                    top_cl, lo, depth)
    # Δ* itself: the least delay that keeps the margin
    exact = Bracket(lo, depth, hi, hi_cl.sampled_minimum - search.margin, proven, hi_cl)
    exact.narrow(search, 0.0, tolerance)
    # the motion keeps CERTIFIED_BUFFER above the margin: the least such delay, from Δ* up
    buffered = _buffered(search, exact, top, tolerance)
    return _result(search, buffered.hi, (exact.proven, exact.hi), buffered.hi_clearance)


def _buffered(search: _Search, exact: Bracket, top: float, tolerance: float) -> Bracket:
    """A delay certified clear by :data:`CERTIFIED_BUFFER`, at most 1.5 buffers clear.

    Steps up from Δ*'s hi (doubling, the first step from the slope of f there) to a delay
    certified with the buffer (the leader's arrival is one, checked first, so this ends),
    then narrows by false position until the certified clearance is within half a buffer
    of it (about half a buffer / slope later than the least such delay).
    """
    lo, lo_value = exact.hi, exact.hi_value - CERTIFIED_BUFFER
    step = max(tolerance, 1.5 * CERTIFIED_BUFFER / max(exact.slope, 1e-300))
    at = lo if lo_value > 0 else lo + step
    while True:
        at = min(at, top)
        verdict, cl = search.decide(at, CERTIFIED_BUFFER)
        value = cl.sampled_minimum - search.margin - CERTIFIED_BUFFER
        if verdict == "clear":
            break
        lo, lo_value, step = at, value, 2.0 * step
        at += step
    bracket = Bracket(min(lo, at), lo_value, at, value, exact.proven, cl)
    bracket.narrow(search, CERTIFIED_BUFFER, tolerance, accept=0.5 * CERTIFIED_BUFFER)
    return bracket


class Bracket:
    """lo < root ≤ hi of f(Δ) = least clearance − margin − buffer, by false position.

    f(lo) ≤ 0 (not certified clear), f(hi) > 0 (certified clear); f is the least sampled
    clearance of the motion with parameter Δ (a delay here, a wait in
    :mod:`coordspace.planning.mixed`: ``search.decide(Δ, buffer)`` certifies it), smooth in
    Δ near the root, so false position (Illinois)
    converges in a few certificates where bisection needs twenty. A certificate costs more
    the closer f is to 0, so the points are placed beside the estimated root, alternately
    0.45 tolerance after and before it: once the estimate is good, two certificates close
    the bracket.
    """

    def __init__(self, lo: float, lo_value: float, hi: float, hi_value: float,
                 proven: float, hi_clearance: CurveClearance):
        self.lo, self.lo_value, self.hi, self.hi_value = lo, min(lo_value, 0.0), hi, hi_value
        self.proven, self.hi_clearance = proven, hi_clearance

    @property
    def slope(self) -> float:
        """(f(hi) − f(lo)) / (hi − lo) [m/s]."""
        return (self.hi_value - self.lo_value) / max(self.hi - self.lo, 1e-300)

    def narrow(self, search: _Search, buffer: float, tolerance: float,
               accept: float | None = None) -> None:
        """Narrow to ``tolerance`` [s], or until f(hi) ≤ ``accept`` [m] where given.

        With ``accept``, the points aim at f = accept / 2 (no bracket is needed then, only
        a certified hi close to the root).
        """
        target = 0.0 if accept is None else 0.5 * accept
        side, lo_weight, hi_weight, offset = 0, 1.0, 1.0, 0.45 * tolerance
        while self.hi - self.lo > tolerance:
            if accept is not None and self.hi_value <= accept:
                return
            fa = (self.lo_value - target) * lo_weight
            fb = (self.hi_value - target) * hi_weight
            x = (self.lo * fb - self.hi * fa) / (fb - fa)
            if accept is None:
                x, offset = x + offset, -offset
            x = min(max(x, self.lo + 0.05 * tolerance), self.hi - 0.05 * tolerance)
            verdict, cl = search.decide(x, buffer)
            value = cl.sampled_minimum - search.margin - buffer
            if verdict == "clear":
                self.hi, self.hi_value, self.hi_clearance = x, value, cl
                lo_weight, hi_weight = (lo_weight / 2 if side > 0 else 1.0), 1.0
                side = 1
            else:
                self.lo, self.lo_value = x, min(value, 0.0)
                if verdict == "collides" and buffer == 0.0:
                    self.proven = x
                hi_weight, lo_weight = (hi_weight / 2 if side < 0 else 1.0), 1.0
                side = -1


def _first_certified(search: _Search, start: float, top: float, top_cl: CurveClearance,
                     lo: float, depth: float):
    """(hi, its clearance, lo, proven lo, f(lo)) from the first certified delay on.

    The scan's delays from ``start`` up were clear at its samples; the first that the
    certificate clears at the margin becomes hi; those below it raise lo.
    """
    proven, step = lo, start - lo
    delay = start
    while delay < top:
        verdict, cl = search.decide(delay)
        if verdict == "clear":
            return delay, cl, lo, proven, depth
        lo, depth = delay, min(cl.sampled_minimum - search.margin, 0.0)
        if verdict == "collides":
            proven = delay
        delay += step
    return top, top_cl, lo, proven, depth


def _result(search: _Search, delay: float, bracket: tuple[float, float],
            cl: CurveClearance) -> LeastDelay:
    leader, follower = search.leader, 1 - search.leader
    solos = search.solos
    curve = search.motion(delay)
    bound = max(solos[leader].optimum, bracket[0] + solos[follower].optimum)
    return LeastDelay(leader, delay, bracket, curve, cl, curve.makespan, bound,
                      search.evaluations)
