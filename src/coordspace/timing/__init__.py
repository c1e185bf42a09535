"""Coordination curves and time scaling along them."""

from coordspace.curves import CoordinationCurve, CurveSample
from coordspace.timing.audit import AuditReport, ConstraintRatios, SaturationReport
from coordspace.timing.constraints import LinearConstraints, linear_constraints
from coordspace.timing.solution import InfeasibleError, PhaseSolution, SolutionInfo, SwitchingPoint
from coordspace.timing.system import CoupledSystem, SystemLimits, SystemSample
from coordspace.timing.timescale import METHODS, time_scale, timing_grid
from coordspace.timing.trajectory import RobotMotion, Trajectory, TrajectorySample

__all__ = [
    "METHODS",
    "AuditReport",
    "ConstraintRatios",
    "CoordinationCurve",
    "CoupledSystem",
    "CurveSample",
    "InfeasibleError",
    "LinearConstraints",
    "PhaseSolution",
    "RobotMotion",
    "SaturationReport",
    "SolutionInfo",
    "SwitchingPoint",
    "SystemLimits",
    "SystemSample",
    "Trajectory",
    "TrajectorySample",
    "linear_constraints",
    "time_scale",
    "timing_grid",
]
