"""The planner: the fastest certified collision-free coordination, and what it compares with.

Route: map and certify the coordination space (deadlock → :class:`NoCoordinationError`);
compute each robot's solo optimum (the lower bound T_lb); if the solo optima started together
are certified clear they are the answer. Otherwise each homotopy class — "robot 1 passes
first", "robot 2 passes first" — has its delay motion (the leader on its solo optimum, the
follower on its own, started just late enough: the optimum of that order), also re-timed
optimally along its curve.
With two or more collision components each may be passed in its own order: every order
assignment adds its waits-at-rest-points motion (:mod:`.mixed`). Every candidate is
certified collision-free and time-scaled; the delay motions themselves and every baseline
that yields a trajectory are candidates too, so the fastest certified one never loses to a
baseline it computed. The exact least delay of each pure order (:mod:`.delay`) and the
relaxation bounds of the assignments give :attr:`PlanResult.optimum_bound`
(``docs/optimality.md``).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.cspace import (
    decided_clearance,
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
from coordspace.planning.coupled import TRIGGER_GAP, coupled_motion
from coordspace.planning.delay import LeastDelay, least_delay
from coordspace.planning.mixed import MixedOrders, mixed_orders
from coordspace.planning.motion import MotionCurve, exact_trajectory
from coordspace.planning.result import ComparisonRow, PlanCandidate, PlanResult, optimum_bound
from coordspace.planning.solo import solo_motions
from coordspace.scenario import Scenario
from coordspace.timing import CoordinationCurve, Trajectory, time_scale

logger = logging.getLogger(__name__)

__all__ = ["ComparisonRow", "PlanCandidate", "PlanResult", "plan"]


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
    deadlock a guess: the resolution is raised (×4/3, ×2, ×8/3, ×4, ×8, within the budget, at
    most 1200) until the map decides. The steps between the powers of two move the cell
    boundaries: a corridor narrower than a cell (a robot waiting at a corner while the other
    passes) may be certified by one grid and straddled by the cells of a finer one.
    """
    largest = min(largest_map_resolution(budget), 1200)
    finer = {min(round(resolution * f), largest) for f in (4 / 3, 2, 8 / 3, 4, 8)}
    tries = [resolution, *sorted(finer - {resolution})]
    for k, res in enumerate(tries):
        cmap = map_coordination_space(scenario, resolution=res, budget=budget)
        try:
            require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
            return cmap
        except NoCoordinationError as exc:
            if exc.decided or k + 1 == len(tries) or tries[k + 1] <= res:
                raise
            logger.info("the %d-point map cannot decide; trying %d", res, tries[k + 1])
    raise AssertionError("unreachable")  # pragma: no cover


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
        cl = decided_clearance(self.space, curve)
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


def _together(cands: _Candidates, solos) -> list[PlanCandidate]:
    """The solo optima started together, where they are certified clear (the optimum)."""
    scenario, space = cands.scenario, cands.space
    together = MotionCurve(solos, (0.0, 0.0), "solo optima together")
    cl = decided_clearance(space, together)
    if not cl.is_clear(space.safety_margin):
        return []
    exact = exact_trajectory(scenario, together)
    return [PlanCandidate("planner", exact.duration, cl.lower_bound, 0.0,
                          together, exact, "solo optima, compatible")]


def _mixed_candidates(scenario: Scenario, mixed: MixedOrders) -> list[PlanCandidate]:
    """Each assignment's waits-at-rest-points motion, followed exactly."""
    out = []
    for found in mixed.assignments:
        orders = "/".join(str(r + 1) for r in found.leaders)
        name = f"waits at rest points (orders {orders})"

        def candidate(found=found, name=name):
            exact = exact_trajectory(scenario, found.curve)
            return PlanCandidate(name, exact.duration, found.clearance.lower_bound, 0.0,
                                 found.curve, exact, name)

        out.append(_timed(name, candidate))
    return out


def _coupled_candidate(cands: _Candidates, cmap, solos, upper: float) -> PlanCandidate:
    """The coupled search's motion (:mod:`.coupled`), certified and time-scaled along itself.

    Raises:
        PlanningError: The search found no motion faster than ``upper``, or it collides.
    """
    found = coupled_motion(cands.scenario, cmap, solos, upper)
    if found.curve is None:
        raise PlanningError("coupled search", found.note)
    return cands.along("coupled search", found.curve,
                       f"coupled search, {found.curve.steps} steps of "
                       f"{found.dt * 1000:.3g} ms, re-timed")


def _coupled(cands: _Candidates, cmap, solos, bound: float, tried: list) -> list:
    """The coupled search's candidate, where the best one is far above ``bound``.

    Searched where the fastest candidate lies above ``bound`` by more than
    :data:`~.coupled.TRIGGER_GAP` (a robot may have to yield inside a piece of its path).
    """
    upper = min((c.makespan for c in tried if c.feasible), default=math.inf)
    if upper <= bound * (1 + TRIGGER_GAP):
        return []
    return [_timed("coupled search", lambda: _coupled_candidate(cands, cmap, solos, upper))]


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
    progress: Callable[[float, str], None] | None = None,
    budget: Budget = DEFAULT_BUDGET,
) -> PlanResult:
    """The minimum-makespan certified collision-free coordination of the scenario's robots.

    Args:
        scenario: The scenario.
        resolution: Grid points per axis of the coordination-space map.
        gridpoints: Knots of the final time scalings.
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
    tried += _together(cands, solos)
    mixed = None
    if len(cmap.components) >= 2:  # each component has its own order: mixed orders
        report(0.8, "mixed orders")
        mixed = mixed_orders(cmap.space, cmap, solos)
        tried += _mixed_candidates(scenario, mixed)
        report(0.9, "coupled search")
        coupled = _coupled(cands, cmap, solos, optimum_bound(t_lb, orders, mixed, 2), tried)
        baselines += coupled
        tried += [c for c in coupled if c.trajectory is not None]
    best = _fastest_audited(tried)
    trajectory = _final_trajectory(scenario, best, gridpoints)
    total = time.perf_counter() - t_start
    best = PlanCandidate("planner", trajectory.duration, best.clearance, total, best.curve,
                         trajectory, best.note)
    report(1.0, "done")
    return PlanResult(best, tuple(baselines), t_lb, fine, cmap, total, orders, mixed)
