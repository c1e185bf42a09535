"""Cartesian paths (lines, arcs) by normalised arc length, and joint paths of one arm."""

from coordspace.paths.cartesian import CartesianPath, PathSample
from coordspace.paths.joint import (
    ArmPath,
    JointLimitViolation,
    JointPath,
    JointPathSample,
    JointSpacePath,
)
from coordspace.paths.pieces import Arc, Line

__all__ = [
    "Arc",
    "ArmPath",
    "CartesianPath",
    "JointLimitViolation",
    "JointPath",
    "JointPathSample",
    "JointSpacePath",
    "Line",
    "PathSample",
]
