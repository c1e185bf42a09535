"""One default per setting: the values that function signatures and dataclass fields use.

A layer-0 module, like :mod:`coordspace.budget`: it imports nothing from coordspace. Every
default below is written here once; the library's signatures, the scenario's fields and the
command line's help refer to these names.
"""

from __future__ import annotations

__all__ = [
    "ANIMATION_RESOLUTION",
    "EXPORT_RATE_HZ",
    "GRIDPOINTS",
    "MAP_RESOLUTION",
    "PLANNER_RESOLUTION",
]

GRIDPOINTS = 1000
"""Knots of the σ grid of a time scaling (``coordination.gridpoints`` of a scenario)."""

MAP_RESOLUTION = 400
"""Grid points per axis of a coordination-space map drawn or saved (``coordspace map``)."""

PLANNER_RESOLUTION = 150
"""Grid points per axis of the map the planner searches (raised where it cannot decide)."""

ANIMATION_RESOLUTION = 200
"""Grid points per axis of the coordination-space map beside an animation."""

EXPORT_RATE_HZ = 1000.0
"""Sample rate of the exported trajectory (``trajectory.csv``) [Hz]."""
