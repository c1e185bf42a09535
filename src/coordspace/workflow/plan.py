"""From a scenario to a plan: the one place that decides how a scenario is planned.

:func:`plan_scenario` honours the scenario's coordination settings (its curve, method, grid
and boundary speeds; the planner when it gives no curve), checks the result against the
budget (the plan's duration) and against its own continuous-time audit, and returns a
:class:`PlanOutcome`. The CLI, the demo, the report and the examples call it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.cspace.certify import CurveClearance
from coordspace.exceptions import AuditError, CurveCollisionError
from coordspace.planning import ComparisonRow, PlanResult
from coordspace.scenario import Scenario
from coordspace.timing import AuditReport, Trajectory
from coordspace.timing.audit import SaturationReport

__all__ = ["PlanOutcome", "plan_along", "plan_scenario"]

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class PlanOutcome:
    """A planned, audited motion.

    Attributes:
        scenario: The scenario it was planned for.
        trajectory: The motion (:class:`~coordspace.timing.Trajectory`).
        audit: Its continuous-time audit (:class:`~coordspace.timing.AuditReport`, passed).
        saturation: Which limits bind how much of the time
            (:class:`~coordspace.timing.audit.SaturationReport`).
        clearance: The certified clearance along its curve
            (:class:`~coordspace.cspace.certify.CurveClearance`).
        planned: The planner's result (:class:`~coordspace.planning.PlanResult`: candidates,
            baselines, bound, map) when the scenario leaves the curve to the planner; None
            for a given curve.
        planning_time_s: Wall time of the whole planning [s].
    """

    scenario: Scenario
    trajectory: Trajectory
    audit: AuditReport
    saturation: SaturationReport
    clearance: CurveClearance
    planned: PlanResult | None = field(default=None, repr=False)
    planning_time_s: float = 0.0

    @property
    def curve(self):
        """The coordination curve of the motion (the planner's choice, or the scenario's)."""
        return self.trajectory.system.curve

    @property
    def duration(self) -> float:
        """The motion's duration [s]."""
        return self.trajectory.duration

    @property
    def comparison(self) -> tuple[ComparisonRow, ...]:
        """The planner against every baseline (empty for a given curve)."""
        return () if self.planned is None else self.planned.rows


def _checked(scenario: Scenario, trajectory, clearance, planned, budget: Budget,
             started: float) -> PlanOutcome:
    budget.check_duration(
        f"the plan along {trajectory.curve.label}", trajectory.duration,
        hint="the torque or speed limits may be far too small for the arms (check "
             "torque_limits and the speed limits), or raise the limit with --max-duration")
    audit = trajectory.audit()
    if not audit.passed:  # a motion that fails its own audit is never exported
        raise AuditError(trajectory.method, audit.failures)
    return PlanOutcome(scenario, trajectory, audit, trajectory.saturation(), clearance, planned,
                       time.perf_counter() - started)


def plan_along(scenario: Scenario, curve, method: str | None = None,
               gridpoints: int | None = None, budget: Budget = DEFAULT_BUDGET) -> PlanOutcome:
    """Certify ``curve``, time-scale along it (scenario's method and grid unless given), audit.

    Raises:
        CurveCollisionError: The curve is not certified clear with the safety margin.
        ResourceLimitError: The plan lasts longer than the budget's ``max_duration_s``.
        AuditError: The motion fails its own audit.
    """
    from coordspace.cspace import CoordinationSpace, decided_clearance
    from coordspace.timing import time_scale

    started = time.perf_counter()
    c = scenario.coordination
    space = CoordinationSpace(scenario)
    space.check_endpoints()
    clearance = decided_clearance(space, curve)
    if not clearance.is_clear(scenario.safety_margin):
        raise CurveCollisionError(curve.label, clearance.sampled_minimum, clearance.lower_bound,
                                  clearance.s1, clearance.s2,
                                  (clearance.link1, clearance.link2), scenario.safety_margin,
                                  (space.labels[0][clearance.link1],
                                   space.labels[1][clearance.link2]))
    trajectory = time_scale(scenario, curve, method=method or c.method,
                            gridpoints=gridpoints or c.gridpoints,
                            start_speed=c.start_speed, end_speed=c.end_speed)
    return _checked(scenario, trajectory, clearance, None, budget, started)


def plan_scenario(scenario: Scenario, *, method: str | None = None,
                  gridpoints: int | None = None, budget: Budget = DEFAULT_BUDGET,
                  resolution: int | None = None,
                  progress: Progress | None = None) -> PlanOutcome:
    """Plan ``scenario`` as its coordination settings say.

    With ``coordination.curve`` the motion along that curve (:func:`plan_along`); without,
    the planner's best coordination (:func:`coordspace.planning.plan`).

    Args:
        scenario: The scenario.
        method: Time-scaling method along a given curve (default: the scenario's).
        gridpoints: Knots of the σ grid (default: the scenario's).
        budget: Limits (the plan's duration).
        resolution: Grid points per axis of the planner's coordination-space map (default:
            the planner's).
        progress: The planner's progress callback.
    """
    from coordspace.cspace import decided_clearance
    from coordspace.planning import plan
    from coordspace.timing import CoordinationCurve

    started = time.perf_counter()
    c = scenario.coordination
    if c.curve is not None:
        return plan_along(scenario, CoordinationCurve.from_expression(c.curve), method,
                          gridpoints, budget)
    extra = {} if resolution is None else {"resolution": resolution}
    planned = plan(scenario, gridpoints=gridpoints or c.gridpoints, progress=progress,
                   budget=budget, **extra)
    best = planned.best
    clearance = decided_clearance(planned.coordination_map.space, best.curve)
    return _checked(scenario, best.trajectory, clearance, planned, budget, started)
