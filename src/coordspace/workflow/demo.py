"""The embedded demos, end to end, into one folder.

The planar demo (two SCARA arms on crossing paths) writes in one run: the workspace figure,
the coordination-space map (with the paper's analytic GL1 beside the exact map), the paper's
curve s2 = s1² timed exactly, the planner's coordination (planned once), its exports, its
independent verification, one animation and the report. The 3-D demo (``three_d``: two UR5e
arms from URDF on one table, tool paths crossing in an X) writes the same but for the
paper's planar parts (GL1, the curve s2 = s1²). The folder is written whole or not at all.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.defaults import EXPORT_RATE_HZ
from coordspace.workflow.report import ReportOutcome

__all__ = ["DEMO_RESOLUTION", "run_demo"]

DEMO_RESOLUTION = 400
"""Grid points per axis of the demo's map."""


def _write_workspace(scenario, folder: Path) -> None:
    """The workspace figure, both robots at their start and goal, into ``workspace.png``."""
    import matplotlib.pyplot as plt

    from coordspace.io.atomic import save_figure
    from coordspace.viz import plot_workspace

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_subplot(projection="3d" if scenario.dimension == 3 else None)
    plot_workspace(scenario, positions=((0.0, 0.0), (1.0, 1.0)), ax=ax)
    save_figure(fig, folder / "workspace.png")
    plt.close(fig)


def _say_clearances(scenario, cmap, curves: dict, say: Callable[[str], None]) -> None:
    """One line per curve: its sampled minimum distance, certified bound and verdict."""
    from coordspace.cspace.certify import clearance_along

    for label, curve in curves.items():
        c = clearance_along(cmap.space, curve)
        verdict = ("certified clear" if c.is_clear(scenario.safety_margin)
                   else "collides" if c.sampled_minimum <= scenario.safety_margin
                   else "not certified")
        say(f"  along {label}: minimum distance {c.sampled_minimum * 1000:.2f} mm at "
            f"s1 = {c.s1:.4f}, s2 = {c.s2:.4f}; certified lower bound "
            f"{c.lower_bound * 1000:.2f} mm: {verdict}")


def _say_gl1_comparison(scenario, cmap, say: Callable[[str], None]) -> None:
    """The paper's analytic GL1 against the exact end-link region, and what GL1 misses."""
    from coordspace.cspace.gl1_compare import compare_methods

    say("the paper's analytic method GL1 (end links as segments, d0 = 0) against the "
        f"exact end-link intersection region, {DEMO_RESOLUTION} × {DEMO_RESOLUTION} cells:")
    say(textwrap.indent(compare_methods(scenario, resolution=DEMO_RESOLUTION,
                                        repeats=1).table(), "  "))
    say(f"  the exact map (every link pair, capsule radii, d0 = "
        f"{scenario.safety_margin:g} m) has "
        f"{cmap.distance_map.collision_fraction * 100:.2f}% of CS in collision: GL1 sees "
        "end-link intersections only")


def _map_part(scenario, folder: Path, budget: Budget, say: Callable[[str], None]) -> None:
    """The coordination-space map, two curves' clearances, GL1 beside it, the map files."""
    from coordspace.cspace.analysis import map_coordination_space
    from coordspace.text import gl1_line, map_lines
    from coordspace.workflow.folders import MAP_FIGURE_BYTES, gl1_region_or_note, write_map_files

    cmap = map_coordination_space(scenario, resolution=DEMO_RESOLUTION, budget=budget,
                                  check_npz=True, extra_bytes_per_cell=MAP_FIGURE_BYTES)
    for line in map_lines(cmap):
        say(line)
    curves = {"s2 = s1 (straight)": lambda x: (x, x)}
    if scenario.dimension == 2:
        curves["s2 = s1² (the paper's)"] = lambda x: (x, x**2)
    _say_clearances(scenario, cmap, curves, say)
    if scenario.dimension == 2:
        _say_gl1_comparison(scenario, cmap, say)
    gl1, note = gl1_region_or_note(scenario, DEMO_RESOLUTION)
    if gl1 is None:
        say(gl1_line(gl1, note))
    write_map_files(cmap, folder, curves, gl1)


def _plan_part(scenario, folder: Path, text: str, budget: Budget,
               progress: Callable[[float, str], None] | None,
               say: Callable[[str], None]) -> ReportOutcome:
    """The planned part of the demo; returns the report.

    The paper's curve timed (planar demo), the planner's coordination, its exports, their
    independent verification, the animation and the report.
    """
    from coordspace.text import plan_lines
    from coordspace.timing import CoordinationCurve
    from coordspace.verify import verify_plan
    from coordspace.workflow.animation import animation_gif
    from coordspace.workflow.folders import write_plan_files
    from coordspace.workflow.plan import plan_along, plan_scenario
    from coordspace.workflow.report import report_outcome

    if scenario.dimension == 2:
        paper = plan_along(scenario, CoordinationCurve.from_expression("s1**2"), budget=budget)
        for line in plan_lines(paper):
            say(line)
        say("the planner (coordination: auto) beside the paper's s2 = s1²:")
    else:
        say("the planner (coordination: auto):")
    auto = replace(scenario, coordination=replace(scenario.coordination, curve=None))
    outcome = plan_scenario(auto, budget=budget, progress=progress)
    say(outcome.planned.table())
    for line in plan_lines(outcome):
        say(line)
    write_plan_files(outcome, folder, rate=EXPORT_RATE_HZ, scenario_text=text, budget=budget)
    verification = verify_plan(folder, require_manifest=False)
    say(f"independent verification of the {EXPORT_RATE_HZ:g} Hz export: "
        + ("passed" if verification.passed else "FAILED: " + "; ".join(verification.reasons)))
    gif = animation_gif(outcome, budget=budget)
    (folder / "animation.gif").write_bytes(gif)
    return report_outcome(outcome, folder, scenario_text=text, verification=verification,
                          gif=gif, budget=budget)


#: The demo file's coordination line, and what the demo's folder says instead: the plan in it
#: is the planner's (``coordination: auto``), the paper's curve is timed beside it.
DEMO_CURVE_LINE = '  curve: "s1**2"              # s2 as a function of s1'
PLANNED_CURVE_LINE = ("  curve: auto                 # the planner's choice (the demo times "
                      "the paper's s2 = s1**2 beside it)")


def _planned_text(text: str) -> str:
    """The demo scenario's text with the coordination the demo plans: ``curve: auto``.

    So that the folder's ``scenario.yaml`` describes its ``trajectory.csv``: planning it
    again (``coordspace plan DIR/scenario.yaml``) gives the same motion.
    """
    if text.count(DEMO_CURVE_LINE) != 1:
        raise RuntimeError(f"the demo scenario has no line {DEMO_CURVE_LINE!r}")  # our bug
    return text.replace(DEMO_CURVE_LINE, PLANNED_CURVE_LINE)


def run_demo(out: str | Path, *, three_d: bool = False, budget: Budget = DEFAULT_BUDGET,
             progress: Callable[[float, str], None] | None = None,
             say: Callable[[str], None] = print) -> ReportOutcome:
    """Run the demo into folder ``out``; ``say`` receives each line of its account.

    Args:
        out: The folder (written whole or not at all).
        three_d: The 3-D demo (two UR5e arms from URDF) instead of the planar one.
        budget: Limits (memory, output sizes, the plan's duration).
        progress: The planner's progress callback.
        say: Receives each line of the demo's account.

    Returns:
        The report written into ``out`` and its checks (``passed``).
    """
    import matplotlib

    matplotlib.use("Agg")

    from coordspace.io import demo_scenario_path, load_scenario
    from coordspace.io.atomic import write_text
    from coordspace.io.plan_folder import staged_folder
    from coordspace.io.summary import scenario_summary

    out = Path(out)
    source = demo_scenario_path(three_d)
    text = source.read_text(encoding="utf-8")
    scenario = load_scenario(source)
    if three_d:  # its file leaves the coordination to the planner already
        say("coordspace demo --3d: two UR5e arms from URDF on one table, their tool paths "
            "crossing in an X")
    else:
        text = _planned_text(text)
        say("coordspace demo: two SCARA arms on crossing straight paths "
            "(a reconstruction of Lee & Bien's example)")
    say(scenario_summary(scenario))
    with staged_folder(out) as folder:
        write_text(folder / "scenario.yaml", text)
        _write_workspace(scenario, folder)
        _map_part(scenario, folder, budget, say)
        result = _plan_part(scenario, folder, text, budget, progress, say)
    from coordspace.viz.report import REPORT_NAME

    names = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    say(f"wrote {out}/: " + ", ".join(names))
    say(f"the report is at {(out / REPORT_NAME).resolve()}")
    return ReportOutcome(out / REPORT_NAME, result.checks, result.plan)
