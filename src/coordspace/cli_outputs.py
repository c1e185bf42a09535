"""Deprecated: the workflow's functions under their old names (removed in the next release).

Use :mod:`coordspace.workflow` (``plan_along``, ``write_plan_files``) and
:mod:`coordspace.text`.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["plan_along", "write_plan_outputs"]


def plan_along(scenario, curve, method: str, gridpoints: int):
    """Deprecated: :func:`coordspace.workflow.plan_along`, as a 4-tuple."""
    from coordspace.workflow import plan_along

    o = plan_along(scenario, curve, method, gridpoints)
    return o.trajectory, o.audit, o.saturation, o.clearance


def write_plan_outputs(trajectory, audit, saturation, clearance, out: Path, rate: float):
    """Deprecated: :func:`coordspace.workflow.write_plan_files` (no scenario, no manifest)."""
    from coordspace.workflow import PlanOutcome, write_plan_files

    outcome = PlanOutcome(None, trajectory, audit, saturation, clearance)
    return write_plan_files(outcome, out, rate=rate)
