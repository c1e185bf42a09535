"""Independent verification of an exported plan folder (``coordspace verify DIR``).

It sits in the io layer: it reads the folder's files and uses the robot models, the paths and
the geometry kernels, never the planner (timing, cspace, planning). ``docs/verification.md``
describes every check and its tolerance.
"""

from coordspace.verify.clearance import ClearanceCertificate, certify_clearance
from coordspace.verify.consistency import ConsistencyReport, Residual, check_consistency
from coordspace.verify.corners import CornerCheck, CornerVisit, check_corners
from coordspace.verify.interpolation import DenseMotion, dense_motion
from coordspace.verify.limits import LIMIT_KINDS, LimitAudit, LimitRatio, audit_limits
from coordspace.verify.path_distance import distance_to_path
from coordspace.verify.plan_file import (
    PlanFileError,
    PlannedMotion,
    RobotMotion,
    load_plan,
    read_trajectory_csv,
)
from coordspace.verify.report import VerificationReport, verify_plan
from coordspace.verify.simulate import (
    DRIFT_RULE,
    DriftResult,
    OpenLoopSimulation,
    SimulationError,
    default_drift_tolerance,
    simulate_open_loop,
)
from coordspace.verify.steps import (
    SamplingCheck,
    StepCheck,
    StepRanges,
    StepReport,
    acceleration_range,
    check_sampling,
    check_steps,
    step_ranges,
)
from coordspace.verify.torque_model import StepTorque, step_torques

__all__ = [
    "DRIFT_RULE",
    "LIMIT_KINDS",
    "ClearanceCertificate",
    "ConsistencyReport",
    "CornerCheck",
    "CornerVisit",
    "DenseMotion",
    "DriftResult",
    "LimitAudit",
    "LimitRatio",
    "OpenLoopSimulation",
    "PlanFileError",
    "PlannedMotion",
    "Residual",
    "RobotMotion",
    "SamplingCheck",
    "SimulationError",
    "StepCheck",
    "StepRanges",
    "StepReport",
    "StepTorque",
    "VerificationReport",
    "acceleration_range",
    "audit_limits",
    "certify_clearance",
    "check_consistency",
    "check_corners",
    "check_sampling",
    "check_steps",
    "default_drift_tolerance",
    "dense_motion",
    "distance_to_path",
    "load_plan",
    "read_trajectory_csv",
    "simulate_open_loop",
    "step_ranges",
    "step_torques",
    "verify_plan",
]
