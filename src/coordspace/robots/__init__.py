"""Planar arm models: geometry, kinematics, inverse kinematics, dynamics, limits, presets."""

from coordspace.robots.arm import Elbow, Link, PlanarArm
from coordspace.robots.presets import scara

__all__ = ["Elbow", "Link", "PlanarArm", "scara"]
