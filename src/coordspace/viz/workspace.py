"""Figures of the workspace: both arms as capsules over their end-effector paths."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from coordspace.scenario import Scenario

__all__ = ["capsule_outline", "plain_text", "plot_arm", "plot_workspace"]

ROBOT_COLORS = ("tab:blue", "tab:orange")


def plain_text(text: str) -> str:
    """User text (names) as matplotlib shows it literally: ``$`` would start mathtext."""
    return str(text).replace("$", r"\$")


def capsule_outline(p: np.ndarray, q: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    """Outline of the capsule around segment p–q [m], shape (2n+1, 2), closed."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    angle = np.arctan2(d[1], d[0]) if np.any(d) else 0.0
    half = np.linspace(-np.pi / 2, np.pi / 2, n)
    cap_q = q + radius * np.stack((np.cos(angle + half), np.sin(angle + half)), axis=1)
    cap_p = p + radius * np.stack((np.cos(angle + np.pi + half), np.sin(angle + np.pi + half)),
                                  axis=1)
    outline = np.vstack((cap_q, cap_p))
    return np.vstack((outline, outline[:1]))


def plot_arm(ax, arm, q: np.ndarray, color: str, alpha: float = 0.35, label: str | None = None):
    """Draw one arm configuration (capsules and joint points); returns the artists."""
    pts = arm.forward_kinematics(np.asarray(q, float))
    artists = []
    for j, radius in enumerate(arm.radii):
        if radius > 0:
            o = capsule_outline(pts[j], pts[j + 1], radius)
            artists += ax.fill(o[:, 0], o[:, 1], color=color, alpha=alpha, lw=0)
    artists += ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=1.5, ms=3, label=label)
    return artists


def plot_workspace(
    scenario: Scenario,
    positions: Sequence[tuple[float, float]] = ((0.0, 0.0), (1.0, 1.0)),
    ax=None,
):
    """Both robots' paths, with the arms drawn at the given (s1, s2) positions.

    Args:
        scenario: The scenario.
        positions: (s1, s2) pairs at which to draw the arms; default start and goal.
        ax: Matplotlib axes; a new figure when None.

    Returns:
        The list of artists drawn.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    artists = []
    s = np.linspace(0.0, 1.0, 200)
    for r, task in enumerate(scenario.robots):
        color = ROBOT_COLORS[r]
        path = task.path.position(s)
        artists += ax.plot(path[:, 0], path[:, 1], "--", color=color, lw=1,
                           label=f"robot {r + 1} ({plain_text(task.name)}) path")
        artists += ax.plot(*path[0], ">", color=color, ms=7)
        artists += ax.plot(*path[-1], "s", color=color, ms=6)
        for k, pos in enumerate(positions):
            q = task.joint_path.q(pos[r])
            artists += plot_arm(ax, task.arm, q, color, alpha=0.15 + 0.3 * (k == 0))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(plain_text(scenario.name), fontsize=9)
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return artists
