"""The files of a run: a plan's exports and figures, a map's figures and data.

The data files are written by :mod:`coordspace.io`; the figures are drawn by
:mod:`coordspace.viz`; these functions decide what goes into a folder. Write into a
:func:`~coordspace.io.plan_folder.staged_folder` so that the folder is one run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.defaults import EXPORT_RATE_HZ

__all__ = [
    "MAP_FIGURE_BYTES",
    "gl1_region_or_note",
    "write_map_files",
    "write_plan_files",
    "write_plan_folder",
]

MAP_FIGURE_BYTES = 160
"""Working memory of the map's figures and map.npz per grid point [bytes] (measured ~150)."""


def gl1_region_or_note(scenario, resolution: int):
    """The paper's analytic GL1 region and None, or None and why it does not apply."""
    from coordspace.cspace.gl1 import AnalyticMethodError, gl1_region

    if scenario.dimension != 2:
        return None, "the paper's analytic method (GL1) is for planar two-link arms"
    try:
        return gl1_region(scenario, resolution=resolution), None
    except AnalyticMethodError as exc:
        return None, str(exc)


def write_map_files(cmap, out: str | Path, curves: dict, gl1=None) -> list[Path]:
    """cspace.png, dr_space.png, map.npz (and boundary.png with GL1) into ``out``.

    The map's budget (memory and the size of map.npz) was checked before it was computed.
    """
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import save_figure
    from coordspace.io.map_file import write_map_npz
    from coordspace.viz.boundary import plot_boundary_curve, plot_gl1_boundaries
    from coordspace.viz.cspace import plot_cspace, plot_dr_space

    out = Path(out)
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
    written.append(write_map_npz(out / "map.npz", dmap, cert))
    return written


def write_plan_files(outcome, folder: str | Path, *, rate: float = EXPORT_RATE_HZ,
                     scenario_text: str | None = None, budget: Budget = DEFAULT_BUDGET,
                     figures: bool = True) -> list[Path]:
    """Write a plan's files into ``folder``: what ``coordspace verify`` reads, and figures.

    ``scenario.yaml`` (``scenario_text``, the scenario file as the user wrote it),
    ``trajectory.csv``, ``trajectory.json``, ``summary.json``, ``comparison.csv`` (planner
    results only) and the profile figures (unless ``figures`` is False). Write into a
    :func:`~coordspace.io.plan_folder.staged_folder` so that the folder is one run.

    Raises:
        ResourceLimitError: The exports at ``rate`` would exceed the budget.
    """
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import save_figure, write_text
    from coordspace.io.comparison import write_comparison
    from coordspace.io.exports import (
        check_export_budget,
        summary,
        write_csv,
        write_json,
        write_summary,
    )
    from coordspace.planning import solo_velocity_limits
    from coordspace.viz.timing import (
        plot_joint_velocities,
        plot_path_speeds,
        plot_phase_plane,
        plot_torques,
    )

    folder = Path(folder)
    tr = outcome.trajectory
    check_export_budget(tr.duration, rate, tuple(r.q.shape[1] for r in tr.robots), budget)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    if scenario_text is not None:  # the folder carries its scenario: verifiable on its own
        written.append(write_text(folder / "scenario.yaml", scenario_text))
    if outcome.planned is not None:
        written.append(write_comparison(folder / "comparison.csv",
                                        [row.as_dict() for row in outcome.planned.rows]))
    sampled = tr.sample(rate)
    written += [write_csv(folder / "trajectory.csv", sampled),
                write_json(folder / "trajectory.json", sampled),
                write_summary(folder / "summary.json",
                              summary(tr, outcome.audit, outcome.saturation, outcome.clearance,
                                      rate_hz=rate))]
    if not figures:
        return written
    limits = solo_velocity_limits(tr.system.scenario)
    for name, plot, kwargs in (("torques.png", plot_torques, {"nrows": 2}),
                               ("joint_velocities.png", plot_joint_velocities, {"nrows": 2}),
                               ("path_speeds.png", plot_path_speeds, {}),
                               ("phase_plane.png", plot_phase_plane, {})):
        fig, axes = plt.subplots(figsize=(7, 5.5 if kwargs else 3.5), sharex=True, **kwargs)
        if plot is plot_phase_plane:
            plot(tr, axes, limits=limits)
        else:
            plot(tr, axes)
        written.append(save_figure(fig, folder / name))
        plt.close(fig)
    return written


def write_plan_folder(outcome, target: str | Path, *, rate: float = EXPORT_RATE_HZ,
                      scenario_text: str, budget: Budget = DEFAULT_BUDGET,
                      figures: bool = True) -> list[Path]:
    """Write a plan folder (format :data:`~coordspace.io.plan_folder.PLAN_FORMAT`) at ``target``.

    One run: staged beside ``target``, moved in whole and sealed by ``manifest.json``
    (:func:`~coordspace.io.plan_folder.staged_folder`); its files are those of
    :func:`write_plan_files`. ``coordspace verify`` reads it.

    Returns:
        The files written, at their final place.

    Raises:
        ResourceLimitError: The exports at ``rate`` would exceed the budget (nothing written).
        FolderError: ``target`` exists and is not a folder.
    """
    from coordspace.io.plan_folder import staged_folder

    target = Path(target)  # write_plan_files checks the budget before writing anything
    with staged_folder(target) as folder:
        written = write_plan_files(outcome, folder, rate=rate, scenario_text=scenario_text,
                                   budget=budget, figures=figures)
    return [target / p.name for p in written]
