"""The flat public API: sorted, complete, importable, versioned like the package."""

from __future__ import annotations

from importlib import metadata

import coordspace


def test_all_is_sorted_and_every_name_exists():
    names = coordspace.__all__
    assert names == sorted(names)
    for name in names:
        assert hasattr(coordspace, name), name


def test_version_matches_the_installed_distribution():
    assert coordspace.__version__ == metadata.version("coordspace")


def test_the_main_steps_are_at_the_top_level():
    for name in ("load_scenario", "map_coordination_space", "clearance_along",
                 "CoordinationCurve", "time_scale", "plan", "verify_plan"):
        assert callable(getattr(coordspace, name))
