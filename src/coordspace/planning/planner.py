"""The planner: the fastest certified collision-free coordination, and what it compares with.

Route: map and certify the coordination space (deadlock → :class:`NoCoordinationError`);
compute each robot's solo optimum (the lower bound T_lb); if the solo optima started together
are certified clear they are the answer. Otherwise each homotopy class — "robot 1 passes
first", "robot 2 passes first" — is seeded by its delay motion (the leader on its solo
optimum, the follower on its own, started just late enough), which is re-timed optimally
along its curve and refined locally with the fast time scaling in the loop (:mod:`.refine`).
Every candidate is certified collision-free and time-scaled; the delay motions themselves
and every baseline that yields a trajectory are candidates too, so the fastest certified
one never loses to a baseline it computed.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.cspace import (
    clearance_along,
    largest_map_resolution,
    map_coordination_space,
    require_monotone_path,
)
from coordspace.defaults import GRIDPOINTS, PLANNER_RESOLUTION
from coordspace.exceptions import (
    CoordspaceError,
    DelayError,
    NoCoordinationError,
    PlanningError,
)
from coordspace.planning.baselines import diagram_path, smooth_monotone
from coordspace.planning.delay import LeastDelay, least_delay
from coordspace.planning.motion import MotionCurve, exact_trajectory
from coordspace.planning.refine import refine_curve
from coordspace.planning.solo import solo_motions
from coordspace.scenario import Scenario
from coordspace.timing import CoordinationCurve, Trajectory, time_scale

logger = logging.getLogger(__name__)

__all__ = ["PlanCandidate", "PlanResult", "plan"]


@dataclass(frozen=True)
class PlanCandidate:
    """One way of coordinating the robots, with its figures.

    Attributes:
        method: e.g. "planner", "straight s2 = s1", "delay (robot 1 first)".
        makespan: Time until both robots have arrived [s] (inf when it failed).
        clearance: Certified lower bound of the clearance along it [m] (nan when failed).
        planning_time: Time spent computing it [s].
        curve: Its coordination curve (None for a failure).
        trajectory: Its time-scaled trajectory pair, where one was computed.
        note: Why it failed, or how it was obtained.
    """

    method: str
    makespan: float
    clearance: float
    planning_time: float
    curve: CoordinationCurve | None = None
    trajectory: Trajectory | None = field(default=None, repr=False)
    note: str = ""

    @property
    def feasible(self) -> bool:
        """Whether it gives a collision-free motion."""
        return math.isfinite(self.makespan)


@dataclass(frozen=True)
class ComparisonRow:
    """One row of the comparison table (``comparison.csv``): a method and how it fares.

    Attributes:
        method: The planner or baseline's name.
        makespan_s: Its makespan [s] (inf: no collision-free motion).
        gap_to_lower_bound: makespan / T_lb − 1 (a fraction).
        min_clearance_m: Certified minimum clearance along its curve [m].
        planning_time_s: Wall time it took [s].
        note: Why it failed, or a remark ("" if none).
    """

    method: str
    makespan_s: float
    gap_to_lower_bound: float
    min_clearance_m: float
    planning_time_s: float
    note: str = ""

    def as_dict(self) -> dict:
        """The row as a mapping of its field names (the CSV's columns)."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class PlanResult:
    """The planner's answer.

    Attributes:
        best: The chosen (fastest certified) candidate; its trajectory is set.
        baselines: The baselines, in a fixed order.
        lower_bound: T_lb = max(T1*, T2*) [s].
        solo_durations: (T1*, T2*) [s].
        coordination_map: The mapped coordination space.
        planning_time: Total wall time [s].
        orders: Per pure passing order (index: the robot that passes every component
            first) its least delay (:class:`~coordspace.planning.delay.LeastDelay`), or the
            :class:`~coordspace.exceptions.DelayError` that shows the order impossible
            (``certified`` False) or its delay uncertifiable (``docs/optimality.md``).
    """

    best: PlanCandidate
    baselines: tuple[PlanCandidate, ...]
    lower_bound: float
    solo_durations: tuple[float, float]
    coordination_map: object = field(repr=False)
    planning_time: float = 0.0
    orders: tuple[LeastDelay | DelayError | None, LeastDelay | DelayError | None] = (None, None)

    @property
    def optimum_bound(self) -> float:
        """The best proven lower bound of every coordination's makespan [s].

        With one collision component every collision-free coordination passes it in one of
        the two pure orders, whose optimum is the least delay: the bound is the smaller of
        the two orders' lower bounds, an order shown impossible counting as infinite.
        Otherwise (several components, or an order left undecided) T_lb = max(T1*, T2*).
        """
        if len(self.coordination_map.components) != 1:
            return self.lower_bound
        bounds = []
        for order in self.orders:
            if isinstance(order, LeastDelay):
                bounds.append(order.lower_bound)
            elif not (isinstance(order, DelayError) and not order.certified):
                return self.lower_bound  # undecided: no claim beyond T_lb
        return max(self.lower_bound, min(bounds, default=math.inf))

    @property
    def gap(self) -> float:
        """best makespan / T_lb − 1."""
        return self.best.makespan / self.lower_bound - 1.0

    @property
    def rows(self) -> tuple[ComparisonRow, ...]:
        """The comparison table: the planner first, then every baseline."""
        return tuple(ComparisonRow(c.method, c.makespan, c.makespan / self.lower_bound - 1.0,
                                   c.clearance, c.planning_time, c.note)
                     for c in (self.best, *self.baselines))

    def table(self) -> str:
        """A plain-text comparison table."""
        lines = [f"{'method':<28}{'makespan s':>12}{'gap to T_lb':>13}{'clearance mm':>14}"
                 f"{'time s':>9}"]
        for row in self.rows:
            ok = math.isfinite(row.makespan_s)
            lines.append(
                f"{row.method:<28}"
                + (f"{row.makespan_s:>12.4f}{row.gap_to_lower_bound * 100:>12.2f}%"
                   f"{row.min_clearance_m * 1000:>14.2f}" if ok else f"{'—':>12}{'—':>13}"
                   f"{'—':>14}")
                + f"{row.planning_time_s:>9.3f}" + (f"  ({row.note})" if row.note else ""))
        t1, t2 = self.solo_durations
        lines.append(f"lower bound T_lb = max(T1*, T2*) = {self.lower_bound:.4f} s "
                     f"(T1* = {t1:.4f} s, T2* = {t2:.4f} s)")
        return "\n".join(lines)


def _timed(method, fn) -> PlanCandidate:
    t0 = time.perf_counter()
    try:
        cand = fn()
    except CoordspaceError as exc:
        why = exc.problem if isinstance(exc, PlanningError) else str(exc)
        return PlanCandidate(method, math.inf, math.nan, time.perf_counter() - t0,
                             note=" ".join(why.split())[:160])
    return PlanCandidate(cand.method, cand.makespan, cand.clearance,
                         time.perf_counter() - t0, cand.curve, cand.trajectory, cand.note)


def _timed_exactly(scenario: Scenario, curve, gridpoints: int) -> Trajectory | None:
    """The default (exact) time scaling along ``curve`` when it passes its audit, else None."""
    try:
        exact = time_scale(scenario, curve, gridpoints=gridpoints)
    except CoordspaceError:
        return None
    return exact if exact.audit().passed else None


def _decided_map(scenario: Scenario, resolution: int, budget: Budget):
    """The map at ``resolution``, or a finer one where it cannot decide.

    A map too coarse to decide whether a monotone collision-free curve exists would make a
    deadlock a guess: the resolution is raised ×4 (within the budget, at most 1200) until
    the map decides.
    """
    while True:
        cmap = map_coordination_space(scenario, resolution=resolution, budget=budget)
        try:
            require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
            return cmap
        except NoCoordinationError as exc:
            finer = min(4 * resolution, largest_map_resolution(budget), 1200)
            if exc.decided or finer <= resolution:
                raise
            logger.info("the %d-point map cannot decide; trying %d", resolution, finer)
            resolution = finer


def _fast_method(scenario: Scenario) -> str:
    """The fast time scaling the candidates are compared with.

    "reachability" where the limits are linear in σ̈ and σ̇² (no viscous friction, no
    torque–speed lines), else "auto".
    """
    linear = not (any(np.any(np.asarray(a.viscous_friction) != 0) for a in scenario.arms)
                  or any(a.no_load_speeds is not None for a in scenario.arms))
    return "reachability" if linear else "auto"


@dataclass(frozen=True)
class _Candidates:
    """What every candidate of one planning run is certified and timed with.

    Attributes:
        scenario: The scenario.
        space: Its coordination space (d0 is its safety margin).
        fast: The fast time-scaling method (:func:`_fast_method`).
        gridpoints: Knots of the time scalings.
    """

    scenario: Scenario
    space: object
    fast: str
    gridpoints: int

    def along(self, method: str, curve: CoordinationCurve, note: str = "") -> PlanCandidate:
        """The candidate along ``curve``: certified clear, then timed with the fast scaling.

        Raises:
            PlanningError: The curve collides or is not certified clear.
        """
        d0 = self.space.safety_margin
        cl = clearance_along(self.space, curve)
        if not cl.is_clear(d0):
            raise PlanningError(
                method, f"collides: distance {cl.sampled_minimum * 1000:.3g} mm at s1 = "
                f"{cl.s1:.3f}, s2 = {cl.s2:.3f}" if cl.sampled_minimum <= d0
                else "not certified clear")
        tr = time_scale(self.scenario, curve, method=self.fast, gridpoints=self.gridpoints)
        return PlanCandidate(method, tr.duration, cl.lower_bound, 0.0, curve, tr, note)


def _given_baselines(cands: _Candidates) -> list[PlanCandidate]:
    """The straight curve s2 = s1, and the scenario's own curve where it gives one."""
    along = cands.along
    baselines = [_timed("straight s2 = s1", lambda: along("straight s2 = s1",
                                                          CoordinationCurve.diagonal()))]
    if cands.scenario.coordination.curve:
        user = CoordinationCurve.from_expression(cands.scenario.coordination.curve)
        baselines.append(_timed(f"given {user.label}", lambda: along(f"given {user.label}",
                                                                     user)))
    return baselines


def _delay_baselines(cands: _Candidates, solos, baselines: list, tried: list
                     ) -> tuple:
    """Append each delay motion to ``baselines``, and the feasible ones to ``tried``.

    A feasible delay motion joins ``tried`` twice: as it is, and re-timed along its curve.

    Returns:
        Per pure order (index: the leader) its :class:`LeastDelay`, or the
        :class:`DelayError` that shows it impossible or uncertifiable.
    """
    scenario, space = cands.scenario, cands.space
    orders: list[LeastDelay | DelayError | None] = [None, None]
    for leader in (0, 1):
        name = f"delay (robot {leader + 1} first)"

        def delay_candidate(leader=leader, name=name):
            try:
                found = least_delay(space, solos, leader)
            except DelayError as exc:
                orders[leader] = exc
                raise
            orders[leader] = found
            exact = exact_trajectory(scenario, found.curve)
            return PlanCandidate(name, exact.duration, found.clearance.lower_bound, 0.0,
                                 found.curve, exact, found.curve.label.removeprefix("delay: "))

        cand = _timed(name, delay_candidate)
        baselines.append(cand)
        if cand.feasible:  # the delayed motion itself, and re-timed along its curve
            tried.append(cand)
            tried.append(_timed(name, lambda c=cand: cands.along("planner", c.curve,
                                                                 f"{c.method}, re-timed")))
    return orders[0], orders[1]


def _baselines(cands: _Candidates, solos, cmap) -> tuple[list, list, tuple]:
    """The baselines, the candidates they give the planner, and each pure order's delay."""
    baselines = _given_baselines(cands)
    tried = []
    orders = _delay_baselines(cands, solos, baselines, tried)

    def diagram():
        curve = smooth_monotone(cands.space, diagram_path(cmap))
        return cands.along("coordination diagram", curve, "shortest free path, smoothed")

    baselines.append(_timed("coordination diagram", diagram))
    tried += [b for b in baselines if b.trajectory is not None and b not in tried]
    return baselines, tried, orders


def _planner_candidates(cands: _Candidates, solos, baselines, refine_evaluations: int,
                        report) -> list[PlanCandidate]:
    """The planner's own candidates.

    The solo optima together where they are certified clear, else each feasible delay
    motion of ``baselines`` refined locally.
    """
    scenario, space = cands.scenario, cands.space
    d0 = space.safety_margin
    together = MotionCurve(solos, (0.0, 0.0), "solo optima together")
    if clearance_along(space, together).is_clear(d0):
        cl = clearance_along(space, together)
        exact = exact_trajectory(scenario, together)
        return [PlanCandidate("planner", exact.duration, cl.lower_bound, 0.0,
                              together, exact, "solo optima, compatible")]
    out = []
    for k, seed in enumerate(b for b in baselines if b.method.startswith("delay")
                             and b.feasible):
        name = f"{seed.method}, refined"
        report(0.5 + 0.2 * k, name)

        def refined(seed=seed, name=name):
            curve, _ = refine_curve(scenario, space, seed.curve,
                                    evaluations=refine_evaluations)
            return cands.along("planner", curve, name)

        out.append(_timed(name, refined))
    return out


def _fastest_audited(tried: list[PlanCandidate]) -> PlanCandidate:
    """The fastest feasible candidate whose trajectory passes the continuous-time audit.

    Raises:
        PlanningError: No candidate is feasible, or none passes its audit.
    """
    feasible = [c for c in tried if c.feasible and c.trajectory is not None]
    if not feasible:
        raise PlanningError("planner", "no candidate coordination could be certified and "
                            "time-scaled", tuple((c.method, c.note) for c in tried))
    # audited lazily: usually only the first one is
    best = next((c for c in sorted(feasible, key=lambda c: c.makespan)
                 if c.trajectory.audit().passed), None)
    if best is None:
        raise PlanningError("planner", "no candidate trajectory passes the continuous-time "
                            "audit", tuple((c.method, "fails its audit") for c in feasible))
    return best


def _final_trajectory(scenario: Scenario, best: PlanCandidate, gridpoints: int) -> Trajectory:
    """The winner's final trajectory.

    Timed exactly where it was timed by reachability and the exact scaling is no slower.
    """
    trajectory = best.trajectory
    if trajectory.solution.info.method_requested == "reachability":
        exact = _timed_exactly(scenario, best.curve, gridpoints)
        if exact is not None and exact.duration <= trajectory.duration:
            trajectory = exact
    return trajectory


def plan(
    scenario: Scenario,
    resolution: int = PLANNER_RESOLUTION,
    gridpoints: int = GRIDPOINTS,
    refine_evaluations: int = 30,
    progress: Callable[[float, str], None] | None = None,
    budget: Budget = DEFAULT_BUDGET,
) -> PlanResult:
    """The minimum-makespan certified collision-free coordination of the scenario's robots.

    Args:
        scenario: The scenario.
        resolution: Grid points per axis of the coordination-space map.
        gridpoints: Knots of the final time scalings.
        refine_evaluations: Budget of fast time scalings per refined curve.
        progress: Called with (fraction done, message).
        budget: Limits of the map's memory (a finer map is tried, within it, where the map
            at ``resolution`` cannot decide whether a collision-free curve exists).

    Raises:
        EndpointCollisionError: Start or goal in collision.
        NoCoordinationError: No monotone collision-free curve exists (deadlock).
    """
    report = progress or (lambda fraction, message: None)
    t_start = time.perf_counter()
    report(0.0, "mapping the coordination space")
    cmap = _decided_map(scenario, resolution, budget)
    report(0.15, "solo optima")
    solos = solo_motions(scenario, gridpoints)
    # the exact solo optima (corner stops included) bound every makespan from below
    fine = (solos[0].optimum, solos[1].optimum)
    t_lb = max(fine)
    # candidates are compared with the fast time scaling (reachability, 0.1% above the
    # optimum at 1000 knots); the winner is then timed exactly
    cands = _Candidates(scenario, cmap.space, _fast_method(scenario), gridpoints)
    report(0.25, "baselines")
    baselines, tried, orders = _baselines(cands, solos, cmap)
    report(0.45, "planner")
    tried += _planner_candidates(cands, solos, baselines, refine_evaluations, report)
    best = _fastest_audited(tried)
    trajectory = _final_trajectory(scenario, best, gridpoints)
    total = time.perf_counter() - t_start
    best = PlanCandidate("planner", trajectory.duration, best.clearance, total, best.curve,
                         trajectory, best.note)
    report(1.0, "done")
    return PlanResult(best, tuple(baselines), t_lb, fine, cmap, total, orders)
