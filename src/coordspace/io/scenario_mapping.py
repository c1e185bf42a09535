"""A scenario back as the mapping of a scenario file: the inverse of ``scenario_from_dict``.

For the features :mod:`coordspace.scenes` uses (planar arms without gravity or friction,
paths of lines and arcs); anything else is refused with a :class:`ModelError` rather than
written wrong.
"""

from __future__ import annotations

import math

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.pieces import Arc
from coordspace.scenario import Scenario

__all__ = ["scenario_mapping"]


def _pairs(values) -> list | None:
    return None if values is None else [[float(lo), float(hi)] for lo, hi in values]


def _path_mapping(path: CartesianPath) -> dict:
    """A path of lines and arcs as the scenario file's ``start`` and ``moves``."""
    moves = []
    for piece in path.pieces:
        if isinstance(piece, Arc):
            mid = piece.start_angle + piece.sweep / 2
            via = [piece.center[0] + piece.radius * math.cos(mid),
                   piece.center[1] + piece.radius * math.sin(mid)]
            moves.append({"arc": {"via": via, "to": [float(v) for v in piece.end]}})
        else:
            moves.append({"line": [float(v) for v in piece.end]})
    return {"start": [float(v) for v in path.pieces[0].start], "moves": moves}


def scenario_mapping(scenario: Scenario) -> dict:
    """A scenario as the mapping of a scenario file (``yaml.safe_dump`` writes it).

    Covers what :mod:`coordspace.scenes` draws: planar arms without gravity or friction,
    with torque, joint-velocity and joint limits, paths of lines and arcs (each arc through
    its mid-point), path-speed limits and the safety margin; ``coordination: {curve:
    auto}``.
    Loading it (:func:`~coordspace.io.scenario_from_dict`) gives the scenario again (the
    arcs to rounding).

    Raises:
        ModelError: The scenario uses a feature this does not write (gravity, friction,
            acceleration limits, a motor's torque–speed line, blends).
    """
    robots = []
    for k, task in enumerate(scenario.robots):
        arm = task.arm
        extra = [name for name in ("joint_acceleration_limits", "no_load_speeds")
                 if getattr(arm, name) is not None]
        extra += [name for name in ("viscous_friction", "coulomb_friction")
                  if getattr(arm, name) is not None
                  and np.any(np.asarray(getattr(arm, name), dtype=float) != 0)]
        if arm.gravity or extra:
            raise ModelError(f"robots[{k}]", extra or ["gravity"],
                             "must be a scene's arm: no gravity, friction, acceleration "
                             "limits or torque-speed line")
        if not isinstance(task.path, CartesianPath):
            raise ModelError(f"robots[{k}].path", type(task.path).__name__,
                             "must be a CartesianPath of lines and arcs (no blends)")
        robots.append({
            "name": arm.name, "base": [float(v) for v in arm.base],
            "base_angle": float(arm.base_angle), "elbow": arm.elbow,
            "links": [{"length": ln.length, "mass": ln.mass, "com": ln.com,
                       "inertia": ln.inertia, "radius": ln.radius} for ln in arm.links],
            "torque_limits": _pairs(arm.torque_limits),
            "joint_velocity_limits": _pairs(arm.joint_velocity_limits),
            "joint_limits": _pairs(arm.joint_limits),
            "path_speed_limit": float(task.path_speed_limit),
            "path": _path_mapping(task.path),
        })
    return {"name": scenario.name, "gravity": 0.0,
            "safety_margin": float(scenario.safety_margin), "robots": robots,
            "coordination": {"curve": "auto"}}
