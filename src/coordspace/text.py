"""Lines of text that describe results (maps, plans), as the CLI and the demo print them."""

from __future__ import annotations

__all__ = ["gl1_line", "map_lines", "plan_lines"]


def map_lines(cmap) -> list[str]:
    """Lines describing a mapped coordination space."""
    head, *rest = cmap.summary()
    return [f"coordination space: {head}"] + [f"  {line}" for line in rest]


def gl1_line(gl1, note: str | None) -> str:
    """The line about the paper's analytic GL1 region (or why it does not apply)."""
    if gl1 is None:
        return f"  GL1 (the paper's analytic method) does not apply: {note}"
    return (f"  GL1 (the paper's analytic method, end links only, d0 = 0): region "
            f"{gl1.area * 100:.2f}% of CS in {gl1.elapsed * 1000:.1f} ms")


def plan_lines(outcome) -> list[str]:
    """Lines describing a planned motion (:class:`~coordspace.workflow.PlanOutcome`)."""
    trajectory, audit = outcome.trajectory, outcome.audit
    saturation, clearance = outcome.saturation, outcome.clearance
    orders = [] if outcome.planned is None else [f"  {line}"
                                                  for line in outcome.planned.order_lines()]
    return [
        f"plan along {trajectory.curve.label}: duration {trajectory.duration:.6f} s "
        f"(method {trajectory.method}, {len(trajectory.t)} knots)",
        f"  clearance along the curve: certified ≥ {clearance.lower_bound * 1000:.4g} mm "
        f"(smallest sampled {clearance.sampled_minimum * 1000:.4g} mm at s1 = "
        f"{clearance.s1:.4f}, s2 = {clearance.s2:.4f})",
        f"  {audit}",
        f"  a torque saturated {saturation.torque_saturated * 100:.1f}% of the time, only a "
        f"velocity limit active {saturation.velocity_limited * 100:.1f}%, neither "
        f"{saturation.neither * 100:.1f}% (the paper's claim: one joint always saturated)"
        + (f"; counted before the uniform slowdown by {saturation.stretch - 1:.2g}, which "
           f"leaves the saturated torques up to {saturation.shortfall:.2g} below their limits"
           if saturation.stretch > 1 else ""),
        *orders,
    ]
