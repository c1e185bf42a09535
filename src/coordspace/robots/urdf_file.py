"""Reading a URDF file for :class:`~coordspace.robots.urdf.UrdfArm`, and the base pose.

The URDF is parsed and checked before pinocchio sees it: only revolute (and continuous)
joints with fixed joints between them; prismatic, floating, planar and mimic joints are
refused, naming the joint. Continuous joints become revolute ones with placeholder limits,
so that pinocchio models them with one angle. The base pose comes from ``{xyz, rpy}``
(URDF roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll)) or a 4×4 transform.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coordspace.exceptions import ModelError
from coordspace.robots.limits import finite_number

__all__ = ["UNBOUNDED", "UrdfJoint", "base_transform", "read_urdf", "rpy_matrix"]

_REFUSED = {"prismatic": "a prismatic joint", "floating": "a floating joint",
            "planar": "a planar joint"}
#: placeholder position limits handed to pinocchio for continuous joints [rad]
UNBOUNDED = 1e9


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """Rotation matrix R = Rz(yaw) Ry(pitch) Rx(roll) of URDF roll-pitch-yaw [rad], (3, 3)."""
    return np.asarray(pin.rpy.rpyToMatrix(*(float(v) for v in rpy)), dtype=float)


def base_transform(base: object, field: str) -> np.ndarray:
    """The 4×4 world pose of the robot base from ``{xyz, rpy}``, a 4×4 matrix or None."""
    if base is None:
        return np.eye(4)
    if isinstance(base, Mapping):
        extra = set(base) - {"xyz", "rpy"}
        if extra:
            raise ModelError(field, dict(base), "must have only the keys 'xyz' [m] and 'rpy' [rad]")
        parts = []
        for key in ("xyz", "rpy"):
            value = base.get(key, (0.0, 0.0, 0.0))
            if isinstance(value, np.ndarray):
                value = value.tolist()
            if (not isinstance(value, Sequence) or isinstance(value, (str, bytes))
                    or len(value) != 3):
                raise ModelError(f"{field}.{key}", value, "must be three numbers")
            parts.append([finite_number(v, f"{field}.{key}[{i}]") for i, v in enumerate(value)])
        out = np.eye(4)
        out[:3, :3] = rpy_matrix(parts[1])
        out[:3, 3] = parts[0]
        return out
    try:
        mat = np.asarray(base, dtype=float)
    except (TypeError, ValueError):
        mat = None
    if (mat is None or mat.shape != (4, 4) or not np.all(np.isfinite(mat))
            or not np.allclose(mat[3], [0, 0, 0, 1])
            or not np.allclose(mat[:3, :3].T @ mat[:3, :3], np.eye(3), atol=1e-9)
            or np.linalg.det(mat[:3, :3]) < 0):
        raise ModelError(field, base, "must be {xyz: [x, y, z], rpy: [r, p, y]} or a 4x4 "
                                      "homogeneous transform with a rotation block")
    return mat.copy()


class UrdfJoint(NamedTuple):
    """What the URDF says about one actuated joint."""

    name: str
    continuous: bool
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


def _float_attr(elem: ET.Element | None, key: str) -> float | None:
    if elem is None or elem.get(key) is None:
        return None
    try:
        return float(elem.get(key))
    except ValueError:
        return None


def read_urdf(path: Path) -> tuple[str, str, dict[str, UrdfJoint]]:
    """Parse and check a URDF; the XML handed to pinocchio, the robot name and its joints.

    Continuous joints are rewritten as revolute joints with placeholder limits, so that
    pinocchio models them with one angle (not the unit-complex pair of ``continuous``).
    """
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ModelError("urdf", str(path), f"must be a well-formed URDF (XML) file: {exc}") \
            from exc
    if root.tag != "robot":
        raise ModelError("urdf", str(path), f"must have a <robot> root element, has <{root.tag}>")
    robot = root.get("name") or path.stem
    joints: dict[str, UrdfJoint] = {}
    for elem in root.findall("joint"):
        jname, jtype = elem.get("name", "?"), elem.get("type", "?")
        if jtype in _REFUSED:
            raise ModelError(f"{robot}.joints.{jname}", jtype,
                             f"is {_REFUSED[jtype]}: only revolute (or continuous) joints "
                             "are supported, with fixed joints between them")
        if jtype not in ("revolute", "continuous", "fixed"):
            raise ModelError(f"{robot}.joints.{jname}", jtype,
                             "must be of type revolute, continuous or fixed")
        if jtype == "fixed":
            continue
        if elem.find("mimic") is not None:
            raise ModelError(f"{robot}.joints.{jname}", "mimic",
                             "mimic joints are not supported: every joint must be actuated")
        limit = elem.find("limit")
        continuous = jtype == "continuous"
        joints[jname] = UrdfJoint(
            jname, continuous,
            None if continuous else _float_attr(limit, "lower"),
            None if continuous else _float_attr(limit, "upper"),
            _float_attr(limit, "effort"), _float_attr(limit, "velocity"))
        if continuous:
            elem.set("type", "revolute")
            if limit is None:
                limit = ET.SubElement(elem, "limit")
            limit.set("lower", str(-UNBOUNDED))
            limit.set("upper", str(UNBOUNDED))
            for key in ("effort", "velocity"):
                limit.set(key, limit.get(key, "0"))
    if not joints:
        raise ModelError(f"{robot}.joints", [], "must contain at least one revolute joint")
    return ET.tostring(root, encoding="unicode"), robot, joints
