"""Animation of a trajectory pair: both arms as capsules, the clearance, the point in CS.

Making an animation is separate from saving it: :func:`animate` returns a matplotlib
``FuncAnimation``; :func:`~coordspace.viz.movie.render_animation` (re-exported here) renders
it as a GIF's or MP4's bytes. matplotlib is imported inside each function.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.geometry.segments import segment_closest_2d
from coordspace.scenario import Scenario
from coordspace.viz.animation_layout import cspace_axes, figure_legend
from coordspace.viz.movie import WriterUnavailableError, render_animation
from coordspace.viz.workspace import ROBOT_COLORS, capsule_outline, check_glyphs, font_families

__all__ = [
    "MAX_FRAMES",
    "AnimationFrames",
    "AnimationScene",
    "WriterUnavailableError",
    "animate",
    "animation_frames",
    "frame_indices",
    "render_animation",
]

MAX_FRAMES = 120
"""Default largest number of frames: the trajectory is subsampled to at most this many."""

FIGSIZE = (6.0, 3.5)
"""Default figure size [in] with the CS map beside the workspace (about 480 × 280 px at 80 dpi)."""


def frame_indices(n_samples: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Rows of an N-row sample shown as frames: at most ``max_frames``, first and last included.

    Args:
        n_samples: Rows of the sample, ≥ 1.
        max_frames: Largest number of frames, ≥ 2.

    Returns:
        Increasing row indices, shape (F,), F = min(n_samples, max_frames).
    """
    if n_samples < 1:
        raise ModelError("sample", f"{n_samples} instants", "must hold at least one instant")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) \
            or max_frames < 2:
        raise ModelError("max_frames", max_frames, "must be an integer ≥ 2")
    if n_samples <= max_frames:
        return np.arange(n_samples)
    return np.unique(np.round(np.linspace(0, n_samples - 1, max_frames)).astype(int))


@dataclass(frozen=True)
class AnimationFrames:
    """What each frame shows, computed once.

    Attributes:
        index: Row of the sample shown at each frame, shape (F,).
        t: Time [s], shape (F,).
        s: Path parameters (s1, s2) at each frame, shape (F, 2).
        points: Joint points of robot 1 and robot 2 [m], shapes (F, n1 + 1, 2), (F, n2 + 1, 2).
        end_effectors: Both end effectors at every row of the sample [m], shape (2, N, 2).
        clearance: Minimum capsule distance at each frame [m], shape (F,); negative:
            penetration depth.
        links: Closest link of robot 1 and of robot 2 at each frame (0-based), shape (F, 2).
        closest: The closest points of the two links' axes at each frame [m], shape (F, 2, 2).
        duration: Duration of the motion [s].
    """

    index: np.ndarray
    t: np.ndarray
    s: np.ndarray
    points: tuple[np.ndarray, np.ndarray]
    end_effectors: np.ndarray
    clearance: np.ndarray
    links: np.ndarray
    closest: np.ndarray
    duration: float

    def __len__(self) -> int:
        return len(self.index)


def animation_frames(scenario: Scenario, sample, max_frames: int = MAX_FRAMES) -> AnimationFrames:
    """The frames of ``sample``: forward kinematics, clearance and closest links at each.

    Args:
        scenario: The scenario (its arms draw the motion).
        sample: Both robots at N instants: ``t`` (N,), ``robots[r].q`` (N, n_r) [rad] and
            ``robots[r].s`` (N,), e.g. a :class:`~coordspace.timing.TrajectorySample`.
        max_frames: Largest number of frames.
    """
    if scenario.dimension == 3:  # arms from URDF: capsule sets in space
        from coordspace.viz.animation3d import animation_frames_3d

        return animation_frames_3d(scenario, sample, max_frames)
    t = np.asarray(sample.t, dtype=float)
    idx = frame_indices(len(t), max_frames)
    arms = scenario.arms
    full = [arm.forward_kinematics(np.asarray(robot.q, dtype=float))
            for arm, robot in zip(arms, sample.robots, strict=True)]
    points = tuple(np.ascontiguousarray(p[idx]) for p in full)
    radii = tuple(np.ascontiguousarray(arm.radii, dtype=float) for arm in arms)
    res = capsule_distance_pairs(points[0], radii[0], points[1], radii[1])
    n2 = arms[1].n_joints
    links = np.column_stack((res.pair // n2, res.pair % n2))
    closest = np.empty((len(idx), 2, 2))
    for k, (i, j) in enumerate(links):
        p1, q1 = points[0][k, i], points[0][k, i + 1]
        p2, q2 = points[1][k, j], points[1][k, j + 1]
        c = segment_closest_2d(p1, q1, p2, q2)
        closest[k] = (p1 + c.s * (q1 - p1), p2 + c.t * (q2 - p2))
    s = np.column_stack([np.asarray(robot.s, dtype=float)[idx] for robot in sample.robots])
    ends = np.stack([p[:, -1, :] for p in full])
    return AnimationFrames(idx, t[idx], s, points, ends, res.distance, links, closest,
                           float(t[-1] - t[0]))


def _readout(frames: AnimationFrames, k: int, margin: float) -> str:
    d = float(frames.clearance[k])
    i, j = frames.links[k]
    state = "COLLISION" if d <= 0 else "below margin" if d <= margin else "clear"
    return (f"clearance {d * 1000:.2f} mm ({state})\n"
            f"link {i + 1} of robot 1 – link {j + 1} of robot 2")


class AnimationScene:
    """The artists of an animation and the function that moves them to frame k.

    Built by :func:`animate`; ``FuncAnimation`` calls :meth:`draw` for every frame.

    Attributes:
        figure: The matplotlib figure.
        frames: What each frame shows.
        fps: Frames per second asked for.
        frame_interval: How long each frame shows [s]: 1 / fps on screen; while
            :func:`render_animation` renders a file, the duration that file stores (a GIF's is
            whole centiseconds), so that the pace readout says what the file plays.
        capsules: Per robot, the capsule polygons of its links with a radius > 0.
        skeletons: Per robot, the line through its joint points.
        traces: Per robot, the end effector's trace so far.
        clearance_text: The clearance readout.
        closest_line: The segment between the closest points of the closest links' axes.
        time_text: The time readout.
        cs_point: The point (s1(t), s2(t)) in the CS map, or None without a map.
        cs_trace: The (s1, s2) travelled so far, or None without a map.
    """

    def __init__(self, figure, frames: AnimationFrames, fps: float, scenario: Scenario,
                 artists: dict):
        self.figure = figure
        self.frames = frames
        self.fps = float(fps)
        self.frame_interval = 1.0 / self.fps
        self.radii = tuple(np.asarray(arm.radii, dtype=float) for arm in scenario.arms)
        self.safety_margin = float(scenario.safety_margin)
        self.capsules = artists["capsules"]
        self.skeletons = artists["skeletons"]
        self.traces = artists["traces"]
        self.clearance_text = artists["clearance_text"]
        self.closest_line = artists["closest_line"]
        self.time_text = artists["time_text"]
        self.cs_point = artists.get("cs_point")
        self.cs_trace = artists.get("cs_trace")

    @property
    def moving_artists(self) -> list:
        """Every artist that :meth:`draw` changes, in drawing order."""
        out = [p for polygons in self.capsules for p in polygons]
        out += [*self.skeletons, *self.traces, self.closest_line, self.clearance_text,
                self.time_text]
        if self.cs_point is not None:
            out += [self.cs_trace, self.cs_point]
        return out

    def render(self, dpi: float = 80) -> Iterator[np.ndarray]:
        """Every frame as an RGBA image, shape (H, W, 4), uint8.

        The still parts are drawn once; each frame restores them and draws the moving
        artists only (blitting), about ten times faster than redrawing the figure.
        """
        fig, canvas = self.figure, self.figure.canvas
        old_dpi, moving = fig.dpi, self.moving_artists
        fig.set_dpi(dpi)
        try:
            for a in moving:
                a.set_animated(True)
            canvas.draw()
            background = canvas.copy_from_bbox(fig.bbox)
            for k in range(len(self.frames)):
                canvas.restore_region(background)
                self.draw(k)
                for a in moving:
                    fig.draw_artist(a)
                yield np.asarray(canvas.buffer_rgba()).copy()
        finally:
            for a in moving:
                a.set_animated(False)
            fig.set_dpi(old_dpi)

    @property
    def slowdown(self) -> float:
        """Playback time per unit of motion time (> 1: slow motion).

        Each frame shows for :attr:`frame_interval` and the motion advances
        duration / (F − 1) from one frame to the next.
        """
        steps = len(self.frames) - 1
        if steps < 1 or self.frames.duration <= 0:
            return 1.0
        return self.frame_interval * steps / self.frames.duration

    @property
    def pace(self) -> str:
        """The pace readout: ``8.6× slower``, ``2.0× faster`` or ``real time``."""
        speed = self.slowdown
        return (f"{speed:.1f}× slower" if speed > 1.05 else f"{1 / speed:.1f}× faster"
                if speed < 0.95 else "real time")

    def draw(self, k: int) -> list:
        """Move every artist to frame ``k``; returns the artists changed."""
        f = self.frames
        changed = []
        for r in range(2):
            pts = f.points[r][k]
            links = [j for j, radius in enumerate(self.radii[r]) if radius > 0]
            for polygon, j in zip(self.capsules[r], links, strict=True):
                polygon.set_xy(capsule_outline(pts[j], pts[j + 1], self.radii[r][j]))
                changed.append(polygon)
            self.skeletons[r].set_data(pts[:, 0], pts[:, 1])
            trace = f.end_effectors[r][: f.index[k] + 1]
            self.traces[r].set_data(trace[:, 0], trace[:, 1])
            changed += [self.skeletons[r], self.traces[r]]
        d = float(f.clearance[k])
        color = "tab:red" if d <= self.safety_margin else "black"
        self.clearance_text.set_text(_readout(f, k, self.safety_margin))
        self.clearance_text.set_color(color)
        self.closest_line.set_data(f.closest[k, :, 0], f.closest[k, :, 1])
        self.closest_line.set_color(color)
        self.time_text.set_text(f"t = {f.t[k]:.3f} s of {f.duration:.3f} s ({self.pace})")
        changed += [self.clearance_text, self.closest_line, self.time_text]
        if self.cs_point is not None:
            self.cs_point.set_data([f.s[k, 0]], [f.s[k, 1]])
            self.cs_trace.set_data(f.s[: k + 1, 0], f.s[: k + 1, 1])
            changed += [self.cs_point, self.cs_trace]
        return changed


def _workspace_axes(ax, scenario: Scenario, frames: AnimationFrames) -> dict:
    from matplotlib.patches import Polygon

    s = np.linspace(0.0, 1.0, 200)
    artists: dict = {"capsules": [], "skeletons": [], "traces": []}
    for r, task in enumerate(scenario.robots):
        color = ROBOT_COLORS[r]
        path = task.path.position(s)
        ax.plot(path[:, 0], path[:, 1], ":", color=color, lw=0.8)
        ax.plot(*np.asarray(task.arm.base, dtype=float), "s", color=color, ms=5)
        polygons = []
        for radius in task.arm.radii:
            if radius > 0:
                polygons.append(ax.add_patch(Polygon(np.zeros((3, 2)), closed=True,
                                                     color=color, alpha=0.35, lw=0)))
        artists["capsules"].append(polygons)
        (skeleton,) = ax.plot([], [], "-o", color=color, lw=1.4, ms=2.5,
                              label=f"robot {r + 1} ({task.name})")  # parse_math off: as written
        (trace,) = ax.plot([], [], "-", color=color, lw=1.0, alpha=0.9)
        artists["skeletons"].append(skeleton)
        artists["traces"].append(trace)
    ax.plot([], [], ":", color="grey", lw=0.8, label="paths (dotted), bases (■)")
    ax.plot([], [], "-", color="grey", lw=1.0, label="end effectors' traces")
    (artists["closest_line"],) = ax.plot([], [], "-", lw=0.8, color="black",
                                         label="closest points (red: within the margin)")
    artists["clearance_text"] = ax.text(0.02, 0.02, "", transform=ax.transAxes, fontsize=6.5,
                                        va="bottom", ha="left", family="monospace")
    artists["time_text"] = ax.text(0.02, 0.98, "", transform=ax.transAxes, fontsize=6.5,
                                   va="top", ha="left")
    every = np.concatenate([p.reshape(-1, 2) for p in frames.points]
                           + [np.asarray([t.arm.base for t in scenario.robots], dtype=float)])
    pad = 0.05 + max(float(np.max(a.radii, initial=0.0)) for a in scenario.arms)
    lo, hi = every.min(axis=0) - pad, every.max(axis=0) + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1] - 0.12 * (hi[1] - lo[1]), hi[1] + 0.08 * (hi[1] - lo[1]))
    ax.set_aspect("equal")
    ax.tick_params(labelsize=5.5)
    ax.set_xlabel("x [m]", fontsize=6)
    ax.set_ylabel("y [m]", fontsize=6)
    ax.grid(True, alpha=0.3)
    return artists


def animate(
    scenario: Scenario,
    sample,
    distance_map=None,
    curves: Mapping | None = None,
    fps: float = 30,
    max_frames: int = MAX_FRAMES,
    figsize: tuple[float, float] | None = None,
):
    """Both arms moving over their paths, with the clearance and, beside, the CS map.

    Left: both arms as capsules at each instant, their paths (dotted), the end effectors'
    traces, the minimum capsule distance (the readout, and the segment between the closest
    points of the closest links' axes; red at or below the safety margin). Right (with a
    distance map): :func:`~coordspace.viz.cspace.plot_cspace` with ``curves`` and the point
    (s1(t), s2(t)) moving along the travelled curve.

    The figure is a plain :class:`matplotlib.figure.Figure` with an Agg canvas (no pyplot, no
    window). The returned animation carries ``scene``, an :class:`AnimationScene` (the
    artists, the frames, ``scene.draw(k)``). A 3-D scenario (arms from URDF) is drawn in 3-D
    by :func:`coordspace.viz.animation3d.animate_3d`, with the same arguments.

    Args:
        scenario: The scenario.
        sample: Both robots at N instants (``t``, ``robots[r].q``, ``robots[r].s``), e.g.
            ``trajectory.sample(rate_hz)``; subsampled to at most ``max_frames`` frames.
        distance_map: A :class:`~coordspace.cspace.DistanceMap` to draw beside, or None.
        curves: Label → curve (σ ↦ (s1, s2), or (K, 2) points) drawn on the CS map.
        fps: Frames per second of the playback.
        max_frames: Largest number of frames.
        figsize: Figure size [in]; default 6 × 3.5 with a map, 3.5 × 3.5 without.

    Returns:
        A ``matplotlib.animation.FuncAnimation`` (render it with :func:`render_animation`).
    """
    import matplotlib

    if not (np.isfinite(fps) and fps > 0):
        raise ModelError("fps", fps, "must be > 0 [1/s]")
    frames = animation_frames(scenario, sample, max_frames)  # 2-D or 3-D frames
    if scenario.dimension == 3:
        from coordspace.viz.animation3d import _animation_3d as draw
    else:
        draw = _animation
    check_glyphs(scenario.name, *(task.name for task in scenario.robots))
    with matplotlib.rc_context({"text.parse_math": False,  # a "$" in a name stays a "$"
                                "font.family": font_families()}):
        return draw(scenario, frames, distance_map, curves, fps, figsize)


def _animation(scenario, frames, distance_map, curves, fps, figsize):
    from matplotlib.animation import FuncAnimation
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with_map = distance_map is not None
    fig = Figure(figsize=figsize or (FIGSIZE if with_map else (FIGSIZE[1], FIGSIZE[1])))
    FigureCanvasAgg(fig)
    if with_map:
        ax_ws, ax_cs = fig.subplots(1, 2, gridspec_kw={"width_ratios": (1.15, 1.0)})
    else:
        ax_ws, ax_cs = fig.subplots(), None
    artists = _workspace_axes(ax_ws, scenario, frames)
    ax_ws.set_title(scenario.name, fontsize=6.5)
    if with_map:
        artists.update(cspace_axes(ax_cs, distance_map, curves, scenario))
    for ax in fig.axes:
        ax.set_anchor("N")  # equal aspect: spare height goes under the axes, to the legend
    figure_legend(fig, fig.axes)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.2, top=0.93, wspace=0.25)
    scene = AnimationScene(fig, frames, fps, scenario, artists)
    scene.draw(0)
    anim = FuncAnimation(fig, scene.draw, frames=len(frames), interval=1000.0 / fps,
                         blit=False, repeat=True)
    # matplotlib warns when an animation is collected undrawn ("assign it to a variable ... plt.
    # show()"): meaningless for a windowless figure, and noise after a refused render_animation
    anim._draw_was_started = True
    anim.scene = scene
    return anim
