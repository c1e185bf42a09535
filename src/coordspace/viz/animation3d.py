"""Animation of a 3-D trajectory pair: arms from URDF as capsules, the clearance, the CS point.

The 3-D form of :func:`coordspace.viz.animation.animate`, which calls :func:`animate_3d` for a
scenario of ``dimension`` 3. Left: both arms' capsules in the orthographic, equal-scale view
of :mod:`coordspace.viz.workspace3d` (table, shadows, tool paths, the tools' traces, the
segment between the closest points of the closest capsules); right: the CS map with the
moving point (s1(t), s2(t)). :func:`~coordspace.viz.movie.render_animation` renders it with
the same budget checks as a planar one: the still parts are drawn once, each frame only the
moving artists, the capsules back to front.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.geometry.capsule_sets import capsule_set_distance_pairs
from coordspace.geometry.segments import segment_closest_3d
from coordspace.scenario import Scenario
from coordspace.viz.animation import (
    FIGSIZE,
    MAX_FRAMES,
    AnimationScene,
    frame_indices,
)
from coordspace.viz.animation_layout import cspace_axes, figure_legend
from coordspace.viz.workspace import ROBOT_COLORS
from coordspace.viz.workspace3d import (
    capsule_artist,
    draw_table,
    set_equal_box,
    shadow_artist,
    shadow_outlines,
    style_axes,
    table_height,
    workspace_box,
)

__all__ = ["FIGSIZE_3D", "AnimationFrames3D", "AnimationScene3D", "animate_3d",
           "animation_frames_3d"]

FIGSIZE_3D = (7.0, 3.5)
"""Default figure size [in] with the CS map beside the 3-D view (560 × 280 px at 80 dpi)."""

ZOOM = 1.3
WIDTH_RATIOS = (1.45, 1.0)
WSPACE = 0.3


@dataclass(frozen=True)
class AnimationFrames3D:
    """What each frame of a 3-D animation shows, computed once.

    Attributes:
        index: Row of the sample shown at each frame, shape (F,).
        t: Time [s], shape (F,).
        s: Path parameters (s1, s2) at each frame, shape (F, 2).
        capsules: Capsule end points of robot 1 and robot 2 [m], shapes (F, C1, 2, 3),
            (F, C2, 2, 3).
        end_effectors: Both tools (TCP) at every row of the sample [m], shape (2, N, 3).
        clearance: Minimum capsule distance at each frame [m], shape (F,); negative:
            penetration depth.
        links: Closest capsule of robot 1 and of robot 2 at each frame (0-based), (F, 2).
        closest: The closest points of the two capsules' axes at each frame [m], (F, 2, 3).
        duration: Duration of the motion [s].
    """

    index: np.ndarray
    t: np.ndarray
    s: np.ndarray
    capsules: tuple[np.ndarray, np.ndarray]
    end_effectors: np.ndarray
    clearance: np.ndarray
    links: np.ndarray
    closest: np.ndarray
    duration: float

    def __len__(self) -> int:
        return len(self.index)


def animation_frames_3d(scenario: Scenario, sample,
                        max_frames: int = MAX_FRAMES) -> AnimationFrames3D:
    """The frames of ``sample`` for arms from URDF: capsules, clearance, closest capsules.

    Args:
        scenario: A 3-D scenario (its arms draw the motion).
        sample: Both robots at N instants: ``t`` (N,), ``robots[r].q`` (N, n_r) [rad] and
            ``robots[r].s`` (N,), e.g. a :class:`~coordspace.timing.TrajectorySample`.
        max_frames: Largest number of frames.
    """
    t = np.asarray(sample.t, dtype=float)
    idx = frame_indices(len(t), max_frames)
    arms = scenario.arms
    qs = [np.asarray(robot.q, dtype=float) for robot in sample.robots]
    capsules = tuple(np.ascontiguousarray(arm.capsule_points(q[idx]))
                     for arm, q in zip(arms, qs, strict=True))
    radii = tuple(np.ascontiguousarray(arm.capsule_radii, dtype=float) for arm in arms)
    res = capsule_set_distance_pairs(capsules[0], radii[0], capsules[1], radii[1])
    c2 = len(radii[1])
    links = np.column_stack((res.pair // c2, res.pair % c2))
    closest = np.empty((len(idx), 2, 3))
    for k, (i, j) in enumerate(links):
        (p1, q1), (p2, q2) = capsules[0][k, i], capsules[1][k, j]
        c = segment_closest_3d(p1, q1, p2, q2)
        closest[k] = (p1 + c.s * (q1 - p1), p2 + c.t * (q2 - p2))
    s = np.column_stack([np.asarray(robot.s, dtype=float)[idx] for robot in sample.robots])
    ends = np.stack([np.atleast_2d(arm.tcp_pose(q).position)
                     for arm, q in zip(arms, qs, strict=True)])
    return AnimationFrames3D(idx, t[idx], s, capsules, ends, res.distance, links, closest,
                             float(t[-1] - t[0]))


def _capsule_name(arm, c: int) -> str:
    return f"capsule {c + 1} ({arm.capsules[c].frame})"


class AnimationScene3D(AnimationScene):
    """The artists of a 3-D animation and the function that moves them to frame k.

    Built by :func:`animate_3d`; as :class:`~coordspace.viz.animation.AnimationScene` (the
    same ``figure``, ``frames``, ``fps``, ``frame_interval``, ``pace``, ``render``,
    ``draw``), with per robot ``capsules`` (one :func:`~coordspace.viz.workspace3d.
    capsule_artist` per capsule) and ``shadows`` (one artist for its capsules' shadows on
    the table, or none),
    ``traces`` (the tools' traces), and ``closest_line``, ``clearance_text``, ``time_text``,
    ``cs_point``, ``cs_trace`` as in 2-D.
    """

    def __init__(self, figure, frames: AnimationFrames3D, fps: float, scenario: Scenario,
                 artists: dict):
        self.figure = figure
        self.frames = frames
        self.fps = float(fps)
        self.frame_interval = 1.0 / self.fps
        self.arms = scenario.arms
        self.radii = tuple(np.asarray(arm.capsule_radii, dtype=float) for arm in self.arms)
        self.safety_margin = float(scenario.safety_margin)
        self.table = table_height(scenario)
        self.capsules = artists["capsules"]
        self.shadows = artists["shadows"]
        self.skeletons = []
        self.traces = artists["traces"]
        self.clearance_text = artists["clearance_text"]
        self.closest_line = artists["closest_line"]
        self.time_text = artists["time_text"]
        self.cs_point = artists.get("cs_point")
        self.cs_trace = artists.get("cs_trace")

    @property
    def moving_artists(self) -> list:
        """Every artist that :meth:`draw` changes, in drawing order.

        The capsules back to front in the view of the last drawing (in the order of their
        creation before any).
        """
        out = [p for shadows in self.shadows for p in shadows]
        capsules = [c for caps in self.capsules for c in caps]
        if capsules and getattr(capsules[0].axes, "M", None) is not None:
            capsules.sort(key=lambda c: c.do_3d_projection(), reverse=True)
        out += capsules
        out += [*self.traces, self.closest_line, self.clearance_text, self.time_text]
        if self.cs_point is not None:
            out += [self.cs_trace, self.cs_point]
        return out

    def render(self, dpi: float = 80) -> Iterator[np.ndarray]:
        """Every frame as an RGBA image, shape (H, W, 4), uint8.

        The still parts (axes, panes, table, paths, the CS map) are drawn once; each frame
        restores them and draws the moving artists only, the capsules sorted by depth.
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
                for a in self.moving_artists:
                    fig.draw_artist(a)
                yield np.asarray(canvas.buffer_rgba()).copy()
        finally:
            for a in moving:
                a.set_animated(False)
            fig.set_dpi(old_dpi)

    def _readout(self, k: int) -> str:
        f = self.frames
        d = float(f.clearance[k])
        i, j = f.links[k]
        margin = self.safety_margin
        state = "COLLISION" if d <= 0 else "below margin" if d <= margin else "clear"
        return (f"clearance {d * 1000:.2f} mm ({state})\n"
                f"robot 1 {_capsule_name(self.arms[0], int(i))} –\n"
                f"robot 2 {_capsule_name(self.arms[1], int(j))}")

    def draw(self, k: int) -> list:
        """Move every artist to frame ``k``; returns the artists changed."""
        f = self.frames
        changed = []
        for r in range(2):
            ends = f.capsules[r][k]
            for c, artist in enumerate(self.capsules[r]):
                artist.set_ends(ends[c])
                changed.append(artist)
            for artist in self.shadows[r]:
                artist.set_verts(shadow_outlines(ends, self.radii[r], self.table))
                changed.append(artist)
            trace = f.end_effectors[r][: f.index[k] + 1]
            self.traces[r].set_data_3d(trace[:, 0], trace[:, 1], trace[:, 2])
            changed.append(self.traces[r])
        d = float(f.clearance[k])
        color = "tab:red" if d <= self.safety_margin else "black"
        self.clearance_text.set_text(self._readout(k))
        self.clearance_text.set_color(color)
        pts = f.closest[k]
        self.closest_line.set_data_3d(pts[:, 0], pts[:, 1], pts[:, 2])
        self.closest_line.set_color(color)
        self.time_text.set_text(f"t = {f.t[k]:.3f} s of {f.duration:.3f} s ({self.pace})")
        changed += [self.clearance_text, self.closest_line, self.time_text]
        if self.cs_point is not None:
            self.cs_point.set_data([f.s[k, 0]], [f.s[k, 1]])
            self.cs_trace.set_data(f.s[: k + 1, 0], f.s[: k + 1, 1])
            changed += [self.cs_point, self.cs_trace]
        return changed


def _workspace_axes_3d(ax, scenario: Scenario, frames: AnimationFrames3D) -> dict:
    s = np.linspace(0.0, 1.0, 200)
    table = table_height(scenario)
    paths = [task.path.position(s) for task in scenario.robots]
    bases = [np.asarray(task.arm.base, dtype=float)[:3, 3] for task in scenario.robots]
    every = np.concatenate([*(c.reshape(-1, 3) for c in frames.capsules), *paths,
                            np.asarray(bases)])
    pad = 0.03 + max(float(np.max(a.capsule_radii, initial=0.0)) for a in scenario.arms)
    lo, hi = workspace_box(every, pad, table)
    if table is not None:
        draw_table(ax, lo, hi, table)
    artists: dict = {"capsules": [], "shadows": [], "traces": []}
    for r, task in enumerate(scenario.robots):
        color, path = ROBOT_COLORS[r], paths[r]
        ends0 = frames.capsules[r][0]
        radii = task.arm.capsule_radii
        artists["capsules"].append([capsule_artist(ax, ends0[c], radii[c], color, alpha=0.55)
                                    for c in range(len(radii))])
        artists["shadows"].append([] if table is None else
                                  [shadow_artist(ax, ends0, radii, table)])
        ax.plot(path[:, 0], path[:, 1], path[:, 2], ":", color=color, lw=0.9, zorder=50)
        ax.plot([bases[r][0]], [bases[r][1]], [bases[r][2]], "D", color=color, mec="black",
                ms=4, zorder=51)
        ax.plot([], [], [], "-", color=color, lw=5, alpha=0.55, solid_capstyle="round",
                label=f"robot {r + 1} ({task.name})")  # parse_math off: as written
        (trace,) = ax.plot([], [], [], "-", color=color, lw=1.0, alpha=0.9, zorder=52)
        artists["traces"].append(trace)
    ax.plot([], [], [], ":", color="grey", lw=0.8, label="tool paths (dotted), bases (◆)")
    ax.plot([], [], [], "-", color="grey", lw=1.0, label="tools' traces")
    (artists["closest_line"],) = ax.plot([], [], [], "-", lw=0.9, color="black", zorder=53,
                                         label="closest points (red: within the margin)")
    artists["time_text"] = ax.text2D(0.0, 1.0, "", transform=ax.transAxes, fontsize=6.0,
                                     va="top", ha="left")
    artists["clearance_text"] = ax.text2D(0.0, 0.94, "", transform=ax.transAxes,
                                          fontsize=5.5, va="top", ha="left",
                                          family="monospace")
    set_equal_box(ax, lo, hi, zoom=ZOOM)
    style_axes(ax, fontsize=5.5)
    return artists


def animate_3d(
    scenario: Scenario,
    sample,
    distance_map=None,
    curves: Mapping | None = None,
    fps: float = 30,
    max_frames: int = MAX_FRAMES,
    figsize: tuple[float, float] | None = None,
):
    """Both arms from URDF moving along their tool paths, the clearance and the CS map.

    As :func:`coordspace.viz.animation.animate` (same arguments, same result: a
    ``FuncAnimation`` with ``scene``, here an :class:`AnimationScene3D`), in 3-D.

    Raises:
        ModelError: ``fps`` ≤ 0, ``max_frames`` < 2, a scenario that is not 3-D.
    """
    from coordspace.viz.animation import animate

    if scenario.dimension != 3:
        raise ModelError("scenario", f"{scenario.dimension}-D",
                         "must be 3-D (arms from URDF) for animate_3d; animate takes both")
    return animate(scenario, sample, distance_map, curves, fps, max_frames, figsize)


def _animation_3d(scenario, frames, distance_map, curves, fps, figsize):
    from matplotlib.animation import FuncAnimation
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with_map = distance_map is not None
    fig = Figure(figsize=figsize or (FIGSIZE_3D if with_map else (FIGSIZE[1], FIGSIZE[1])))
    FigureCanvasAgg(fig)
    if with_map:
        grid = fig.add_gridspec(1, 2, width_ratios=WIDTH_RATIOS)
        ax_ws = fig.add_subplot(grid[0, 0], projection="3d")
        ax_cs = fig.add_subplot(grid[0, 1])
    else:
        ax_ws, ax_cs = fig.add_subplot(projection="3d"), None
    artists = _workspace_axes_3d(ax_ws, scenario, frames)
    ax_ws.set_title(scenario.name, fontsize=6.5)
    if with_map:
        artists.update(cspace_axes(ax_cs, distance_map, curves, scenario))
    for ax in fig.axes:
        ax.set_anchor("N")
    figure_legend(fig, fig.axes)
    fig.subplots_adjust(left=0.04, right=0.98, bottom=0.2, top=0.93, wspace=WSPACE)
    scene = AnimationScene3D(fig, frames, fps, scenario, artists)
    scene.draw(0)
    anim = FuncAnimation(fig, scene.draw, frames=len(frames), interval=1000.0 / fps,
                         blit=False, repeat=True)
    anim._draw_was_started = True  # as animate's: no warning for a windowless figure
    anim.scene = scene
    return anim
