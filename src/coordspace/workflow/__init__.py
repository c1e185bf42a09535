"""The workflow: from a scenario to a plan, its folder, its animation, its report and the demo.

The one place that turns a scenario into results and results into files: the CLI, the
report, the demo and the examples call it. Lower layers never import it; viz only draws what
it is given.
"""

from coordspace.workflow.animation import animate_plan_folder, animation_gif, save_animation
from coordspace.workflow.folders import (
    MAP_FIGURE_BYTES,
    gl1_region_or_note,
    write_map_files,
    write_plan_files,
    write_plan_folder,
)
from coordspace.workflow.plan import PlanOutcome, plan_along, plan_scenario
from coordspace.workflow.report import (
    ReportOutcome,
    build_report,
    report_outcome,
    verify_outcome,
    write_report,
)

__all__ = [
    "MAP_FIGURE_BYTES",
    "PlanOutcome",
    "ReportOutcome",
    "animate_plan_folder",
    "animation_gif",
    "build_report",
    "gl1_region_or_note",
    "plan_along",
    "plan_scenario",
    "report_outcome",
    "save_animation",
    "verify_outcome",
    "write_map_files",
    "write_plan_files",
    "write_plan_folder",
    "write_report",
]
