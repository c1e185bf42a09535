"""coordspace: collision-free, minimum-time coordination of two robot arms on fixed paths.

The public API is flat: ``from coordspace import PlanarArm, CartesianPath, load_scenario``.
"""

from coordspace.exceptions import (
    CoordspaceError,
    JointLimitError,
    ModelError,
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
from coordspace.robots import Link, PlanarArm, scara
from coordspace.scenario import Coordination, RobotTask, Scenario

__version__ = "0.1.0"

__all__ = [
    "Arc",
    "ArmPath",
    "CartesianPath",
    "Coordination",
    "CoordspaceError",
    "JointLimitError",
    "JointLimitViolation",
    "JointPath",
    "JointPathSample",
    "JointSpacePath",
    "Line",
    "Link",
    "ModelError",
    "PathError",
    "PathSample",
    "PlanarArm",
    "RobotTask",
    "Scenario",
    "ScenarioError",
    "SingularityError",
    "UnreachableError",
    "__version__",
    "demo_scenario_path",
    "load_scenario",
    "scara",
    "scenario_from_dict",
]
