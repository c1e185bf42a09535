"""From a scenario to a plan, and from a plan to its folder: the one place that does both.

:func:`plan_scenario` honours the scenario's coordination settings (its curve, method, grid
and boundary speeds; the planner when it gives no curve), checks the result against the
budget (the plan's duration) and against its own continuous-time audit, and returns a
:class:`PlanOutcome`. :func:`write_plan_files` writes what ``coordspace plan`` exports into a
folder, after estimating its size. The CLI, the demo and the report call these two.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.exceptions import AuditError, CurveCollisionError
from coordspace.scenario import Scenario

__all__ = ["PlanOutcome", "plan_along", "plan_scenario", "write_plan_files"]

Progress = Callable[[float, str], None]


@dataclass(frozen=True)
class PlanOutcome:
    """A planned, audited motion.

    Attributes:
        scenario: The scenario it was planned for.
        trajectory: The motion (:class:`~coordspace.timing.Trajectory`).
        audit: Its continuous-time audit (passed).
        saturation: Which limits bind how much of the time.
        clearance: The certified clearance along its curve.
        planned: The planner's result (candidates, baselines, bound, map) when the scenario
            leaves the curve to the planner; None for a given curve.
    """

    scenario: Scenario
    trajectory: object
    audit: object
    saturation: object
    clearance: object
    planned: object | None = field(default=None, repr=False)


def _checked(scenario: Scenario, trajectory, clearance, planned, budget: Budget) -> PlanOutcome:
    budget.check_duration(
        f"the plan along {trajectory.curve}", trajectory.duration,
        hint="the torque or speed limits may be far too small for the arms (check "
             "torque_limits and the speed limits), or raise the limit with --max-duration")
    audit = trajectory.audit()
    if not audit.passed:  # a motion that fails its own audit is never exported
        raise AuditError(trajectory.method, audit.failures)
    return PlanOutcome(scenario, trajectory, audit, trajectory.saturation(), clearance, planned)


def plan_along(scenario: Scenario, curve, method: str | None = None,
               gridpoints: int | None = None, budget: Budget = DEFAULT_BUDGET) -> PlanOutcome:
    """Certify ``curve``, time-scale along it (scenario's method and grid unless given), audit.

    Raises:
        CurveCollisionError: The curve is not certified clear with the safety margin.
        ResourceLimitError: The plan lasts longer than the budget's ``max_duration_s``.
        AuditError: The motion fails its own audit.
    """
    from coordspace.cspace import CoordinationSpace, clearance_along
    from coordspace.timing import time_scale

    c = scenario.coordination
    space = CoordinationSpace(scenario)
    space.check_endpoints()
    clearance = clearance_along(space, curve)
    if not clearance.is_clear(scenario.safety_margin):
        raise CurveCollisionError(curve.label, clearance.sampled_minimum, clearance.lower_bound,
                                  clearance.s1, clearance.s2,
                                  (clearance.link1, clearance.link2), scenario.safety_margin)
    trajectory = time_scale(scenario, curve, method=method or c.method,
                            gridpoints=gridpoints or c.gridpoints,
                            start_speed=c.start_speed, end_speed=c.end_speed)
    return _checked(scenario, trajectory, clearance, None, budget)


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
    from coordspace.cspace import clearance_along
    from coordspace.planning import plan
    from coordspace.timing import CoordinationCurve

    c = scenario.coordination
    if c.curve is not None:
        return plan_along(scenario, CoordinationCurve.from_expression(c.curve), method,
                          gridpoints, budget)
    extra = {} if resolution is None else {"resolution": resolution}
    planned = plan(scenario, gridpoints=gridpoints or c.gridpoints, progress=progress,
                   budget=budget, **extra)
    best = planned.best
    clearance = clearance_along(planned.coordination_map.space, best.curve)
    return _checked(scenario, best.trajectory, clearance, planned, budget)


def write_plan_files(outcome: PlanOutcome, folder: str | Path, *, rate: float = 1000.0,
                     scenario_text: str | None = None, budget: Budget = DEFAULT_BUDGET,
                     figures: bool = True) -> list[Path]:
    """Write a plan's files into ``folder``: what ``coordspace verify`` reads, and figures.

    ``scenario.yaml`` (``scenario_text``, the scenario file as the user wrote it),
    ``trajectory.csv``, ``trajectory.json``, ``summary.json``, ``comparison.csv`` (planner
    results only) and the profile figures (unless ``figures`` is False). Write into a
    :func:`~coordspace.io.plan_folder.staged_folder` so that the folder is one run.

    Raises:
        ResourceLimitError: The exports at ``rate`` would exceed the budget.
    """
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import save_figure, write_text
    from coordspace.io.comparison import write_comparison
    from coordspace.io.exports import (
        check_export_budget,
        summary,
        write_csv,
        write_json,
        write_summary,
    )
    from coordspace.viz.timing import (
        plot_joint_velocities,
        plot_path_speeds,
        plot_phase_plane,
        plot_torques,
    )

    folder = Path(folder)
    tr = outcome.trajectory
    check_export_budget(tr.duration, rate, tuple(r.q.shape[1] for r in tr.robots), budget)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    if scenario_text is not None:  # the folder carries its scenario: verifiable on its own
        written.append(write_text(folder / "scenario.yaml", scenario_text))
    if outcome.planned is not None:
        written.append(write_comparison(folder / "comparison.csv", outcome.planned.rows))
    sampled = tr.sample(rate)
    written += [write_csv(folder / "trajectory.csv", sampled),
                write_json(folder / "trajectory.json", sampled),
                write_summary(folder / "summary.json",
                              summary(tr, outcome.audit, outcome.saturation, outcome.clearance,
                                      rate_hz=rate))]
    if not figures:
        return written
    for name, plot, kwargs in (("torques.png", plot_torques, {"nrows": 2}),
                               ("joint_velocities.png", plot_joint_velocities, {"nrows": 2}),
                               ("path_speeds.png", plot_path_speeds, {}),
                               ("phase_plane.png", plot_phase_plane, {})):
        fig, axes = plt.subplots(figsize=(7, 5.5 if kwargs else 3.5), sharex=True, **kwargs)
        plot(tr, axes)
        written.append(save_figure(fig, folder / name))
        plt.close(fig)
    return written
