"""Planning: the solo lower bound, baselines and the minimum-makespan planner."""

from coordspace.planning.baselines import diagram_path
from coordspace.planning.coupled import CoupledMotion, coupled_motion
from coordspace.planning.delay import LeastDelay, least_delay
from coordspace.planning.motion import MotionCurve, exact_trajectory
from coordspace.planning.planner import ComparisonRow, PlanCandidate, PlanResult, plan
from coordspace.planning.solo import (
    SoloCurve,
    SoloMotion,
    solo_durations,
    solo_motions,
    solo_velocity_limits,
)

__all__ = [
    "ComparisonRow",
    "CoupledMotion",
    "LeastDelay",
    "MotionCurve",
    "PlanCandidate",
    "PlanResult",
    "SoloCurve",
    "SoloMotion",
    "coupled_motion",
    "diagram_path",
    "exact_trajectory",
    "least_delay",
    "plan",
    "solo_durations",
    "solo_motions",
    "solo_velocity_limits",
]
