# Where should the right robot stand? A cell layout study of the planar demo.
#
# The demo's two SCARA arms (two_scara.yaml, beside this file) with the right robot's base
# moved over a 7 x 7 grid; the planner chooses the coordination of every layout (set:
# coordination: auto; the demo itself plans along its given curve s2 = s1**2). Layouts where
# the right robot cannot reach its path, or leaves its joint limits, are "invalid" rows.
#
#   coordspace study examples/layout_study.yaml -o layout-study            # serial
#   coordspace study examples/layout_study.yaml -o layout-study --workers 2
#   coordspace study examples/layout_study.yaml -o layout-study --dask     # a LocalCluster
#
# Interrupted (Ctrl-C), the same command continues where it stopped.
scenario: two_scara.yaml
set:
  coordination: auto
vary:
  robots[1].base[0]: {range: [0.75, 1.05, 7]}     # [m]
  robots[1].base[1]: {range: [-0.65, -0.35, 7]}   # [m]
combine: product
