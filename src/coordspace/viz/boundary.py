"""Figures of GL1's explicit boundary curves (the paper's Fig. 5 and Fig. 6-b)."""

from __future__ import annotations

import numpy as np

from coordspace.cspace.gl1 import GL1Region
from coordspace.cspace.gl1_curves import BoundaryCurve

__all__ = ["plot_boundary_curve", "plot_gl1_boundaries"]

KIND_STYLES = {
    "u=0": {"color": "tab:blue", "linestyle": "--"},
    "u=1": {"color": "tab:blue", "linestyle": "-"},
    "v=0": {"color": "tab:red", "linestyle": "--"},
    "v=1": {"color": "tab:red", "linestyle": "-"},
}


def plot_boundary_curve(curve: BoundaryCurve, ax=None, x_range: tuple[float, float] | None = None,
                        n: int = 400, asymptotes: bool = True):
    """One boundary curve s = A x + B + E/(C x + D) as a function, Fig. 5 style.

    Args:
        curve: The curve.
        ax: Matplotlib axes; a new figure when None.
        x_range: Range of the free variable; default the sub-square's, widened to show the
            vertical asymptote and both branches when there is one.
        n: Samples of the free variable.
        asymptotes: Also draw the vertical asymptote x = −D/C and the oblique one A x + B.

    Returns:
        The list of artists drawn. The y limits are set to frame the curve (it is unbounded
        near the vertical asymptote).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4))
    lo, hi = curve.free_range if x_range is None else x_range
    asym = curve.asymptote
    if x_range is None and asym is not None:
        width = hi - lo
        lo, hi = min(lo, asym - width), max(hi, asym + width)
    x = np.linspace(lo, hi, n)
    if asym is not None and lo < asym < hi:
        x = np.sort(np.append(x, asym))
    y = curve.evaluate(x)
    oblique = curve.F * x * x + curve.A * x + curve.B
    slo, shi = curve.solved_range
    frame = np.concatenate((oblique, [slo, shi]))
    span = max(float(np.ptp(frame)), shi - slo)
    ylim = (float(frame.min()) - span, float(frame.max()) + span)
    y[~((y > ylim[0] - 10 * span) & (y < ylim[1] + 10 * span))] = np.nan
    if asym is not None:
        y[x == asym] = np.nan
    artists = list(ax.plot(x, y, color="black", lw=1.5, label=f"{curve.kind} boundary"))
    if asymptotes:
        artists += ax.plot(x, oblique, color="grey", ls="--", lw=1, label="oblique asymptote")
        if asym is not None:
            artists.append(ax.axvline(asym, color="grey", ls=":", lw=1,
                                      label=f"{curve.free_variable} = −D/C"))
    flo, fhi = curve.free_range
    artists += ax.plot([flo, fhi, fhi, flo, flo], [slo, slo, shi, shi, slo], color="tab:green",
                       lw=0.8, label="sub-square")
    ax.set_ylim(*ylim)
    ax.set_xlabel(curve.free_variable)
    ax.set_ylabel(curve.solved_for)
    x_name = curve.free_variable
    quadratic = f"{curve.F:.3g} {x_name}² + " if curve.F else ""
    ax.set_title(f"{curve.solved_for} = {quadratic}{curve.A:.3g} {x_name} {curve.B:+.3g} "
                 f"{curve.E:+.3g} / ({curve.C:.3g} {x_name} {curve.D:+.3g})", fontsize="small")
    return artists


def plot_gl1_boundaries(region: GL1Region, ax=None, show_region: bool = True,
                        active_only: bool = False, n: int = 128, legend: bool = True):
    """Every analytic boundary curve, clipped to its sub-square, on the CS (s1 → x, s2 → y).

    Args:
        region: An analytic GL1 region (:func:`coordspace.cspace.gl1.gl1_region`).
        ax: Matplotlib axes; a new figure when None.
        show_region: Shade the rasterised region underneath.
        active_only: Draw only the parts of each curve that bound the region (on u = 0, 1
            where 0 ≤ v ≤ 1, on v = 0, 1 where 0 ≤ u ≤ 1).
        n: Samples per curve.
        legend: Add a legend of the curve kinds.

    Returns:
        The list of artists drawn.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 6))
    artists = []
    if show_region:
        artists.append(ax.imshow(region.mask.T, origin="lower", extent=(0, 1, 0, 1),
                                 cmap="Greys", vmin=0, vmax=2.5, interpolation="nearest"))
    model = region.model
    if model is not None:
        for s in model.knots[0][1:-1]:
            artists.append(ax.axvline(s, color="tab:green", lw=0.5, ls=":"))
        for s in model.knots[1][1:-1]:
            artists.append(ax.axhline(s, color="tab:green", lw=0.5, ls=":"))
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
        artists += ax.plot(pts[:, 0], pts[:, 1], lw=1.2, label=kind, **style)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xlabel("s1")
    ax.set_ylabel("s2")
    ax.set_title(f"GL1 boundaries ({region.method})", fontsize="small")
    if legend:
        artists.append(ax.legend(loc="upper left", fontsize="small"))
    return artists
