"""Figures (matplotlib is imported inside each function).

:func:`plot_workspace` draws planar scenarios in 2-D and scenarios of arms from URDF in 3-D
(:func:`plot_workspace_3d`, on a 3-D axes).
"""

from coordspace.viz.workspace import capsule_outline, plot_arm, plot_workspace
from coordspace.viz.workspace3d import plot_workspace_3d

__all__ = ["capsule_outline", "plot_arm", "plot_workspace", "plot_workspace_3d"]
