"""Cartesian paths (lines, arcs, corner blends) by normalised arc length, and joint paths."""

from coordspace.paths.blends import Blend, BlendedPath, KeptCorner, blend_corners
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
    "Blend",
    "BlendedPath",
    "CartesianPath",
    "JointLimitViolation",
    "JointPath",
    "JointPathSample",
    "JointSpacePath",
    "KeptCorner",
    "Line",
    "PathSample",
    "blend_corners",
]
