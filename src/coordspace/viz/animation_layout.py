"""Parts of an animation's figure that the planar and the 3-D animation share."""

from __future__ import annotations

from coordspace.scenario import Scenario

__all__ = ["cspace_axes", "figure_legend"]


def cspace_axes(ax, distance_map, curves, scenario: Scenario) -> dict:
    """The CS map of an animation on ``ax``, with the moving point and its trace (returned)."""
    from coordspace.viz.cspace import plot_cspace

    plot_cspace(distance_map, ax=ax, curves=curves, show_distance=False, legend=None)
    ax.set_title(ax.get_title(), fontsize=6.5)
    ax.tick_params(labelsize=5.5)
    for r, (task, set_label) in enumerate(zip(scenario.robots, (ax.set_xlabel, ax.set_ylabel),
                                              strict=True)):
        set_label(f"s{r + 1}: path parameter of robot {r + 1} ({task.name})", fontsize=6)
    (trace,) = ax.plot([], [], "-", color="black", lw=1.0, label="(s1, s2) so far")
    (point,) = ax.plot([], [], "o", color="black", mec="white", ms=5, zorder=7)
    return {"cs_point": point, "cs_trace": trace}


def figure_legend(fig, axes) -> None:
    """One legend for every axes, in a row under them: it covers neither the arms nor the map."""
    handles, labels = [], []
    for ax in axes:
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0),
               ncol=4 if len(axes) > 1 else 2, fontsize=5.2, markerscale=0.6,
               handlelength=2.0, columnspacing=1.2, frameon=False)
