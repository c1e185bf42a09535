"""Which keys a scenario file accepts in each of its mappings, by field path.

:func:`allowed_keys` answers, for the mapping at a field path of a scenario (``()`` for the
top level, ``("robots", 1)`` for a robot, ``("robots", 1, "path")`` for its path...), the
keys that :func:`~coordspace.io.scenario_file.scenario_from_dict` accepts there: planar
robots and arms from URDF (:mod:`coordspace.io.scenario3d`) alike. The key tuples are the
readers' own, imported rather than copied, so that the answer follows the readers.
"""

from __future__ import annotations

from coordspace.io.scenario3d import _BASE_KEYS as _BASE_KEYS_3D
from coordspace.io.scenario3d import _CONFIGURATION_KEYS as _CONFIGURATION_KEYS_3D
from coordspace.io.scenario3d import _ORIENTATION_KEYS as _ORIENTATION_KEYS_3D
from coordspace.io.scenario3d import _PATH_KEYS as _PATH_KEYS_3D
from coordspace.io.scenario3d import ROBOT_KEYS as _ROBOT_KEYS_3D
from coordspace.io.scenario_file import (
    _COORD_KEYS,
    _LINK_KEYS,
    _PATH_KEYS,
    _ROBOT_KEYS,
    _TOP_KEYS,
    _is_3d,
)

__all__ = ["allowed_keys"]

#: The one key of a path move, ``{line: [...]}`` or ``{arc: {via, to}}`` (both readers).
_MOVE_KEYS = ("line", "arc")
#: The keys of an arc move.
_ARC_KEYS = ("via", "to")
#: The keys of one capsule record (:func:`coordspace.robots.capsules.capsules_from_records`).
_CAPSULE_KEYS = ("link", "a", "b", "radius")


def _robot_mapping(rest: tuple, three_d: bool) -> tuple[str, ...] | None:
    """The keys of the mapping at ``robots[i]`` + ``rest``."""
    if not rest:
        return _ROBOT_KEYS_3D if three_d else _ROBOT_KEYS
    head, tail = rest[0], rest[1:]
    if head == "path":
        return _path_mapping(tail, three_d)
    if three_d:
        table = {("base",): _BASE_KEYS_3D, ("configuration",): _CONFIGURATION_KEYS_3D}
        if rest in table:
            return table[rest]
        if head == "capsules" and len(rest) == 2 and isinstance(rest[1], int):
            return _CAPSULE_KEYS
        return None
    if head == "links" and len(rest) == 2 and isinstance(rest[1], int):
        return _LINK_KEYS
    return None


def _path_mapping(rest: tuple, three_d: bool) -> tuple[str, ...] | None:
    """The keys of the mapping at ``robots[i].path`` + ``rest``."""
    if not rest:
        return _PATH_KEYS_3D if three_d else _PATH_KEYS
    if three_d and rest == ("orientation",):
        return _ORIENTATION_KEYS_3D
    if rest[0] == "moves" and len(rest) >= 2 and isinstance(rest[1], int):
        if len(rest) == 2:
            return _MOVE_KEYS
        if rest[2:] == ("arc",):
            return _ARC_KEYS
    return None


def allowed_keys(keys_so_far: tuple, scenario: dict) -> tuple[str, ...] | None:
    """The keys the scenario reader accepts in the mapping at a field path.

    Args:
        keys_so_far: The field path of the mapping, as keys and list indices, e.g.
            ``()`` (the top level), ``("robots", 1)`` or ``("robots", 1, "path")``.
        scenario: The whole scenario mapping (whether its robots are planar or from URDF
            decides the keys of a robot's mappings).

    Returns:
        The accepted keys, in the reader's order; None where the path names no mapping of
        the schema (a list, a number, a key the reader does not know) or where the
        schema does not fix its keys.
    """
    keys = tuple(keys_so_far)
    if not keys:
        return _TOP_KEYS
    if keys == ("coordination",):
        return _COORD_KEYS
    if keys[0] == "robots" and len(keys) >= 2 and isinstance(keys[1], int):
        robots = scenario.get("robots") if isinstance(scenario, dict) else None
        three_d = isinstance(robots, list) and _is_3d(robots)
        return _robot_mapping(keys[2:], three_d)
    return None
