"""Animations of plans: render (viz) and write (whole or not at all).

Planar and 3-D plans alike: :func:`coordspace.viz.animate` draws arms from URDF in 3-D.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.defaults import ANIMATION_RESOLUTION

__all__ = ["animate_plan_folder", "animation_gif", "save_animation"]


def save_animation(anim, path: str | Path, dpi: float = 80, fps: float | None = None,
                   budget: Budget = DEFAULT_BUDGET) -> Path:
    """Render ``anim`` (:func:`coordspace.viz.animate`) by the suffix of ``path`` and write it.

    ``.gif`` always, ``.mp4`` with FFmpeg; whole or not at all. The memory and size are
    checked against ``budget`` before anything is rendered
    (:func:`coordspace.viz.movie.render_animation`).

    Raises:
        ModelError: The suffix is neither ``.gif`` nor ``.mp4``; ``dpi`` or ``fps`` ≤ 0.
        WriterUnavailableError: ``.mp4`` without FFmpeg.
        ResourceLimitError: The estimated memory or file size exceeds ``budget``.
    """
    from coordspace.exceptions import ModelError
    from coordspace.io.atomic import atomic_path
    from coordspace.viz.movie import render_animation

    path = Path(path)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise ModelError("path", str(path), "must end in .gif (Pillow) or .mp4 (FFmpeg)")
    data = render_animation(anim, path.suffix.lower(), dpi=dpi, fps=fps, budget=budget)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path


def animate_plan_folder(directory: str | Path, fps: float = 30, max_frames: int | None = None,
                        resolution: int = ANIMATION_RESOLUTION, budget: Budget = DEFAULT_BUDGET):
    """The animation of a plan folder written by ``coordspace plan``.

    Reads ``scenario.yaml`` and ``trajectory.csv`` (with the verifier's reader, which checks
    them), maps the coordination space at ``resolution`` points per axis and draws the
    planned (s1, s2) on it.

    Raises:
        PlanFileError: A file is missing or malformed (names the file, line and column).
    """
    from coordspace.cspace import CoordinationSpace
    from coordspace.io.plan_reader import read_plan_folder
    from coordspace.viz.animation import MAX_FRAMES, animate

    motion = read_plan_folder(directory)
    dmap = CoordinationSpace(motion.scenario).distance_map(resolution, budget=budget)
    planned = np.column_stack([robot.s for robot in motion.robots])
    return animate(motion.scenario, motion, distance_map=dmap,
                   curves={"planned curve": planned}, fps=fps,
                   max_frames=MAX_FRAMES if max_frames is None else max_frames)


def animation_gif(outcome, *, budget: Budget = DEFAULT_BUDGET, dpi: float = 100,
                  resolution: int = ANIMATION_RESOLUTION) -> bytes:
    """The animation of a planned ``outcome`` as GIF bytes (on the planner's map, if any)."""
    from coordspace.cspace import CoordinationSpace
    from coordspace.viz.animation import MAX_FRAMES, animate
    from coordspace.viz.movie import render_animation

    tr = outcome.trajectory
    sample = tr.at_time(np.linspace(0.0, tr.duration, 4 * MAX_FRAMES - 3))
    if outcome.planned is not None:
        dmap = outcome.planned.coordination_map.distance_map
        curves = {"planner (chosen)": outcome.planned.best.curve}
    else:
        dmap = CoordinationSpace(outcome.scenario).distance_map(resolution, budget=budget)
        curves = {tr.curve.label: tr.curve}
    anim = animate(outcome.scenario, sample, distance_map=dmap, curves=curves)
    return render_animation(anim, ".gif", dpi=dpi, budget=budget)
