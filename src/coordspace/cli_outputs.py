"""What the command-line interface prints and writes for maps and plans.

The library does the work; these functions turn its results into the lines the CLI prints
and the files it writes (figures, exports, comparison table), so that ``cli.py`` stays a
thin argparse layer.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = [
    "auto_plan",
    "gl1_or_none",
    "map_report",
    "plan_along",
    "plan_report",
    "save_figure",
    "write_comparison",
    "write_map_outputs",
    "write_plan_outputs",
]


def save_figure(fig, target: Path) -> Path:
    """Save a matplotlib figure to ``target``, whole or not at all."""
    from coordspace.io.atomic import atomic_path

    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    return target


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
    """cspace.png, dr_space.png, map.npz (and boundary.png with GL1) into ``out``."""
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import atomic_path
    from coordspace.viz.boundary import plot_boundary_curve, plot_gl1_boundaries
    from coordspace.viz.cspace import plot_cspace, plot_dr_space

    dmap, cert = cmap.distance_map, cmap.certificate
    out.mkdir(parents=True, exist_ok=True)
    if cmap.monotone.exists:
        curves = {**curves, "certified free, widest clearance": cmap.monotone.points}
    fig, ax = plt.subplots(figsize=(6, 5.5))
    plot_cspace(dmap, ax=ax, curves=curves, certificate=cert)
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
        curve = next((c for c in gl1.boundary_curves if c.kind == "v=1"), gl1.boundary_curves[0])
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
    """Certify the curve, time-scale along it, audit: trajectory, audit, saturation, clearance."""
    from coordspace.cspace import CoordinationSpace, clearance_along
    from coordspace.exceptions import AuditError, CurveCollisionError
    from coordspace.timing import time_scale

    space = CoordinationSpace(scenario)
    space.check_endpoints()
    clearance = clearance_along(space, curve)
    if not clearance.is_clear(scenario.safety_margin):
        raise CurveCollisionError(curve.label, clearance.sampled_minimum, clearance.lower_bound,
                                  clearance.s1, clearance.s2,
                                  (clearance.link1, clearance.link2), scenario.safety_margin)
    c = scenario.coordination
    trajectory = time_scale(scenario, curve, method=method, gridpoints=gridpoints,
                            start_speed=c.start_speed, end_speed=c.end_speed)
    audit = trajectory.audit()
    if not audit.passed:  # a motion that fails its own audit is never exported
        raise AuditError(trajectory.method, audit.failures)
    return trajectory, audit, trajectory.saturation(), clearance


def plan_report(trajectory, audit, saturation, clearance) -> list[str]:
    """Lines describing a planned trajectory, its clearance, audit and saturation."""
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
    """The exports (CSV, JSON, summary) and the profile figures of a plan into ``out``."""
    import matplotlib.pyplot as plt

    from coordspace.io.exports import summary, write_csv, write_json, write_summary
    from coordspace.viz.timing import (
        plot_joint_velocities,
        plot_path_speeds,
        plot_phase_plane,
        plot_torques,
    )

    out.mkdir(parents=True, exist_ok=True)
    sampled = trajectory.sample(rate)
    written = [write_csv(out / "trajectory.csv", sampled),
               write_json(out / "trajectory.json", sampled),
               write_summary(out / "summary.json",
                             summary(trajectory, audit, saturation, clearance, rate_hz=rate))]
    for name, plot, kwargs in (("torques.png", plot_torques, {"nrows": 2}),
                               ("joint_velocities.png", plot_joint_velocities, {"nrows": 2}),
                               ("path_speeds.png", plot_path_speeds, {}),
                               ("phase_plane.png", plot_phase_plane, {})):
        fig, axes = plt.subplots(figsize=(7, 5.5 if kwargs else 3.5), sharex=True, **kwargs)
        plot(trajectory, axes)
        written.append(save_figure(fig, out / name))
        plt.close(fig)
    return written


def auto_plan(scenario, gridpoints: int, progress=None):
    """The planner's best coordination, as (trajectory, audit, saturation, clearance), and all."""
    from coordspace.cspace import clearance_along
    from coordspace.planning import plan

    planned = plan(scenario, gridpoints=gridpoints, progress=progress)
    print(planned.table())
    best = planned.best
    clearance = clearance_along(planned.coordination_map.space, best.curve)
    tr = best.trajectory
    return (tr, tr.audit(), tr.saturation(), clearance), planned


def write_comparison(path: Path, planned) -> Path:
    """``comparison.csv``: the planner and every baseline, one row each."""
    import csv
    import io

    from coordspace.io.atomic import write_text

    buf = io.StringIO()
    fields = ["method", "makespan_s", "gap_to_lower_bound", "min_clearance_m",
              "planning_time_s", "note"]
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for row in planned.rows:
        writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                         for k, v in row.items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text(path, buf.getvalue())
