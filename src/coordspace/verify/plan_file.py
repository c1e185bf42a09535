"""The plan folder's reader, as the verifier uses it: :mod:`coordspace.io.plan_reader`."""

from coordspace.io.plan_reader import (
    PlanFileError,
    PlannedMotion,
    RobotMotion,
    load_plan,
    read_trajectory_csv,
)

__all__ = ["PlanFileError", "PlannedMotion", "RobotMotion", "load_plan", "read_trajectory_csv"]
