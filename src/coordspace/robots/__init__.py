"""Arm models: planar arms and serial arms from URDF.

Planar arms: geometry, kinematics, inverse kinematics, dynamics, limits, presets. Serial
arms from URDF through pinocchio: :class:`UrdfArm` and the bundled models, imported on
first use (``coordspace.robots.UrdfArm``) so that planar work does not load pinocchio.
"""

from coordspace.robots.arm import Elbow, Link, PlanarArm
from coordspace.robots.presets import scara

__all__ = ["Capsule", "Elbow", "Link", "PlanarArm", "UrdfArm", "bundled_models", "load_model",
           "scara"]

_LAZY = {"UrdfArm": "coordspace.robots.urdf", "Capsule": "coordspace.robots.capsules",
         "bundled_models": "coordspace.robots.models", "load_model": "coordspace.robots.models"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'coordspace.robots' has no attribute {name!r}")
