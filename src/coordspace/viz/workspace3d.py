"""Figures of a 3-D workspace: two arms from URDF as capsules over their tool paths (mplot3d).

A capsule is drawn as what it looks like: the axes use an orthographic projection with equal
scales on x, y and z, so that the outline of a capsule of radius r around a segment is
exactly the projected segment widened by r on each side with round ends. Each capsule is one
:func:`capsule_artist`, a ``Line3DCollection`` of two lines along the segment: a light,
round-capped line 2 r wide (its width in points is recomputed at every drawing from the
axes' current projection) and a thin darker line on its axis. mplot3d draws the capsules
back to front by their mean depth; the tool paths and the markers are drawn over them.

With both bases on one horizontal plane (their z axes up, at one height) that plane is the
table: a light rectangle under the arms, with each capsule's shadow (its outline seen from
above) on it.

:func:`coordspace.viz.plot_workspace` calls :func:`plot_workspace_3d` for 3-D scenarios.
matplotlib is imported inside each function.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.scenario import Scenario
from coordspace.viz.workspace import (
    ROBOT_COLORS,
    capsule_outline,
    check_glyphs,
    name_font,
    plain_text,
    robot_label,
)

__all__ = [
    "VIEW",
    "capsule_artist",
    "draw_arm_3d",
    "draw_table",
    "new_axes_3d",
    "plot_workspace_3d",
    "points_per_metre",
    "require_axes_3d",
    "set_equal_box",
    "shadow_artist",
    "shadow_outlines",
    "style_axes",
    "table_height",
    "workspace_box",
]

VIEW = {"elev": 28.0, "azim": -118.0}
"""Default view [deg] of every 3-D figure: from the front left, above (the z axis on the left)."""

_TABLE_COLOR = "#b8b0a2"
_SHADOW_COLOR = "#5a5a5a"
_BACK = 1e9
"""Depth returned by the table and the shadows: mplot3d draws them first (farthest)."""


def require_axes_3d(ax) -> None:
    """Raise unless ``ax`` is a 3-D axes (``projection="3d"``).

    Raises:
        ModelError: ``ax`` is a 2-D axes.
    """
    if getattr(ax, "name", None) != "3d":
        raise ModelError("ax", type(ax).__name__,
                         "must be a 3-D axes for a 3-D scenario: "
                         "fig.add_subplot(projection='3d'), or None for a new figure")


def new_axes_3d(figsize: tuple[float, float] = (6.5, 6.0)):
    """A new pyplot figure with one 3-D axes; returns the axes."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    return fig.add_subplot(projection="3d")


def points_per_metre(ax, renderer=None) -> float:
    """Display scale of a 3-D axes [points per metre] under its current projection.

    For an orthographic projection with equal scales on x, y and z (:func:`set_equal_box`)
    every direction perpendicular to the view has the same scale k, and a unit vector u
    shows with length k · sin(angle(u, view)): the three unit axes give
    k² = (|x|² + |y|² + |z|²) / 2 whatever the view.
    """
    from mpl_toolkits.mplot3d import proj3d

    per_point = renderer.points_to_pixels(1.0) if renderer is not None else ax.figure.dpi / 72
    m = getattr(ax, "M", None)
    cached = getattr(ax, "_coordspace_scale", None)  # one per drawing, for every capsule
    if m is not None and cached is not None and cached[0] is m and cached[1] == per_point:
        return cached[2]
    if m is None:
        m = ax.get_proj()
    lo = np.array([lim[0] for lim in (ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())])
    pts = np.vstack((lo, lo + np.eye(3)))
    x, y, _ = proj3d.proj_transform(pts[:, 0], pts[:, 1], pts[:, 2], m)
    pixels = ax.transData.transform(np.column_stack((x, y)))
    k = float(np.sqrt(np.sum((pixels[1:] - pixels[0]) ** 2) / 2.0) / per_point)
    if getattr(ax, "M", None) is m:
        ax._coordspace_scale = (m, per_point, k)
    return k


@functools.cache
def _capsule_class():
    from mpl_toolkits.mplot3d import proj3d
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    class CapsuleArtist(Line3DCollection):
        """One capsule: a line 2 r wide with round ends, and a thin line on its axis."""

        def __init__(self, ends: np.ndarray, radius: float, color, alpha: float, **kwargs):
            from matplotlib.colors import to_rgba

            self.radius = float(radius)
            ends = np.asarray(ends, dtype=float)
            dark = (*(0.55 * c for c in to_rgba(color)[:3]), 0.9)
            super().__init__([ends, ends], colors=[to_rgba(color, alpha), dark],
                             linewidths=[1.0, 0.8], capstyle="round", **kwargs)

        @property
        def ends(self) -> np.ndarray:
            """The segment's end points [m], shape (2, 3)."""
            return np.asarray(self._segments3d[0], dtype=float)

        def set_ends(self, ends: np.ndarray) -> None:
            """Move the capsule: its segment's end points [m], shape (2, 3)."""
            ends = np.asarray(ends, dtype=float)
            self.set_segments([ends, ends])

        def set_segments(self, segments):
            self._projection = None
            super().set_segments(segments)

        def do_3d_projection(self):
            """Project; returns the mean depth of the segment (mplot3d sorts by it)."""
            m = self.axes.M
            if self._projection is None or self._projection[0] is not m:
                super().do_3d_projection()
                e = self.ends
                _, _, z = proj3d.proj_transform(e[:, 0], e[:, 1], e[:, 2], m)
                self._projection = (m, float(np.mean(z)))
            return self._projection[1]

        def draw(self, renderer):
            """Draw 2 r wide at the axes' current scale.

            Projects first (once per position and view), so that a blitted frame needs no
            redraw of the axes.
            """
            self.do_3d_projection()
            width = 2.0 * self.radius * points_per_metre(self.axes, renderer)
            self.set_linewidths([max(width, 0.5), min(0.8, max(width / 3.0, 0.3))])
            super().draw(renderer)

    return CapsuleArtist


@functools.cache
def _back_class():
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    class BackPolygons(Poly3DCollection):
        """Polygons drawn before every capsule (the table, the shadows on it)."""

        def do_3d_projection(self):
            super().do_3d_projection()
            return _BACK

        def draw(self, renderer):
            super().do_3d_projection()
            super().draw(renderer)

    return BackPolygons


def capsule_artist(ax, ends: np.ndarray, radius: float, color, alpha: float = 0.45,
                   label: str | None = None):
    """Add one capsule to a 3-D axes: segment ``ends`` (2, 3) [m], radius [m].

    Returns the artist (a ``Line3DCollection``; ``artist.ends``, ``artist.radius``,
    ``artist.set_ends(ends)``).
    """
    artist = _capsule_class()(ends, radius, color, alpha, label=label)
    ax.add_collection3d(artist)
    return artist


def shadow_artist(ax, ends: np.ndarray, radii: np.ndarray, z: float, alpha: float = 0.12):
    """Add the shadows of capsules on the plane at height ``z`` [m] (outlines from above).

    Args:
        ax: A 3-D axes.
        ends: The capsules' segments [m], shape (C, 2, 3).
        radii: Their radii [m], shape (C,).
        z: Height of the plane [m].
        alpha: Opacity.

    Returns:
        One artist for all; ``artist.set_verts(shadow_outlines(ends, radii, z))`` moves it.
    """
    artist = _back_class()(shadow_outlines(ends, radii, z), facecolor=_SHADOW_COLOR,
                           alpha=alpha, linewidths=0, edgecolor="none")
    ax.add_collection3d(artist)
    return artist


def shadow_outlines(ends: np.ndarray, radii: np.ndarray, z: float) -> list[np.ndarray]:
    """Outlines from above of capsules (C, 2, 3) on the plane at height ``z`` [m], (K, 3) each."""
    out = []
    for e, radius in zip(np.asarray(ends, dtype=float), radii, strict=True):
        outline = capsule_outline(e[0, :2], e[1, :2], radius, n=12)
        out.append(np.column_stack((outline, np.full(len(outline), z))))
    return out


def draw_arm_3d(ax, arm, q: np.ndarray, color, alpha: float = 0.45,
                shadow_z: float | None = None) -> tuple[list, list]:
    """Draw one configuration of an arm from URDF: its capsules (and their shadows).

    Args:
        ax: A 3-D axes.
        arm: The arm (``capsule_points``, ``capsule_radii``).
        q: Joint angles [rad], shape (n,).
        color: The arm's colour.
        alpha: Opacity of the capsules.
        shadow_z: Height of the table [m] for the shadows, or None for none.

    Returns:
        The capsule artists (one per capsule, in the arm's order) and the shadows' artist
        (in a list; empty without ``shadow_z``).
    """
    ends = arm.capsule_points(np.asarray(q, dtype=float))
    radii = arm.capsule_radii
    capsules = [capsule_artist(ax, ends[c], radius, color, alpha)
                for c, radius in enumerate(radii)]
    shadows = [] if shadow_z is None else [shadow_artist(ax, ends, radii, shadow_z)]
    return capsules, shadows


def table_height(scenario: Scenario) -> float | None:
    """Height [m] of the plane both bases stand on, or None (a base tilted, or two heights)."""
    bases = [np.asarray(task.arm.base, dtype=float) for task in scenario.robots]
    up = all(np.allclose(b[:3, 2], (0.0, 0.0, 1.0), atol=1e-9) for b in bases)
    if not up or abs(bases[0][2, 3] - bases[1][2, 3]) > 1e-9:
        return None
    return float(bases[0][2, 3])


def workspace_box(points: np.ndarray, pad: float, floor: float | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners [m] of a box around ``points`` (…, 3), ``pad`` [m] around it.

    With ``floor`` (the table's height) the box starts there.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    if floor is not None:
        lo[2] = floor
    height = 0.25 * max(hi[0] - lo[0], hi[1] - lo[1])  # a flat scene still shows its z axis
    if hi[2] - lo[2] < height:
        lo[2] = lo[2] if floor is not None else 0.5 * (lo[2] + hi[2]) - 0.5 * height
        hi[2] = lo[2] + height
    return lo, hi


def set_equal_box(ax, lo: np.ndarray, hi: np.ndarray, zoom: float = 1.0) -> None:
    """Limits ``lo``…``hi`` [m], equal scales on x, y, z, orthographic projection, the view."""
    ax.set_xlim3d(lo[0], hi[0])
    ax.set_ylim3d(lo[1], hi[1])
    ax.set_zlim3d(lo[2], hi[2])
    ranges = [np.ptp(lim) for lim in (ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())]
    ax.set_box_aspect(ranges, zoom=zoom)
    ax.set_proj_type("ortho")
    ax.view_init(**VIEW)


def draw_table(ax, lo: np.ndarray, hi: np.ndarray, z: float):
    """The table: a light rectangle at height ``z`` [m] over the box's x and y; the artist."""
    corners = np.array([[lo[0], lo[1], z], [hi[0], lo[1], z], [hi[0], hi[1], z],
                        [lo[0], hi[1], z]])
    artist = _back_class()([corners], facecolor=_TABLE_COLOR, alpha=0.25, edgecolor="none")
    ax.add_collection3d(artist)
    return artist


def style_axes(ax, fontsize: float = 8.0) -> None:
    """Axis labels [m], small ticks (at most five per axis), light panes."""
    from matplotlib.ticker import MaxNLocator

    ax.set_xlabel("x [m]", fontsize=fontsize, labelpad=-2)
    ax.set_ylabel("y [m]", fontsize=fontsize, labelpad=-2)
    ax.set_zlabel("z [m]", fontsize=fontsize, labelpad=-2)
    ax.tick_params(labelsize=fontsize - 1.5, pad=0)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_pane_color((0.97, 0.97, 0.98, 1.0))
        axis.set_major_locator(MaxNLocator(5))


def plot_workspace_3d(
    scenario: Scenario,
    positions: Sequence[tuple[float, float]] = ((0.0, 0.0), (1.0, 1.0)),
    ax=None,
):
    """Both robots' tool paths, their bases, and the arms at the given (s1, s2) positions.

    The 3-D form of :func:`coordspace.viz.plot_workspace` (which calls it for a scenario of
    ``dimension`` 3). Each capsule of each arm is drawn at each position, the first position
    darker; the tool paths dashed with the start ▶ and the goal ■; the bases ◆; the table
    and the shadows when both bases stand on one horizontal plane (:func:`table_height`).

    Args:
        scenario: A 3-D scenario (arms from URDF).
        positions: (s1, s2) pairs at which to draw the arms; default start and goal.
        ax: A 3-D axes (``fig.add_subplot(projection="3d")``); a new figure when None.

    Returns:
        The list of artists drawn; the capsules are the :func:`capsule_artist` among them,
        robot 1's then robot 2's at the first position, then at the next.

    Raises:
        ModelError: ``ax`` is a 2-D axes.
    """
    check_glyphs(scenario.name, *(task.name for task in scenario.robots))
    if ax is None:
        ax = new_axes_3d()
    require_axes_3d(ax)
    s = np.linspace(0.0, 1.0, 200)
    table = table_height(scenario)
    paths = [task.path.position(s) for task in scenario.robots]
    qs = [[task.joint_path.q(float(pos[r])) for pos in positions]
          for r, task in enumerate(scenario.robots)]
    every = [*paths, *(np.asarray(t.arm.base, dtype=float)[:3, 3] for t in scenario.robots)]
    every += [t.arm.capsule_points(np.asarray(q)) for t, q in zip(scenario.robots, qs,
                                                                      strict=True) if len(q)]
    pad = 0.05 + max(float(np.max(a.capsule_radii, initial=0.0)) for a in scenario.arms)
    lo, hi = workspace_box(np.concatenate([np.reshape(p, (-1, 3)) for p in every]), pad, table)
    artists = []
    if table is not None:
        artists.append(draw_table(ax, lo, hi, table))
    for k in range(len(positions)):
        for r, task in enumerate(scenario.robots):
            capsules, shadows = draw_arm_3d(ax, task.arm, qs[r][k], ROBOT_COLORS[r],
                                            alpha=0.55 if k == 0 else 0.25, shadow_z=table)
            artists += capsules + shadows
    for r, task in enumerate(scenario.robots):
        color, path = ROBOT_COLORS[r], paths[r]
        artists += ax.plot(path[:, 0], path[:, 1], path[:, 2], "--", color=color, lw=1.2,
                           zorder=50, label=f"{robot_label(r, task.name)}: tool path, start ▶, "
                                            "goal ■")
        artists += ax.plot(*path[0], ">", color=color, ms=7, zorder=51)
        artists += ax.plot(*path[-1], "s", color=color, ms=6, zorder=51)
        base = np.asarray(task.arm.base, dtype=float)[:3, 3]
        artists += ax.plot(*base, "D", color=color, mec="black", ms=6, zorder=51)
    ax.plot([], [], "D", color="grey", mec="black", ms=5, label="bases ◆; capsules at the "
            "start (darker) and the goal")
    set_equal_box(ax, lo, hi, zoom=1.1)
    style_axes(ax)
    ax.set_title(plain_text(scenario.name), fontsize=9, **name_font())
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.06), fontsize=7, frameon=False)
    return artists
