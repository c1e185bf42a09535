"""Figures of GL1's explicit boundary curves (the paper's Fig. 5 and Fig. 6-b)."""

from __future__ import annotations

import numpy as np

from coordspace.cspace.gl1 import GL1Region
from coordspace.cspace.gl1_curves import BoundaryCurve
from coordspace.viz.workspace import with_fonts

__all__ = ["KIND_MEANINGS", "KIND_STYLES", "plot_boundary_curve", "plot_gl1_boundaries"]

KIND_STYLES = {
    "u=0": {"color": "tab:purple", "linestyle": "--"},
    "u=1": {"color": "tab:purple", "linestyle": "-."},
    "v=0": {"color": "tab:brown", "linestyle": "--"},
    "v=1": {"color": "tab:brown", "linestyle": "-."},
}
"""Line style of each kind of boundary: thin dashed, in colours that are neither the collision
region's red, the shading's green nor a curve's colour on the coordination-space map."""

KIND_MEANINGS = {
    "u=0": "the end links cross at robot 1's end effector",
    "u=1": "the end links cross at robot 1's elbow",
    "v=0": "the end links cross at robot 2's end effector",
    "v=1": "the end links cross at robot 2's elbow",
}
"""What each boundary is: u and v are the intersection indices along robot 1's and robot 2's
end link, from the end effector P (0) to the elbow Q (1)."""


def _spaced(kind: str) -> str:
    return kind.replace("=", " = ")


def _view(curve: BoundaryCurve, x_range) -> tuple[float, float]:
    lo, hi = curve.free_range if x_range is None else x_range
    asym = curve.asymptote
    width = hi - lo
    if x_range is None and asym is not None and not lo <= asym <= hi \
            and min(abs(asym - lo), abs(asym - hi)) <= 0.5 * width:
        lo, hi = min(lo, asym - 0.1 * width), max(hi, asym + 0.1 * width)
    return lo, hi


def _sampled(curve: BoundaryCurve, lo: float, hi: float, n: int):
    """The curve sampled on [lo, hi] (its vertical asymptote added where inside), and the view.

    Returns:
        x, y (NaN far outside the view and at the asymptote: the line breaks there) and the
        y limits of the view (lo, hi).
    """
    asym = curve.asymptote
    x = np.linspace(lo, hi, n)
    if asym is not None and lo < asym < hi:
        x = np.sort(np.append(x, asym))
    y = curve.evaluate(x)
    slo, shi = curve.solved_range
    span = shi - slo
    finite = y[np.isfinite(y)]
    ylo = max(min(slo, float(finite.min())) if finite.size else slo, slo - span)
    yhi = min(max(shi, float(finite.max())) if finite.size else shi, shi + span)
    pad = 0.04 * (yhi - ylo)
    ylim = (ylo - pad, yhi + pad)
    y[~((y > ylim[0] - 10 * span) & (y < ylim[1] + 10 * span))] = np.nan
    if asym is not None:
        y[x == asym] = np.nan
    return x, y, ylim


def _draw_asymptotes(ax, curve: BoundaryCurve, x: np.ndarray, view, ylim) -> tuple[list, list]:
    """The oblique and vertical asymptotes that fall in the view.

    Args:
        ax: Matplotlib axes.
        curve: The curve.
        x: Samples of its free variable.
        view: The x range (lo, hi) of the view.
        ylim: Its y range.

    Returns:
        The artists drawn, and the description of each asymptote outside the view.
    """
    lo, hi = view
    asym = curve.asymptote
    x_name, y_name = curve.free_variable, curve.solved_for
    oblique = curve.F * x * x + curve.A * x + curve.B
    artists, outside = [], []
    quadratic = f"{curve.F:.3g} {x_name}² + " if curve.F else ""
    oblique_text = f"{y_name} = {quadratic}{curve.A:.3g} {x_name} {curve.B:+.3g}"
    if np.any((oblique >= ylim[0]) & (oblique <= ylim[1])):
        artists += ax.plot(x, oblique, color="grey", ls="--", lw=1,
                           label=f"oblique asymptote {oblique_text}")
    else:
        outside.append(f"oblique {oblique_text}")
    if asym is not None:
        if lo < asym < hi:
            artists.append(ax.axvline(asym, color="grey", ls=":", lw=1,
                                      label=f"vertical asymptote {x_name} = −D/C = "
                                            f"{asym:.3g}"))
        else:
            outside.append(f"vertical {x_name} = {asym:.3g}")
    return artists, outside


def _boundary_title(curve: BoundaryCurve, outside: list[str]) -> str:
    """The curve's equation, and the asymptotes outside the view where there are any."""
    x_name, y_name = curve.free_variable, curve.solved_for
    title = (f"{y_name} = {curve.F:.3g} {x_name}² + " if curve.F else f"{y_name} = ") + \
        (f"{curve.A:.3g} {x_name} {curve.B:+.3g} {curve.E:+.3g} / ({curve.C:.3g} {x_name} "
         f"{curve.D:+.3g})")
    if outside:
        title += "\nasymptotes outside the view: " + "; ".join(outside)
    return title


@with_fonts
def plot_boundary_curve(curve: BoundaryCurve, ax=None, x_range: tuple[float, float] | None = None,
                        n: int = 400, asymptotes: bool = True):
    """One boundary curve s = A x + B + E/(C x + D) as a function, Fig. 5 style, with a legend.

    The view is the curve's sub-square (its share of the coordination space), widened in x
    to the vertical asymptote only when that lies within half a sub-square width of it, and
    in y to the curve there (at most one sub-square height beyond it on either side).
    Asymptotes outside the view are named in the title rather than drawn.

    Args:
        curve: The curve.
        ax: Matplotlib axes; a new figure when None.
        x_range: Range of the free variable; default as above.
        n: Samples of the free variable.
        asymptotes: Also draw the vertical asymptote x = −D/C and the oblique one A x + B
            (where they fall in the view).

    Returns:
        The list of artists drawn (the curve, the asymptotes in view, the sub-square); the
        legend is ``ax.get_legend()``.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4.5))
    lo, hi = _view(curve, x_range)
    x, y, ylim = _sampled(curve, lo, hi, n)
    x_name, y_name = curve.free_variable, curve.solved_for
    inside = "" if np.any(np.isfinite(curve.points(n))) else " (never inside its sub-square)"
    artists = list(ax.plot(x, y, color="black", lw=1.5,
                           label=f"boundary {_spaced(curve.kind)}: {KIND_MEANINGS[curve.kind]}"
                                 f"{inside}"))
    outside = []
    if asymptotes:
        drawn, outside = _draw_asymptotes(ax, curve, x, (lo, hi), ylim)
        artists += drawn
    flo, fhi = curve.free_range
    slo, shi = curve.solved_range
    artists += ax.plot([flo, fhi, fhi, flo, flo], [slo, slo, shi, shi, slo], color="tab:green",
                       lw=0.8, label=f"sub-square {x_name} ∈ [{flo:g}, {fhi:g}], "
                                     f"{y_name} ∈ [{slo:g}, {shi:g}]")
    ax.set_xlim(lo - 0.03 * (hi - lo), hi + 0.03 * (hi - lo))  # the sub-square's sides show
    ax.set_ylim(*ylim)
    ax.set_xlabel(x_name)
    ax.set_ylabel(y_name)
    ax.set_title(_boundary_title(curve, outside), fontsize="small")
    from coordspace.viz.cspace import legend_below

    legend_below(ax, ncol=1, fontsize=7)  # under the axes: it covers no line
    return artists


@with_fonts
def plot_gl1_boundaries(region: GL1Region, ax=None, show_region: bool = True,
                        active_only: bool = False, n: int = 128, legend: bool = True):
    """Every analytic boundary curve, clipped to its sub-square, on the CS (s1 → x, s2 → y).

    On a coordination-space map of :func:`~coordspace.viz.cspace.plot_cspace` (same axes)
    the map's title, labels and legend stay: the boundaries join its legend whatever
    ``legend`` says, so that one legend explains every line.

    Args:
        region: An analytic GL1 region (:func:`coordspace.cspace.gl1.gl1_region`).
        ax: Matplotlib axes; a new figure when None.
        show_region: Shade the rasterised region underneath.
        active_only: Draw only the parts of each curve that bound the region (on u = 0, 1
            where 0 ≤ v ≤ 1, on v = 0, 1 where 0 ≤ u ≤ 1).
        n: Samples per curve.
        legend: Add a legend of the curve kinds (on a map of its own).

    Returns:
        The list of artists drawn.
    """
    import matplotlib.pyplot as plt

    from coordspace.viz.cspace import cspace_legend, is_cspace_map, legend_below

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    on_map = is_cspace_map(ax)
    artists = []
    if show_region:
        artists.append(ax.imshow(region.mask.T, origin="lower", extent=(0, 1, 0, 1),
                                 cmap="Greys", vmin=0, vmax=2.5, interpolation="nearest"))
        artists += ax.fill([], [], color="0.4", label="GL1 region (grey)")
    model = region.model
    if model is not None:
        label = "GL1 sub-square edges"
        for s in model.knots[0][1:-1]:
            artists.append(ax.axvline(s, color="tab:green", lw=0.5, ls=":", label=label))
            label = None
        for s in model.knots[1][1:-1]:
            artists.append(ax.axhline(s, color="tab:green", lw=0.5, ls=":", label=label))
            label = None
    for kind, style in KIND_STYLES.items():
        chunks = [c.points(n) for c in region.boundary_curves if c.kind == kind]
        if not chunks:
            continue
        gap = np.full((1, 2), np.nan)
        pts = np.concatenate([np.concatenate((p, gap)) for p in chunks])
        if active_only and model is not None:
            pts = pts.copy()
            num_u, num_v, det = model.indices(np.nan_to_num(pts[:, 0]), np.nan_to_num(pts[:, 1]))
            other = (num_v if kind.startswith("u") else num_u) / det
            pts[~((other >= -1e-9) & (other <= 1 + 1e-9))] = np.nan
        if not np.any(np.isfinite(pts[:, 0])):
            continue
        artists += ax.plot(pts[:, 0], pts[:, 1], lw=1.2,
                           label=f"GL1 boundary {_spaced(kind)} ({KIND_MEANINGS[kind]})",
                           **style)
    if on_map:
        cspace_legend(ax)
        return artists
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xlabel("s1")
    ax.set_ylabel("s2")
    ax.set_title(f"GL1 boundaries ({region.method}): the paper's analytic region, end links "
                 "only, d0 = 0", fontsize="small")
    if legend:
        artists.append(legend_below(ax, ncol=1, fontsize="small"))
    return artists
