"""Figures of a trajectory pair: torques and joint speeds (paper Fig. 7), path speeds, phase planes.

Every function takes ``ax``/``axes`` (None: a new figure) and returns the artists drawn.
"""

from __future__ import annotations

import numpy as np

from coordspace.viz.workspace import (
    ROBOT_COLORS,
    check_glyphs,
    name_font,
    robot_label,
    with_fonts,
)

__all__ = [
    "plot_curve_phase_plane",
    "plot_joint_velocities",
    "plot_path_speeds",
    "plot_phase_plane",
    "plot_torques",
]


def _axes(axes, n: int = 2):
    import matplotlib.pyplot as plt

    if axes is None:
        _, axes = plt.subplots(n, 1, figsize=(7, 2.6 * n), sharex=True)
    return np.atleast_1d(axes)


def _names(trajectory) -> None:
    check_glyphs(*(robot.name for robot in trajectory.robots))


def _per_joint(trajectory, axes, quantity: str, lower, upper, unit: str, title: str):
    _names(trajectory)
    axes = _axes(axes)
    dense = trajectory.dense(4)
    artists = []
    for r, (ax, robot) in enumerate(zip(axes, dense.robots, strict=True)):
        values = getattr(robot, quantity)
        for j in range(values.shape[1]):
            (line,) = ax.plot(dense.t, values[:, j], lw=1.4, label=f"joint {j + 1}")
            artists.append(line)
            lo, hi = lower(r, j), upper(r, j)
            for bound in (lo, hi):
                if np.isfinite(bound):
                    artists.append(ax.axhline(bound, color=line.get_color(), ls="--", lw=0.8))
        ax.set_ylabel(f"{quantity} [{unit}]")
        ax.set_title(f"{title}: {robot_label(r, robot.name)} (dashed: limits)", fontsize=9,
                     **name_font())
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("t [s]")
    return artists


def _joint_limit(trajectory, attr: str, side: int):
    arms = trajectory.system.arms

    def get(r, j):
        limits = getattr(arms[r], attr)
        return np.inf * (1 if side else -1) if limits is None else limits[j][side]

    return get


@with_fonts
def plot_torques(trajectory, axes=None):
    """Joint torques of both robots with their limits (dashed), paper Fig. 7(a)."""
    return _per_joint(trajectory, axes, "tau", _joint_limit(trajectory, "torque_limits", 0),
                      _joint_limit(trajectory, "torque_limits", 1), "N m", "torques")


@with_fonts
def plot_joint_velocities(trajectory, axes=None):
    """Joint velocities of both robots with their limits (dashed), paper Fig. 7(b)."""
    return _per_joint(trajectory, axes, "dq",
                      _joint_limit(trajectory, "joint_velocity_limits", 0),
                      _joint_limit(trajectory, "joint_velocity_limits", 1), "rad/s",
                      "joint velocities")


@with_fonts
def plot_path_speeds(trajectory, ax=None):
    """End-effector speed along each path L_r ṡ_r [m/s] with its limit (eq. 21–22)."""
    import matplotlib.pyplot as plt

    _names(trajectory)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3))
    dense = trajectory.dense(4)
    limits = trajectory.system.limits
    artists = []
    for r, robot in enumerate(dense.robots):
        (line,) = ax.plot(dense.t, limits.path_length[r] * robot.ds, lw=1.4,
                          color=ROBOT_COLORS[r], label=robot_label(r, robot.name))
        artists.append(line)
        if np.isfinite(limits.path_speed[r]):
            artists.append(ax.axhline(limits.path_speed[r], color=line.get_color(), ls="--",
                                      lw=0.8))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("path speed [m/s]")
    ax.set_title("end-effector speed along the paths (dashed: limits)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return artists


@with_fonts
def plot_phase_plane(trajectory, ax=None, limits=None):
    """Each robot's phase plane (s_r, ṡ_r): the motion, and the robot's velocity limit alone.

    One axes for both robots (robot 1 and robot 2 in their colours): the motion, solid, and
    each robot's velocity limit alone, dashed (``limits``, from
    :func:`coordspace.planning.solo_velocity_limits`): a motion touching its dashed curve
    runs at that robot's own limit there. A robot that waits sits at (0, 0), one that has
    finished at (1, 0); ṡ_r = 0 at an interior s_r is a stop (a corner of its path).
    Unlike σ̇ along a curve parameterised by time (constant), this shows how each robot
    moves whatever the curve's parameter.

    Args:
        trajectory: A :class:`~coordspace.timing.Trajectory`.
        ax: Matplotlib axes; a new figure when None.
        limits: Each robot's velocity limit alone, ``(s, caps)``: s shape (n,), caps [1/s]
            shape (2, n) (inf where nothing bounds it); None: not drawn.

    Returns:
        The list of artists drawn (motion of robot 1, of robot 2, then the limits).
    """
    import matplotlib.pyplot as plt

    _names(trajectory)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    dense = trajectory.dense(16)
    artists = []
    for r, robot in enumerate(dense.robots):
        artists += ax.plot(robot.s, robot.ds, color=ROBOT_COLORS[r], lw=1.6,
                           label=f"{robot_label(r, robot.name)}: motion")
    top = max(float(np.max(robot.ds)) for robot in dense.robots)
    if limits is not None:
        s, cap = limits
        for r, robot in enumerate(dense.robots):
            shown = np.where(np.isfinite(cap[r]), cap[r], np.nan)
            if np.any(np.isfinite(shown)):
                artists += ax.plot(s, shown, color=ROBOT_COLORS[r], ls="--", lw=1.0,
                                   label=f"{robot_label(r, robot.name)}: velocity limit alone")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.35 * top if top > 0 else 1.0)
    ax.set_xlabel("s_r: each robot's normalised path parameter")
    ax.set_ylabel("ṡ_r [1/s]")
    ax.set_title(f"phase plane of each robot along {trajectory.curve.label} (method "
                 f"{trajectory.method}, {trajectory.duration:.4f} s)", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return artists


@with_fonts
def plot_curve_phase_plane(trajectory, ax=None):
    """The time scaling's phase plane (σ, σ̇): the motion, the MVC and the controllable set.

    The maximum-velocity curve and the controllable set where the method computes them.
    Meaningful for curves parameterised by geometry (s2 = f(s1)); along a curve parameterised
    by time (the planner's motion curves) σ̇ is constant: see :func:`plot_phase_plane`.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    sol = trajectory.solution
    artists = []
    if sol.controllable is not None:
        lo, hi = (np.sqrt(np.clip(np.nan_to_num(sol.controllable[:, k], posinf=np.nan), 0, None))
                  for k in (0, 1))
        artists.append(ax.fill_between(sol.sigma, lo, hi, color="tab:green", alpha=0.2,
                                       label="controllable set"))
    if sol.max_velocity is not None:
        mvc = np.sqrt(np.clip(np.where(np.isfinite(sol.max_velocity), sol.max_velocity,
                                       np.nan), 0, None))
        artists += ax.plot(sol.sigma, mvc, color="tab:red", lw=1.2,
                           label="maximum-velocity curve")
    artists += ax.plot(sol.sigma, np.sqrt(np.maximum(sol.x, 0)), color="k", lw=1.6,
                       label=f"σ̇(σ), {trajectory.method}")
    top = np.nanmax(np.sqrt(np.maximum(sol.x, 0)))
    ax.set_ylim(0, 1.6 * top if top > 0 else 1)
    ax.set_xlim(0, 1)
    ax.set_xlabel("σ")
    ax.set_ylabel("σ̇ [1/s]")
    ax.set_title(f"phase plane along {trajectory.curve.label}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return artists
