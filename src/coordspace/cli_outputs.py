"""What the command-line interface prints and writes for maps and plans.

The library does the work; these functions turn its results into the lines the CLI prints
and the files it writes (figures, exports, comparison table), so that ``cli.py`` stays a
thin argparse layer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = [
    "MAP_FIGURE_BYTES",
    "gl1_or_none",
    "map_report",
    "plan_along",
    "plan_report",
    "save_figure",
    "write_map_outputs",
    "write_plan_outputs",
]


MAP_FIGURE_BYTES = 160
"""Working memory of the map's figures and map.npz per grid point [bytes] (measured ~150)."""


def save_figure(fig, target: Path) -> Path:
    """Save a matplotlib figure to ``target``, whole or not at all."""
    from coordspace.io.atomic import save_figure as save

    return save(fig, target)


def map_report(cmap) -> list[str]:
    """Lines describing a mapped coordination space, as the CLI prints them."""
    head, *rest = cmap.summary()
    return [f"coordination space: {head}"] + [f"  {line}" for line in rest]


def gl1_or_none(scenario, resolution: int):
    """The paper's analytic GL1 region, or None (with a note) when it does not apply."""
    from coordspace.cspace.gl1 import AnalyticMethodError, gl1_region

    try:
        return gl1_region(scenario, resolution=resolution)
    except AnalyticMethodError as exc:
        print(f"  GL1 (the paper's analytic method) does not apply: {exc}")
        return None


def write_map_outputs(cmap, out: Path, curves: dict, gl1=None) -> list[Path]:
    """cspace.png, dr_space.png, map.npz (and boundary.png with GL1) into ``out``.

    The map's budget (memory and the size of map.npz) was checked before it was computed.
    """
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import atomic_path
    from coordspace.viz.boundary import plot_boundary_curve, plot_gl1_boundaries
    from coordspace.viz.cspace import plot_cspace, plot_dr_space

    dmap, cert = cmap.distance_map, cmap.certificate
    out.mkdir(parents=True, exist_ok=True)
    if cmap.monotone.exists:
        curves = {**curves, "certified free, widest clearance": cmap.monotone.points}
    fig, ax = plt.subplots(figsize=(6, 5.5))
    plot_cspace(dmap, ax=ax, curves=curves, certificate=cert, names=cmap.space.names)
    title, labels = ax.get_title(), (ax.get_xlabel(), ax.get_ylabel())
    if gl1 is not None:
        plot_gl1_boundaries(gl1, ax=ax, show_region=False, active_only=True, legend=False)
        title += "\nthin dashed: the paper's GL1 boundaries (end links, d0 = 0)"
    ax.set_title(title, fontsize=8)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    written = [save_figure(fig, out / "cspace.png")]
    plt.close(fig)
    if gl1 is not None and gl1.boundary_curves:
        # a boundary that bounds something: one with points inside its sub-square
        curve = next((c for c in gl1.boundary_curves if np.isfinite(c.points()).any()),
                     gl1.boundary_curves[0])
        fig, ax = plt.subplots(figsize=(5.5, 4.5))
        plot_boundary_curve(curve, ax=ax)
        written.append(save_figure(fig, out / "boundary.png"))
        plt.close(fig)
    fig = plt.figure(figsize=(7, 5.5))
    plot_dr_space(dmap, ax=fig.add_subplot(projection="3d"))
    written.append(save_figure(fig, out / "dr_space.png"))
    plt.close(fig)
    with atomic_path(out / "map.npz") as tmp:
        np.savez_compressed(tmp, s1=dmap.s1, s2=dmap.s2, distance=dmap.distance,
                            closest_pair=dmap.closest_pair, n_links=np.array(dmap.n_links),
                            safety_margin=dmap.safety_margin,
                            lipschitz=np.array(dmap.lipschitz), cell_status=cert.status,
                            cell_lower_bound=cert.lower_bound)
    written.append(out / "map.npz")
    return written


def plan_along(scenario, curve, method: str, gridpoints: int):
    """Deprecated: :func:`coordspace.workflow.plan_along`, as a 4-tuple."""
    from coordspace.workflow import plan_along

    o = plan_along(scenario, curve, method, gridpoints)
    return o.trajectory, o.audit, o.saturation, o.clearance


def plan_report(outcome, *rest) -> list[str]:
    """Lines describing a planned trajectory, its clearance, audit and saturation.

    ``outcome`` is a :class:`~coordspace.workflow.PlanOutcome` (or, deprecated, the
    trajectory followed by its audit, saturation and clearance).
    """
    if rest:
        trajectory, (audit, saturation, clearance) = outcome, rest
    else:
        trajectory, audit = outcome.trajectory, outcome.audit
        saturation, clearance = outcome.saturation, outcome.clearance
    return [
        f"plan along {trajectory.curve}: duration {trajectory.duration:.6f} s "
        f"(method {trajectory.method}, {len(trajectory.t)} knots)",
        f"  clearance along the curve: certified ≥ {clearance.lower_bound * 1000:.2f} mm "
        f"(smallest sampled {clearance.sampled_minimum * 1000:.2f} mm at s1 = "
        f"{clearance.s1:.4f}, s2 = {clearance.s2:.4f})",
        f"  {audit}",
        f"  a torque saturated {saturation.torque_saturated * 100:.1f}% of the time, only a "
        f"velocity limit active {saturation.velocity_limited * 100:.1f}%, neither "
        f"{saturation.neither * 100:.1f}% (the paper's claim: one joint always saturated)",
    ]


def write_plan_outputs(trajectory, audit, saturation, clearance, out: Path, rate: float):
    """Deprecated: :func:`coordspace.workflow.write_plan_files` (no scenario, no manifest)."""
    from coordspace.workflow import PlanOutcome, write_plan_files

    outcome = PlanOutcome(None, trajectory, audit, saturation, clearance)
    return write_plan_files(outcome, out, rate=rate)
