"""Collision capsules attached to the link frames of a 3-D arm.

A :class:`Capsule` is a segment a–b fixed in one frame of the robot (a link, or any frame the
URDF defines) and a radius: the set of points within ``radius`` of the segment. Capsules are
the robot's collision geometry for robot-versus-robot distance only; self-collision (one
robot's capsules against each other, adjacent links included) is out of scope.

Sidecar files (``<model>.capsules.yaml``) list capsules as mappings
``{link: <frame>, a: [x, y, z], b: [x, y, z], radius: r}`` in metres.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.robots.limits import finite_number

__all__ = ["Capsule", "capsules_from_records"]


def _point(value: object, field: str) -> tuple[float, float, float]:
    """A point [x, y, z] [m] as three floats; :class:`ModelError` otherwise."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if (not isinstance(value, Sequence) or isinstance(value, (str, bytes))
            or len(value) != 3):
        raise ModelError(field, value, "must be a point [x, y, z] in metres")
    x, y, z = (finite_number(v, f"{field}[{i}]") for i, v in enumerate(value))
    return x, y, z


@dataclass(frozen=True)
class Capsule:
    """A segment a–b in one frame of the robot, swept by a sphere.

    Attributes:
        frame: Name of the frame (URDF link) the capsule is fixed in.
        a: First end of the segment in that frame [m], shape (3,).
        b: Second end [m], shape (3,) (a == b gives a sphere).
        radius: Radius [m], ≥ 0.
    """

    frame: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        if not isinstance(self.frame, str) or not self.frame:
            raise ModelError("capsule.link", self.frame, "must be a frame (link) name")
        object.__setattr__(self, "a", _point(self.a, f"capsule({self.frame}).a"))
        object.__setattr__(self, "b", _point(self.b, f"capsule({self.frame}).b"))
        radius = finite_number(self.radius, f"capsule({self.frame}).radius")
        if radius < 0:
            raise ModelError(f"capsule({self.frame}).radius", self.radius, "must be ≥ 0 [m]")
        object.__setattr__(self, "radius", radius)


def capsules_from_records(records: object, where: str) -> tuple[Capsule, ...]:
    """Capsules from a list of ``{link, a, b, radius}`` mappings (a sidecar or a scenario).

    Args:
        records: The list as read from YAML.
        where: Name of the source used in messages, e.g. ``ur5e.capsules.yaml``.

    Returns:
        The capsules, in the order given.

    Raises:
        ModelError: Not a list, a record that is not a mapping, a missing or unknown key,
            a bad point or radius.
    """
    if not isinstance(records, Sequence) or isinstance(records, (str, bytes)):
        raise ModelError(where, records, "must be a list of {link, a, b, radius} capsules")
    keys = {"link", "a", "b", "radius"}
    out = []
    for i, rec in enumerate(records):
        field = f"{where}[{i}]"
        if not isinstance(rec, Mapping):
            raise ModelError(field, rec, "must be a mapping {link, a, b, radius}")
        missing, extra = keys - set(rec), set(rec) - keys
        if missing or extra:
            raise ModelError(field, dict(rec),
                             f"must have exactly the keys {sorted(keys)}"
                             + (f"; missing {sorted(missing)}" if missing else "")
                             + (f"; unknown {sorted(map(str, extra))}" if extra else ""))
        try:
            out.append(Capsule(rec["link"], rec["a"], rec["b"], rec["radius"]))
        except ModelError as exc:
            raise ModelError(f"{field}.{exc.field.split('.')[-1]}", exc.value,
                             exc.expected) from exc
    return tuple(out)
