"""The HTML report: one self-contained ``report.html`` a browser opens from anywhere.

Every figure is embedded as a base64 PNG ``data:`` URI and the animation as a base64 GIF; the
CSS is inline; there is no JavaScript and nothing is fetched (a Content-Security-Policy says
so to the browser). Every user string is escaped.

:func:`render_report` lays out what it is given; :mod:`coordspace.workflow` plans, verifies
and animates a scenario and writes the page.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence

from coordspace.exceptions import ModelError
from coordspace.scenario import Scenario
from coordspace.viz.report_sections import (
    animation_section,
    comparison_section,
    coordination_section,
    esc,
    scenario_section,
    trajectory_section,
    verification_section,
)

__all__ = ["REPORT_NAME", "Progress", "render_report"]

logger = logging.getLogger(__name__)

REPORT_NAME = "report.html"
"""File name of the report inside its output folder."""

Progress = Callable[[float, str], None]
"""Progress callback, as the planner's: ``progress(fraction, message)``, the fraction of the
work done before the step, in [0, 1], and the step's description."""

_CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

_CSS = """
:root { --ink: #1d2330; --muted: #5b6475; --line: #d9dde5; --accent: #1f5fa8; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
       color: var(--ink); background: #f4f5f8; }
header { background: #1d2330; color: #fff; padding: 1.2rem 2rem; }
header h1 { margin: 0; font-size: 1.45rem; font-weight: 600; }
header p { margin: .25rem 0 0; color: #c7ccd8; font-size: .9rem; }
nav { background: #fff; border-bottom: 1px solid var(--line); padding: .5rem 2rem; }
nav a { color: var(--accent); margin-right: 1.2rem; text-decoration: none; font-size: .9rem; }
main { max-width: 1080px; margin: 0 auto; padding: 1rem 2rem 3rem; }
section { background: #fff; border: 1px solid var(--line); border-radius: 8px;
          padding: 1rem 1.4rem; margin: 1.2rem 0; }
h2 { margin: 0 0 .6rem; font-size: 1.15rem; color: var(--accent); }
pre { background: #f6f7f9; border: 1px solid var(--line); border-radius: 6px;
      padding: .7rem .9rem; overflow-x: auto; font-size: .8rem; line-height: 1.4; }
figure { margin: .6rem 0; text-align: center; }
figure img { max-width: 100%; height: auto; border: 1px solid var(--line); border-radius: 4px; }
figcaption { color: var(--muted); font-size: .82rem; margin-top: .3rem; }
.grid { display: grid; grid-template-columns: repeat(auto-fit, minmax(460px, 1fr)); gap: .6rem; }
table { border-collapse: collapse; width: 100%; font-size: .88rem; margin: .4rem 0; }
th, td { border-bottom: 1px solid var(--line); padding: .35rem .6rem; text-align: left;
         vertical-align: top; }
th { background: #f0f2f6; font-weight: 600; }
td { font-variant-numeric: tabular-nums; }
ul { margin: .4rem 0; padding-left: 1.2rem; }
li { margin: .15rem 0; }
.missing, .note { color: var(--muted); font-style: italic; }
.badge { display: inline-block; min-width: 3.2rem; text-align: center; border-radius: 10px;
         padding: 0 .5rem; font-size: .78rem; font-weight: 600; color: #fff; }
.badge.pass { background: #2e7d32; } .badge.fail { background: #c62828; }
.badge.info { background: #78849a; }
dl.key { display: grid; grid-template-columns: max-content 1fr; gap: .2rem 1rem; margin: 0; }
dl.key dt { color: var(--muted); } dl.key dd { margin: 0; font-weight: 600; }
"""

_SECTIONS = (("overview", "Overview"), ("scenario", "Scenario"), ("animation", "Motion"),
             ("cspace", "Coordination space"), ("comparison", "Methods"),
             ("trajectory", "Trajectory"), ("verification", "Verification"))


def _curves(plan, trajectory) -> dict:
    """Label → curve for the CS map: from ``plan``, else the trajectory's curve."""
    if isinstance(plan, Mapping):
        return dict(plan)
    if hasattr(plan, "best"):  # a planner result: the chosen candidate, then the baselines
        candidates = (plan.best, *getattr(plan, "baselines", ()))
        return {f"{c.method} (chosen)" if c is plan.best else c.method: c.curve
                for c in candidates if getattr(c, "curve", None) is not None}
    if plan is not None:
        return {str(getattr(plan, "label", "chosen curve")): plan}
    if trajectory is not None:
        curve = getattr(getattr(trajectory, "system", None), "curve", None)
        if curve is not None:
            return {trajectory.curve.label: curve}
    return {}


def _gif(animation_gif) -> bytes | None:
    if animation_gif is None:
        return None
    if not isinstance(animation_gif, (bytes, bytearray)):
        raise ModelError("animation_gif", type(animation_gif).__name__,
                         "must be the bytes of a GIF file")
    data = bytes(animation_gif)
    if not data.startswith((b"GIF87a", b"GIF89a")):
        raise ModelError("animation_gif", f"{data[:6]!r}…", "must be a GIF file or its bytes")
    return data


def _overview(scenario: Scenario, plan, trajectory, verification, comparison) -> str:
    items = [("scenario", scenario.name),
             ("robots", " and ".join(f"robot {r + 1} ({t.name})"
                                     for r, t in enumerate(scenario.robots))),
             ("safety margin", f"{scenario.safety_margin * 1000:g} mm")]
    if trajectory is not None:
        items += [("curve", trajectory.curve.label),
                  ("makespan", f"{trajectory.duration:.4f} s ({trajectory.method})")]
    lower_bound = getattr(plan, "lower_bound", None)
    if lower_bound is not None:
        items.append(("lower bound T_lb", f"{lower_bound:.4f} s"))
    if trajectory is not None and lower_bound:
        items.append(("gap to T_lb", f"{(trajectory.duration / lower_bound - 1) * 100:.2f} %"))
    order_lines = getattr(plan, "order_lines", None)
    if order_lines is not None:  # the planner's: winning order, its bound, the gap
        for key, line in zip(("passing order", "optimality bound", "optimality gap"),
                             order_lines(), strict=True):
            items.append((key, line))
    if comparison:
        items.append(("methods compared", str(len(comparison))))
    if verification is not None and not hasattr(verification, "lines"):
        rows = list(verification)
        checks = [bool(p) for _, p, _ in rows if p is not None]
        items.append(("checks passed", f"{sum(checks)} of {len(checks)}"))
    elif verification is not None and isinstance(getattr(verification, "passed", None), bool):
        items.append(("verification", "passed" if verification.passed else "FAILED"))
    body = "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in items)
    return f'<section id="overview"><h2>Overview</h2><dl class="key">{body}</dl></section>'


def render_report(
    scenario: Scenario,
    *,
    plan=None,
    trajectory=None,
    verification=None,
    coordination_map=None,
    comparison: Sequence | None = None,
    animation_gif=None,
    progress: Progress | None = None,
) -> str:
    """The report's HTML text: one self-contained page.

    :func:`coordspace.workflow.write_report` writes it.
    Each section shows what it is given, or says that it is missing.

    Args:
        scenario: The scenario (summary, workspace figure).
        plan: What was chosen: a planner result (:class:`~coordspace.planning.PlanResult`,
            anything with ``best`` (``method``, ``curve``, ``trajectory``), ``baselines``,
            ``lower_bound``, ``rows``, ``coordination_map``: its curves go on the CS map and it
            supplies the trajectory, map and comparison not given); or a mapping label →
            curve (σ ↦ (s1, s2), or (K, 2) points), the chosen one first; or one curve (its
            ``label`` names it). Default: the trajectory's curve.
        trajectory: A :class:`~coordspace.timing.Trajectory`: torque, joint-velocity and
            path-speed profiles, the phase plane, the saturation.
        verification: Rows ``(check, passed, detail)`` (passed: True, False, or None for
            information), or anything with a ``lines()`` method (and optionally ``passed``).
        coordination_map: A :class:`~coordspace.cspace.CoordinationMap`.
        comparison: Rows, mappings (or objects) with the keys of
            :data:`~coordspace.viz.report_sections.COMPARISON_COLUMNS`: ``method``,
            ``makespan_s``, ``gap_to_lower_bound`` (a fraction), ``min_clearance_m``,
            ``planning_time_s``, optional ``note``.
        animation_gif: The animation as a GIF's bytes (:func:`~coordspace.viz.movie.
            render_animation`).
        progress: Called before each section (see :data:`Progress`).

    Returns:
        The HTML text.
    """
    from coordspace._version import __version__

    if hasattr(plan, "best"):  # a planner result fills in what is not given
        trajectory = trajectory if trajectory is not None else plan.best.trajectory
        coordination_map = (coordination_map if coordination_map is not None
                            else getattr(plan, "coordination_map", None))
        comparison = comparison if comparison is not None else getattr(plan, "rows", None)
    if verification is not None and not hasattr(verification, "lines"):
        verification = [tuple(row) for row in verification]
    gif = _gif(animation_gif)
    steps = (("scenario", lambda: scenario_section(scenario)),
             ("animation", lambda: animation_section(gif)),
             ("coordination space", lambda: coordination_section(
                 coordination_map, _curves(plan, trajectory))),
             ("method comparison", lambda: comparison_section(
                 comparison, getattr(plan, "lower_bound", None))),
             ("trajectory figures", lambda: trajectory_section(trajectory)),
             ("verification", lambda: verification_section(verification)))
    parts = [_overview(scenario, plan, trajectory, verification, comparison)]
    for k, (name, make) in enumerate(steps):
        if progress is not None:
            progress(k / len(steps), f"report: {name}")
        parts.append(make())
    nav = "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t in _SECTIONS)
    title = f"coordspace report: {scenario.name}"
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f'<meta http-equiv="Content-Security-Policy" content="{_CSP}">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{esc(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<header><h1>{esc(title)}</h1><p>coordspace {esc(__version__)}: collision-free, "
        "minimum-time coordination of two robot arms</p></header>\n"
        f"<nav>{nav}</nav>\n<main>\n" + "\n".join(parts) + "\n</main>\n</body>\n</html>\n"
    )
