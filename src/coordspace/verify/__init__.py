"""Independent verification of an exported plan folder (``coordspace verify DIR``).

It sits in the io layer: it reads the folder's files and uses the robot models, the paths and
the geometry kernels, never the planner (timing, cspace, planning).
"""

from coordspace.verify.clearance import ClearanceCertificate, certify_clearance
from coordspace.verify.consistency import ConsistencyReport, Residual, check_consistency
from coordspace.verify.interpolation import DenseMotion, dense_motion
from coordspace.verify.limits import LIMIT_KINDS, LimitAudit, LimitRatio, audit_limits
from coordspace.verify.path_distance import distance_to_path
from coordspace.verify.plan_file import (
    PlanFileError,
    PlannedMotion,
    RobotSamples,
    load_plan,
    read_trajectory_csv,
)
from coordspace.verify.report import VerificationReport, verify_plan
from coordspace.verify.simulate import (
    DriftResult,
    OpenLoopSimulation,
    SimulationError,
    simulate_open_loop,
)

__all__ = [
    "LIMIT_KINDS",
    "ClearanceCertificate",
    "ConsistencyReport",
    "DenseMotion",
    "DriftResult",
    "LimitAudit",
    "LimitRatio",
    "OpenLoopSimulation",
    "PlanFileError",
    "PlannedMotion",
    "Residual",
    "RobotSamples",
    "SimulationError",
    "VerificationReport",
    "audit_limits",
    "certify_clearance",
    "check_consistency",
    "dense_motion",
    "distance_to_path",
    "load_plan",
    "read_trajectory_csv",
    "simulate_open_loop",
    "verify_plan",
]
