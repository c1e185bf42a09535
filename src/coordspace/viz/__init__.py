"""Figures (matplotlib is imported inside each function)."""

from coordspace.viz.workspace import capsule_outline, plot_arm, plot_workspace

__all__ = ["capsule_outline", "plot_arm", "plot_workspace"]
