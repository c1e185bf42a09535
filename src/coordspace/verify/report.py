"""``verify_plan``: re-check an exported plan folder against its scenario, independently.

It reads only the folder's ``scenario.yaml``, ``trajectory.csv`` (and ``summary.json`` for the
export rate) and uses only the robot models, the paths and the geometry kernels, never the
planner's objects. Planar arms and arms from URDF take the same checks, through the robot
interface (:class:`~coordspace.robots.protocol.Robot`) and the tool's view of
:mod:`coordspace.verify.tool`. The checks (``docs/verification.md`` gives each tolerance and why):

1. consistency: torques equal inverse dynamics, joints lie on the paths (a 6-joint arm's TCP
   in position and orientation), the task completes (:mod:`coordspace.verify.consistency`);
2. limits: every limit in continuous time (:mod:`coordspace.verify.limits`);
3. steps: each step between samples is possible: its mean acceleration within what the
   torque limits allow, Δq consistent with the velocities, no step longer than the export
   period (:mod:`coordspace.verify.steps`);
4. corners: each robot at rest wherever its s crosses a corner of its path
   (:mod:`coordspace.verify.corners`);
5. clearance: a guaranteed lower bound of the robots' distance along time
   (:mod:`coordspace.verify.clearance`);
6. drift: an open-loop forward-dynamics simulation under the planned torques
   (:mod:`coordspace.verify.simulate`); a failure past ``drift_tolerance``, by default the
   rule :func:`~coordspace.verify.simulate.default_drift_tolerance` of the export rate.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from coordspace.exceptions import ModelError
from coordspace.verify.clearance import ClearanceCertificate, certify_clearance
from coordspace.verify.consistency import ConsistencyReport, check_consistency
from coordspace.verify.corners import CornerCheck, check_corners
from coordspace.verify.limits import LimitAudit, audit_limits
from coordspace.verify.plan_file import PlannedMotion, load_plan
from coordspace.verify.simulate import (
    DRIFT_RULE,
    OpenLoopSimulation,
    default_drift_tolerance,
    simulate_open_loop,
)
from coordspace.verify.steps import StepReport, check_steps, step_ranges
from coordspace.verify.tool import tool_name

__all__ = ["VerificationReport", "verify_plan"]

logger = logging.getLogger(__name__)

Progress = Callable[[float, str], None]

#: An excess between samples up to this (relative) is what a coarse export rate costs.
_SMALL_EXCESS = 0.01


@dataclass(frozen=True)
class VerificationReport:
    """The outcome of :func:`verify_plan`.

    Attributes:
        directory: The plan folder.
        scenario_name: The scenario's name.
        robot_names: Robot 1's and robot 2's names.
        duration: Duration of the plan [s].
        samples: Number of samples in the CSV.
        rate_hz: Export rate [Hz].
        consistency: Torques against inverse dynamics, joints against the paths.
        limits: The largest ratio to each kind of limit.
        steps: Each step's mean acceleration and position increment against what the torque
            limits allow, and the step lengths against the export period.
        corners: Each robot at rest at the corners of its path.
        clearance: The clearance certificate.
        drift: The open-loop simulation's drift.
        drift_tolerance: Largest end-effector drift from the path that passes [m], or None
            (drift reported only).
        drift_rule: How ``drift_tolerance`` was set (the rule of the export rate, or given).
        seconds: Wall time of the verification [s].
        tools: What each robot's tool is called in messages (``end effector``, ``TCP``).
    """

    directory: Path
    scenario_name: str
    robot_names: tuple[str, str]
    duration: float
    samples: int
    rate_hz: float
    consistency: ConsistencyReport
    limits: LimitAudit
    steps: StepReport
    corners: CornerCheck
    clearance: ClearanceCertificate
    drift: OpenLoopSimulation
    drift_tolerance: float | None
    drift_rule: str
    seconds: float
    tools: tuple[str, str] = ("end effector", "end effector")

    @property
    def drift_passed(self) -> bool:
        """Whether the drift is within ``drift_tolerance`` (always, when that is None)."""
        return self.drift_tolerance is None or all(
            d.max_path_drift <= self.drift_tolerance for d in self.drift.robots)

    @property
    def passed(self) -> bool:
        """Whether every check passes."""
        return (self.consistency.passed and self.limits.passed and self.steps.passed
                and self.corners.passed and self.clearance.passed and self.drift_passed)

    @property
    def reasons(self) -> tuple[str, ...]:
        """One line per failed check (empty when the plan passes)."""
        out = []
        dyn, path = self.consistency.dynamics, self.consistency.path
        if not dyn.passed:
            out.append(f"torque does not match inverse dynamics of (q, q̇, q̈): residual "
                       f"{dyn.value:.3g} of the torque limit at {dyn.where} (tolerance "
                       f"{dyn.tolerance:.3g})")
        if not path.passed:
            out.append(f"path: the {self.tools[path.robot]} of q is {path.value * 1000:.6g} mm "
                       f"from its path at s, {path.where} (tolerance "
                       f"{path.tolerance * 1000:.3g} mm)")
        turn = self.consistency.orientation
        if turn is not None and not turn.passed:
            out.append(f"orientation: the TCP of q is turned {turn.value:.6g} rad "
                       f"({math.degrees(turn.value):.4g}°) from its path's orientation at s, "
                       f"{turn.where} (tolerance {turn.tolerance:.3g} rad)")
        if not self.consistency.completes_task:
            out.append(f"task: the motion runs from s = {self.consistency.start_s} to "
                       f"{self.consistency.end_s}, not from (0, 0) to (1, 1)")
        lim = self.limits
        for r in lim.violations:
            if r.sample_ratio > 1 + lim.tolerance:
                place = f"at the samples (ratio {r.sample_ratio:.6g}, tolerance {lim.tolerance:g})"
            else:
                advice = ("; export at a higher rate" if r.between_ratio <= 1 + _SMALL_EXCESS
                          else "")
                place = (f"between samples (ratio {r.between_ratio:.6g} on the interpolated "
                         f"motion, tolerance {lim.interpolation_tolerance:g}{advice})")
            out.append(f"{r.kind.replace('_', ' ')} limit exceeded {place}: largest ratio "
                       f"{r.ratio:.6g} at {r.where}, t = {r.t:.6f} s")
        steps = self.steps
        out += [c.reason() for c in (steps.dynamics, steps.kinematics, steps.sampling)
                if not c.passed]
        out += self.corners.reasons()
        if not self.clearance.passed:
            out.append(self.clearance.reason(self.robot_names))
        if not self.drift_passed:
            for r, d in enumerate(self.drift.robots, start=1):
                if d.max_path_drift > self.drift_tolerance:  # type: ignore[operator]
                    out.append(f"drift: robot {r} ({d.robot})'s open-loop {self.tools[r - 1]} "
                               "leaves "
                               f"its path by {d.max_path_drift * 1000:.4g} mm at t = "
                               f"{d.time_of_max_path_drift:.6f} s (tolerance "
                               f"{self.drift_tolerance * 1000:.4g} mm, "  # type: ignore[operator]
                               f"{self.drift_rule})")
        return tuple(out)

    def lines(self) -> list[str]:
        """The report as lines of text, for printing."""
        c, lim, cl, sim = self.consistency, self.limits, self.clearance, self.drift
        verdict = "passed" if self.passed else "FAILED"
        out = [
            f"verification of {self.directory} ({self.scenario_name}): {verdict}",
            f"  plan: {self.duration:.6f} s, {self.samples} samples at {self.rate_hz:g} Hz; "
            f"checked in {self.seconds:.2f} s",
            f"  dynamics: |τ − inverse dynamics| ≤ {c.dynamics.value:.3g} of the torque limit "
            f"({c.dynamics.where})",
            f"  path: |FK(q) − G(s)| ≤ {c.path.value * 1000:.3g} mm ({c.path.where}); "
            f"s from {c.start_s} to {c.end_s}",
        ]
        if c.orientation is not None:
            out.append(f"  orientation: ∠(R(q), R(s)) ≤ {c.orientation.value:.3g} rad "
                       f"({c.orientation.where})")
        out += [
            f"  limits ({lim.instants} instants per robot; tolerance {lim.tolerance:g} at the "
            f"samples, {lim.interpolation_tolerance:g} between):",
        ]
        out += [f"    {r.describe()}" for r in lim.ratios]
        steps = self.steps
        out += [f"  {c.describe()}" for c in (steps.dynamics, steps.kinematics, steps.sampling)]
        out.append(f"  {self.corners.describe()}")
        a, b = cl.interval_of_lower_bound
        out.append(f"  clearance: ≥ {cl.lower_bound * 1000:.3f} mm guaranteed (between t = "
                   f"{a:.6f} and {b:.6f} s), smallest sampled {cl.sampled_minimum * 1000:.3f} "
                   f"mm at t = {cl.time_of_sampled_minimum:.6f} s; safety margin "
                   f"{cl.safety_margin * 1000:g} mm")
        gate = ("reported only" if self.drift_tolerance is None else
                f"tolerance {self.drift_tolerance * 1000:.4g} mm from the path, {self.drift_rule}")
        out.append(f"  open-loop drift ({sim.method}, rtol {sim.rtol:g}, atol {sim.atol:g}, "
                   f"torque linear between samples but at its jumps, {sim.seconds:.2f} s; "
                   f"{gate}):")
        for r, d in enumerate(sim.robots, start=1):
            out.append(f"    robot {r} ({d.robot}): from the path ≤ {d.max_path_drift * 1000:.4g} "
                       f"mm ({d.end_path_drift * 1000:.4g} mm at the end); from the plan ≤ "
                       f"{d.max_tracking_drift * 1000:.4g} mm ({d.end_tracking_drift * 1000:.4g}"
                       " mm at the end)" + ("" if d.rotation_tracking is None else
                                            f", TCP rotation ≤ {d.max_rotation_tracking:.3g} "
                                            "rad"))
        out += [f"  FAILED: {reason}" for reason in self.reasons]
        return out


def verify_plan(
    directory: str | Path,
    *,
    progress: Progress | None = None,
    tolerance: float = 1e-6,
    interpolation_tolerance: float = 1e-3,
    path_tolerance: float = 1e-6,
    orientation_tolerance: float = 1e-6,
    per_interval: int = 16,
    drift_tolerance: float | str | None = "auto",
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    require_manifest: bool = False,
) -> VerificationReport:
    """Re-check the plan in ``directory`` against its scenario.

    Args:
        directory: A folder written by ``coordspace plan``.
        progress: Called as ``progress(fraction, message)``, fraction in [0, 1], during the
            long steps.
        tolerance: Relative tolerance of the limits at the samples and of the torques
            against inverse dynamics.
        interpolation_tolerance: Relative tolerance of the limits between samples.
        path_tolerance: Largest distance of the planned tool from its path point [m].
        orientation_tolerance: Largest angle of the planned TCP's rotation from its path's
            [rad] (6-joint arms from URDF).
        per_interval: Instants per sample interval in the limit audit.
        drift_tolerance: Largest open-loop drift from the path that passes [m]; ``"auto"``
            (default): :func:`~coordspace.verify.simulate.default_drift_tolerance` of the
            export rate; None: the drift is reported only.
        method: solve_ivp method of the simulation.
        rtol: Relative tolerance of the simulation.
        atol: Absolute tolerance of the simulation.
        require_manifest: Refuse a folder whose ``manifest.json`` is missing or does not
            match its files (not the output of one run); False for a folder made by hand.

    Returns:
        The report; ``report.passed`` tells whether the plan holds, ``report.reasons`` why not.

    Raises:
        PlanFileError: The folder, its CSV or summary is missing or malformed.
        FolderError: ``require_manifest`` and the folder is not the output of one run.
        ScenarioError: Its scenario.yaml is invalid.
        SimulationError: The open-loop simulation failed.
        ModelError: ``drift_tolerance`` is neither ``"auto"``, None nor a number > 0.
    """
    start = time.perf_counter()
    _check_drift_tolerance(drift_tolerance)
    step = _clamped(progress)
    step(0.0, "reading the plan")
    motion = load_plan(directory, require_manifest=require_manifest)
    logger.info("read %s: %d samples over %.6g s", directory, motion.n_samples, motion.duration)
    checks = _static_checks(motion, step, tolerance, interpolation_tolerance,
                            (path_tolerance, orientation_tolerance), per_interval)
    drift = simulate_open_loop(
        motion, method=method, rtol=rtol, atol=atol,
        progress=lambda f, m: step(0.1 + 0.9 * f, m))
    step(1.0, "done")
    tolerance_m, rule = _drift_gate(drift_tolerance, motion.rate_hz)
    return VerificationReport(
        Path(directory), motion.scenario.name, (motion.robots[0].name, motion.robots[1].name),
        motion.duration, motion.n_samples, motion.rate_hz, *checks, drift, tolerance_m, rule,
        time.perf_counter() - start, tuple(tool_name(arm) for arm in motion.scenario.arms))


def _clamped(progress: Progress | None) -> Progress:
    """``progress`` with the fraction clamped to [0, 1] (a no-op for None)."""

    def step(fraction: float, message: str) -> None:
        if progress is not None:
            progress(min(max(fraction, 0.0), 1.0), message)

    return step


class _StaticChecks(NamedTuple):
    """The checks of a plan before its simulation, in :class:`VerificationReport`'s order."""

    consistency: ConsistencyReport
    limits: LimitAudit
    steps: StepReport
    corners: CornerCheck
    clearance: ClearanceCertificate


def _static_checks(motion: PlannedMotion, step: Progress, tolerance: float,
                   interpolation_tolerance: float, path_tolerances: tuple[float, float],
                   per_interval: int) -> _StaticChecks:
    """Checks 1–5 of the module notes (all but the drift), reported to ``step`` up to 0.08.

    ``path_tolerances``: the position [m] and orientation [rad] tolerances of the paths.
    """
    step(0.02, "checking torques against inverse dynamics")
    consistency = check_consistency(motion, tolerance=tolerance,
                                    path_tolerance=path_tolerances[0],
                                    orientation_tolerance=path_tolerances[1])
    step(0.04, "auditing the limits")
    limits = audit_limits(motion, tolerance=tolerance,
                          interpolation_tolerance=interpolation_tolerance,
                          per_interval=per_interval)
    step(0.06, "checking every step and the corners")
    ranges = step_ranges(motion)
    steps = check_steps(motion, ranges)
    corners = check_corners(motion, ranges)
    step(0.08, "certifying the clearance")
    clearance = certify_clearance(motion)
    logger.info("clearance ≥ %.6g m guaranteed; limits: largest ratio %.9g", clearance.lower_bound,
                limits.max_ratio)
    return _StaticChecks(consistency, limits, steps, corners, clearance)


def _drift_gate(drift_tolerance: float | str | None, rate_hz: float) -> tuple[float | None, str]:
    """The drift tolerance [m] (None: reported only) and how it was set, from the option."""
    if drift_tolerance == "auto":
        return default_drift_tolerance(rate_hz), DRIFT_RULE
    if drift_tolerance is None:
        return None, "reported only"
    return float(drift_tolerance), "given"


def _check_drift_tolerance(value: object) -> None:
    if value is None or value == "auto":
        return
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not math.isfinite(value) or value <= 0):
        raise ModelError("drift_tolerance", value,
                         "must be 'auto' (the rule of the export rate), None (report only) "
                         "or a number > 0 [m]")
