"""coordspace: collision-free, minimum-time coordination of two robot arms on fixed paths.

The public API is flat: ``from coordspace import PlanarArm, CartesianPath, load_scenario``.
"""

from coordspace._version import __version__
from coordspace.cspace import CoordinationSpace, clearance_along, map_coordination_space
from coordspace.curves import CoordinationCurve, Curve, as_curve
from coordspace.exceptions import (
    CoordspaceError,
    CurveCollisionError,
    CurveError,
    EndpointCollisionError,
    JointLimitError,
    ModelError,
    NoCoordinationError,
    PathError,
    ScenarioError,
    SingularityError,
    UnreachableError,
)
from coordspace.io import demo_scenario_path, load_scenario, scenario_from_dict
from coordspace.paths import (
    Arc,
    ArmPath,
    CartesianPath,
    JointLimitViolation,
    JointPath,
    JointPathSample,
    JointSpacePath,
    Line,
    PathSample,
)
from coordspace.planning import PlanResult, plan
from coordspace.robots import Link, PlanarArm, scara
from coordspace.scenario import Coordination, RobotTask, Scenario
from coordspace.study import Study, StudyResult, load_study, run_study
from coordspace.timing import InfeasibleError, Trajectory, time_scale
from coordspace.verify import verify_plan
from coordspace.workflow import PlanOutcome, plan_scenario

__all__ = [
    "Arc",
    "ArmPath",
    "CartesianPath",
    "Coordination",
    "CoordinationCurve",
    "CoordinationSpace",
    "CoordspaceError",
    "Curve",
    "CurveCollisionError",
    "CurveError",
    "EndpointCollisionError",
    "InfeasibleError",
    "JointLimitError",
    "JointLimitViolation",
    "JointPath",
    "JointPathSample",
    "JointSpacePath",
    "Line",
    "Link",
    "ModelError",
    "NoCoordinationError",
    "PathError",
    "PathSample",
    "PlanOutcome",
    "PlanResult",
    "PlanarArm",
    "RobotTask",
    "Scenario",
    "ScenarioError",
    "SingularityError",
    "Study",
    "StudyResult",
    "Trajectory",
    "UnreachableError",
    "__version__",
    "as_curve",
    "clearance_along",
    "demo_scenario_path",
    "load_scenario",
    "load_study",
    "map_coordination_space",
    "plan",
    "plan_scenario",
    "run_study",
    "scara",
    "scenario_from_dict",
    "time_scale",
    "verify_plan",
]
