"""Figures of the coordination space and of the Distance Run-length space (paper Fig. 2)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

__all__ = ["plot_cspace", "plot_dr_space"]

Curve = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
_CURVE_STYLES = ("-", "--", "-.", ":")


def plot_cspace(
    dmap,
    ax=None,
    curves: Mapping[str, Curve | np.ndarray] | None = None,
    certificate=None,
    show_distance: bool = True,
):
    """The coordination space: collision region filled, d = d0 contour, curves, start, goal.

    Args:
        dmap: A :class:`~coordspace.cspace.DistanceMap`.
        ax: Matplotlib axes; a new figure when None.
        curves: Label → curve, each either σ ↦ (s1, s2) or an array of (s1, s2) points (K, 2).
        certificate: Optional :class:`~coordspace.cspace.CellCertificate`: uncertain cells are
            hatched.
        show_distance: Shade the free space by distance.

    Returns:
        The list of artists drawn.
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5))
    artists = []
    extent = (dmap.s1[0], dmap.s1[-1], dmap.s2[0], dmap.s2[-1])
    d0 = dmap.safety_margin
    if show_distance:
        free = np.ma.masked_where(dmap.collision, dmap.distance)
        artists.append(ax.imshow(free.T, origin="lower", extent=extent, cmap="Greens_r",
                                 alpha=0.35, aspect="auto", interpolation="nearest"))
    region = np.ma.masked_where(~dmap.collision, np.ones_like(dmap.distance))
    artists.append(ax.imshow(region.T, origin="lower", extent=extent, aspect="auto",
                             cmap=ListedColormap(["tab:red"]), alpha=0.75,
                             interpolation="nearest"))
    artists.append(ax.contour(dmap.s1, dmap.s2, dmap.distance.T, levels=[d0], colors="darkred",
                              linewidths=1.0))
    if certificate is not None:
        from coordspace.cspace.certify import UNCERTAIN

        ii, jj = np.nonzero(certificate.status == UNCERTAIN)
        if len(ii):
            artists.append(ax.scatter((dmap.s1[ii] + dmap.s1[ii + 1]) / 2,
                                      (dmap.s2[jj] + dmap.s2[jj + 1]) / 2, s=2, c="k",
                                      marker=".", alpha=0.5, linewidths=0,
                                      label="uncertain cells"))
    sigma = np.linspace(0.0, 1.0, 400)
    for k, (label, curve) in enumerate((curves or {}).items()):
        pts = np.asarray(curve) if not callable(curve) else np.column_stack(curve(sigma))
        artists += ax.plot(pts[:, 0], pts[:, 1], _CURVE_STYLES[k % 4], lw=2, label=label)
    artists += ax.plot([0], [0], "o", color="k", ms=7, label="start (0, 0)")
    artists += ax.plot([1], [1], "*", color="k", ms=11, label="goal (1, 1)")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xlabel("s1 (robot 1's path)")
    ax.set_ylabel("s2 (robot 2's path)")
    ax.set_title(f"coordination space: collision region d ≤ {d0 * 1000:g} mm (red)", fontsize=9)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    return artists


def plot_dr_space(dmap, ax=None, stride: int | None = None):
    """The DR space: the surface d(s1, s2) with the plane d = d0 (paper Fig. 2).

    Args:
        dmap: A :class:`~coordspace.cspace.DistanceMap`.
        ax: A 3-D matplotlib axes; a new figure when None.
        stride: Plot every stride-th grid point (default: about 80 per axis).

    Returns:
        The list of artists drawn.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=(6.5, 5))
        ax = fig.add_subplot(projection="3d")
    step = stride or max(1, len(dmap.s1) // 80)
    s1, s2 = dmap.s1[::step], dmap.s2[::step]
    d = dmap.distance[::step, ::step]
    g1, g2 = np.meshgrid(s1, s2, indexing="ij")
    artists = [ax.plot_surface(g1, g2, d, cmap="viridis", linewidth=0, antialiased=True,
                               alpha=0.9)]
    d0 = dmap.safety_margin
    artists.append(ax.plot_surface(g1, g2, np.full_like(d, d0), color="tab:red", alpha=0.3,
                                   linewidth=0))
    ax.set_xlabel("s1")
    ax.set_ylabel("s2")
    ax.set_zlabel("d [m]")
    ax.set_title(f"Distance Run-length space: d(s1, s2) and the plane d = {d0:g} m", fontsize=9)
    return artists
