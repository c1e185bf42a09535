"""Cartesian paths (lines, arcs, corner blends) by normalised arc length, and joint paths.

2-D end-effector paths (:class:`CartesianPath`) and 3-D tool paths with orientation
(:class:`Path3D`, :class:`Orientation`); the joint paths of planar arms (:class:`JointPath`)
and of arms from URDF (:class:`~coordspace.paths.joint3d.UrdfArmPath`).
"""

from coordspace.paths.blends import Blend, BlendedPath, KeptCorner, blend_corners
from coordspace.paths.cartesian import CartesianPath, PathSample
from coordspace.paths.joint import (
    ArmPath,
    JointLimitViolation,
    JointPath,
    JointPathSample,
    JointSpacePath,
)
from coordspace.paths.orientation import Orientation
from coordspace.paths.path3d import Arc3D, Line3D, Path3D, PoseSample
from coordspace.paths.pieces import Arc, Line

__all__ = [
    "Arc",
    "Arc3D",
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
    "Line3D",
    "Orientation",
    "Path3D",
    "PathSample",
    "PoseSample",
    "blend_corners",
]
