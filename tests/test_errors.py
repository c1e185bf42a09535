"""One error hierarchy: every error class in coordspace.exceptions, each carrying its values."""

from __future__ import annotations

import ast
import builtins
from pathlib import Path

import numpy as np
import pytest

from coordspace import exceptions
from coordspace.exceptions import (
    CoordspaceError,
    DelayError,
    ModelError,
    PlanningError,
)
from coordspace.geometry.intersection import intersection_indices
from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.robots import scara
from coordspace.robots.ik import inverse_kinematics
from coordspace.robots.kinematics import joint_points
from coordspace.verify.limits import LimitAudit

SRC = Path(exceptions.__file__).parent

# Exception classes that may live outside exceptions.py, and why.
ALLOWED = {
    # control flow of one phase's integration (the step arrays are full: grow them and
    # integrate the phase again), caught by integration._solve_phase, never escapes
    ("timing/integration_phase.py", "StepArraysFull"),
    # control flow of one scene draw (a rejected draw is drawn again), never escapes
    ("scenes.py", "_Reject"),
    # control flow of one field path's walk (a part that is not there), caught by
    # check_field_path, which raises the ScenarioError; never escapes
    ("study/fieldpath.py", "_NoField"),
    # the CLI's signal handler raises it (a BaseException, so that no handler swallows it)
    ("cli.py", "_Terminated"),
}


def _is_exception_base(node: ast.expr) -> bool:
    name = node.attr if isinstance(node, ast.Attribute) else getattr(node, "id", "")
    builtin = getattr(builtins, name, None)
    if isinstance(builtin, type) and issubclass(builtin, BaseException):
        return True
    return name in exceptions.__all__ or name.endswith(("Error", "Exception"))


def test_every_public_error_derives_from_the_root():
    for name in exceptions.__all__:
        cls = getattr(exceptions, name)
        if isinstance(cls, type):
            assert issubclass(cls, CoordspaceError), name


def test_no_exception_class_is_defined_outside_exceptions_py():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel == "exceptions.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.ClassDef) and any(map(_is_exception_base, node.bases))
                    and (rel, node.name) not in ALLOWED):
                found.append(f"{rel}: {node.name}")
    assert not found, found


@pytest.mark.parametrize("old", [
    ("coordspace.cspace.gl1", "AnalyticMethodError"),
    ("coordspace.cspace.end_links", "RegionGridError"),
    ("coordspace.timing.solution", "InfeasibleError"),
    ("coordspace.viz.movie", "WriterUnavailableError"),
    ("coordspace.verify.simulate", "SimulationError"),
    ("coordspace.verify.plan_file", "PlanFileError"),
])
def test_moved_errors_are_still_importable_from_their_old_modules(old):
    import importlib

    module, name = old
    assert getattr(importlib.import_module(module), name) is getattr(exceptions, name)


def _raised(fn, *args, **kwargs) -> ModelError:
    with pytest.raises(ModelError) as info:
        fn(*args, **kwargs)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, CoordspaceError)
    assert err.field in str(err) and err.expected in str(err)
    return err


def test_argument_errors_of_public_functions_carry_field_value_expected():
    arm = scara()
    err = _raised(inverse_kinematics, arm, np.zeros(3), "positive")
    assert (err.field, err.value) == ("point", (3,))
    err = _raised(joint_points, arm, np.zeros((4, 3)))
    assert err.field == "q" and err.value == (4, 3)
    err = _raised(capsule_distance_pairs, np.zeros((2, 3, 2)), np.zeros(2),
                  np.zeros((3, 3, 2)), np.zeros(2))
    assert err.value == (2, 3)
    err = _raised(capsule_distance_pairs, np.zeros((2, 3, 2)), np.array([0.1, -0.1]),
                  np.zeros((2, 3, 2)), np.zeros(2))
    assert err.field == "radii1"
    err = _raised(intersection_indices, np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)),
                  np.zeros((2, 3)))
    assert err.field == "points"
    err = _raised(LimitAudit((), 1e-6, 1e-3, 0).by_kind, "jerk")
    assert (err.field, err.value) == ("kind", "jerk")


def test_planner_errors_carry_their_values():
    err = DelayError(leader=1, delay=2.5, certified=False)
    assert (err.leader, err.follower, err.delay, err.certified) == (1, 0, 2.5, False)
    assert "robot 1" in str(err) and "robot 2 cannot pass first" in str(err)
    err = PlanningError("planner", "no candidate passes", (("straight s2 = s1", "collides"),))
    assert err.stage == "planner" and err.candidates == (("straight s2 = s1", "collides"),)
    assert str(err) == "planner: no candidate passes (tried: straight s2 = s1: collides)"
