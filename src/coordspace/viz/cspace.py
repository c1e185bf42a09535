"""Figures of the coordination space and of the Distance Run-length space (paper Fig. 2)."""

from __future__ import annotations

import weakref
from collections.abc import Mapping

import numpy as np

from coordspace.curves import Curve, as_curve
from coordspace.exceptions import ModelError
from coordspace.viz.workspace import check_glyphs, name_font, robot_label, with_fonts

__all__ = ["CURVE_COLORS", "cspace_legend", "is_cspace_map", "legend_below", "plot_cspace",
           "plot_dr_space"]

_CURVE_STYLES = ("-", "--", "-.", ":")
CURVE_COLORS = ("tab:blue", "tab:orange", "tab:cyan", "tab:gray", "gold", "black")
"""Colours of the curves on the map, in order: none is the region's red, the shading's
green or the colours of the GL1 boundaries (:data:`coordspace.viz.boundary.KIND_STYLES`)."""

REGION_COLOR = "tab:red"
CONTOUR_COLOR = "darkred"

#: σ samples of a drawn curve (its breakpoints are added).
_CURVE_SAMPLES = 400

# the axes holding a coordination-space legend, and where it goes
_LEGENDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _curve_points(curve) -> np.ndarray:
    """(s1, s2) points to draw, shape (K, 2): an array as given, else the curve sampled."""
    if isinstance(curve, (np.ndarray, list, tuple)):
        return np.asarray(curve, dtype=float)
    curve = as_curve(curve)
    sigma = np.unique(np.concatenate((np.linspace(0.0, 1.0, _CURVE_SAMPLES),
                                      np.clip(curve.breakpoints, 0.0, 1.0))))
    smp = curve.evaluate(sigma)
    return np.column_stack((smp.s1 * np.ones_like(sigma), smp.s2 * np.ones_like(sigma)))


def _colorbar_axes(ax):
    """An axes for a colour bar right of ``ax``, as tall as ``ax`` (even at equal aspect)."""
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    return make_axes_locatable(ax).append_axes("right", size="4%", pad=0.12)


def is_cspace_map(ax) -> bool:
    """Whether ``ax`` holds a coordination-space map with its legend (:func:`cspace_legend`)."""
    return ax in _LEGENDS


def cspace_legend(ax, where: str | None = None):
    """(Re)build the one legend of a coordination-space map, with every labelled line on it.

    :func:`plot_cspace` calls it; anything drawn later on the same axes with a label (e.g.
    :func:`~coordspace.viz.boundary.plot_gl1_boundaries` with ``legend=False``) joins the
    legend by calling it again.

    Args:
        ax: The axes of the map.
        where: ``"below"`` (outside the axes, under the x label: it covers nothing),
            ``"inside"`` (upper left, over the map) or ``None`` for the placement used before
            on this axes (``"below"`` the first time).

    Returns:
        The legend.
    """
    where = where or _LEGENDS.get(ax, "below")
    if where not in ("below", "inside"):
        raise ModelError("where", where, "must be 'below' or 'inside'")
    _LEGENDS[ax] = where
    handles, labels = ax.get_legend_handles_labels()
    if where == "inside":
        return ax.legend(handles, labels, loc="upper left", fontsize=7, framealpha=0.8)
    return legend_below(ax, handles, labels, ncol=2, fontsize=7)


def legend_below(ax, handles=None, labels=None, ncol: int = 2, below: float = 0.5, **kwargs):
    """A legend outside ``ax``, centred under it: it covers nothing.

    Its top is ``below`` [in] under the axes' bottom edge (clear of the tick labels and the
    x label); handles and labels default to the axes'.
    """
    from matplotlib.transforms import offset_copy

    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    anchor = offset_copy(ax.transAxes, fig=ax.figure, y=-below, units="inches")
    kwargs.setdefault("framealpha", 0.9)
    return ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                     bbox_transform=anchor, ncol=ncol, borderaxespad=0.0, **kwargs)


def _draw_shading(ax, dmap, extent) -> list:
    """The free space shaded by distance [mm], with its colour bar beside the map."""
    free = np.ma.masked_where(dmap.collision, dmap.distance * 1000.0)
    shading = ax.imshow(free.T, origin="lower", extent=extent, cmap="Greens_r", alpha=0.35,
                        aspect="auto", interpolation="nearest")
    bar = ax.figure.colorbar(shading, cax=_colorbar_axes(ax))
    bar.set_label("free space: distance d between the arms [mm]", fontsize=8)
    bar.ax.tick_params(labelsize=7)
    return [shading]


def _draw_region(ax, dmap, extent) -> list:
    """The collision region d ≤ d0 in red and, where it has one, its boundary d = d0."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Rectangle

    d0 = dmap.safety_margin
    region = np.ma.masked_where(~dmap.collision, np.ones_like(dmap.distance))
    artists = [ax.imshow(region.T, origin="lower", extent=extent, aspect="auto",
                         cmap=ListedColormap([REGION_COLOR]), alpha=0.75,
                         interpolation="nearest")]
    artists.append(ax.add_patch(Rectangle((0, 0), 0, 0, facecolor=REGION_COLOR, alpha=0.75,
                                          label=f"collision region d ≤ d0 = {d0 * 1000:g} mm")))
    if np.any(dmap.collision) and not np.all(dmap.collision):
        artists.append(ax.contour(dmap.s1, dmap.s2, dmap.distance.T, levels=[d0],
                                  colors=CONTOUR_COLOR, linewidths=1.0))
        artists += ax.plot([], [], color=CONTOUR_COLOR, lw=1.0, label="its boundary d = d0")
    return artists


def _draw_uncertain(ax, dmap, certificate) -> list:
    """The certificate's uncertain cells, dotted at their centres."""
    from coordspace.cspace.certify import UNCERTAIN

    artists = []
    ii, jj = np.nonzero(certificate.status == UNCERTAIN)
    if len(ii):
        artists.append(ax.scatter((dmap.s1[ii] + dmap.s1[ii + 1]) / 2,
                                  (dmap.s2[jj] + dmap.s2[jj + 1]) / 2, s=2, c="k",
                                  marker=".", alpha=0.5, linewidths=0))
        artists += ax.plot([], [], ".", color="k", alpha=0.5, ms=4,  # legible in the legend
                           label="uncertain cells (not certified either way)")
    return artists


def _draw_curves(ax, curves: Mapping[str, Curve | object] | None) -> list:
    """Each curve in its style and colour, then the start and goal markers (not clipped)."""
    artists = []
    for k, (label, curve) in enumerate((curves or {}).items()):
        pts = _curve_points(curve)
        artists += ax.plot(pts[:, 0], pts[:, 1], _CURVE_STYLES[k % 4], lw=2,
                           color=CURVE_COLORS[k % len(CURVE_COLORS)], label=label)
    artists += ax.plot([0], [0], "o", color="k", ms=7, clip_on=False, zorder=6,
                       label="start (0, 0)")
    artists += ax.plot([1], [1], "*", color="k", ms=11, clip_on=False, zorder=6,
                       label="goal (1, 1)")
    return artists


def _frame_cspace(ax, names: tuple[str, str] | None, d0: float) -> None:
    """The unit square at equal aspect, the axis labels (robot names) and the title."""
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    first, second = (robot_label(r, names[r]) if names else f"robot {r + 1}" for r in (0, 1))
    font = name_font() if names else {}
    ax.set_xlabel(f"s1: path parameter of {first}", **font)
    ax.set_ylabel(f"s2: path parameter of {second}", **font)
    ax.set_title(f"coordination space: collision region d ≤ {d0 * 1000:g} mm (red)", fontsize=9)


@with_fonts
def plot_cspace(
    dmap,
    ax=None,
    curves: Mapping[str, Curve | object] | None = None,
    certificate=None,
    show_distance: bool = True,
    names: tuple[str, str] | None = None,
    legend: str | None = "below",
):
    """The coordination space: collision region, d = d0 contour, curves, start, goal.

    Every line and colour is explained: the legend names the collision region, its boundary
    d = d0, the uncertain cells, each curve, the start and the goal; a colour bar beside the
    map gives the distance shading in mm. The start (0, 0) and goal (1, 1) markers are drawn
    whole over the axes' corners (not clipped).

    Args:
        dmap: A :class:`~coordspace.cspace.DistanceMap`.
        ax: Matplotlib axes; a new figure when None.
        curves: Label → curve, each a :class:`~coordspace.curves.Curve`, an expression of
            s1, a function σ ↦ (s1, s2) or an array of (s1, s2) points (K, 2), drawn as given.
        certificate: Optional :class:`~coordspace.cspace.CellCertificate`: uncertain cells are
            dotted.
        show_distance: Shade the free space by distance, with a colour bar [mm].
        names: The robots' names as written in the scenario, for the axis labels.
        legend: ``"below"`` the axes (covers nothing; default), ``"inside"`` (upper left) or
            None (no legend; :func:`cspace_legend` adds one later).

    Returns:
        The list of artists drawn (the colour bar is the figure's last axes).
    """
    import matplotlib.pyplot as plt

    if names:
        check_glyphs(*names)
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6.5))
    artists = []
    extent = (dmap.s1[0], dmap.s1[-1], dmap.s2[0], dmap.s2[-1])
    if show_distance and not np.all(dmap.collision):
        artists += _draw_shading(ax, dmap, extent)
    artists += _draw_region(ax, dmap, extent)
    if certificate is not None:
        artists += _draw_uncertain(ax, dmap, certificate)
    artists += _draw_curves(ax, curves)
    _frame_cspace(ax, names, dmap.safety_margin)
    if legend is not None:
        cspace_legend(ax, legend)
    return artists


@with_fonts
def plot_dr_space(dmap, ax=None, stride: int | None = None):
    """The DR space (paper Fig. 2): the surface d(s1, s2), coloured by d, and the plane d = d0.

    A colour bar gives the surface's colours in metres; the plane is red.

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
    surface = ax.plot_surface(g1, g2, d, cmap="viridis", linewidth=0, antialiased=True,
                              alpha=0.9)
    artists = [surface]
    bar = ax.figure.colorbar(surface, ax=ax, shrink=0.6, pad=0.1)
    bar.set_label("distance d [m] (the surface's colour)", fontsize=8)
    d0 = dmap.safety_margin
    artists.append(ax.plot_surface(g1, g2, np.full_like(d, d0), color="tab:red", alpha=0.3,
                                   linewidth=0))
    ax.set_xlabel("s1")
    ax.set_ylabel("s2")
    ax.set_zlabel("d [m]")
    ax.set_title(f"Distance Run-length space: d(s1, s2) and the plane d = d0 = {d0:g} m (red)",
                 fontsize=9)
    return artists
