"""The sections of the HTML report: figures as PNG data URIs, tables, every string escaped.

Each ``*_section`` function returns one ``<section>`` of HTML. matplotlib is imported inside
the functions; figures are plain :class:`matplotlib.figure.Figure` objects with an Agg canvas
(no pyplot), drawn with mathtext off so that a ``$`` in a name stays a dollar sign.
"""

from __future__ import annotations

import base64
import contextlib
import io
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from html import escape

import numpy as np

__all__ = [
    "COMPARISON_COLUMNS",
    "animation_section",
    "comparison_section",
    "coordination_section",
    "data_uri",
    "esc",
    "figure",
    "figure_data_uri",
    "scenario_section",
    "section",
    "trajectory_section",
    "verification_section",
]


def _number(fmt: str, scale: float = 1.0) -> Callable[[object], str]:
    def format_value(value) -> str:
        if isinstance(value, (int, float, np.floating, np.integer)):
            return format(float(value) * scale, fmt) if math.isfinite(value) else "—"
        if value is None:
            return "—"
        return str(value)

    return format_value


COMPARISON_COLUMNS: tuple[tuple[str, str, Callable[[object], str]], ...] = (
    ("method", "method", lambda v: "—" if v is None else str(v)),
    ("makespan_s", "makespan [s]", _number(".4f")),
    ("gap_to_lower_bound", "gap to the lower bound [%]", _number(".2f", 100.0)),
    ("min_clearance_m", "certified minimum clearance [mm]", _number(".2f", 1000.0)),
    ("planning_time_s", "planning time [s]", _number(".3f")),
    ("lower_bound_s", "proven lower bound of its class [s]", _number(".6f")),
    ("note", "note", lambda v: "" if v is None else str(v)),
)
"""Keys of a comparison row, their column headers and formats. ``gap_to_lower_bound`` is a
fraction (0.05: 5 % above T_lb); ``lower_bound_s`` bounds the makespan of every motion of the
row's class (the planner's: of every coordination); a missing key, None, inf or nan shows as
a dash
(the rows of :attr:`coordspace.planning.PlanResult.rows`, :class:`~coordspace.planning.
ComparisonRow`, have these fields)."""


def esc(text: object) -> str:
    """``text`` as HTML text (``&``, ``<``, ``>`` and both quotes escaped)."""
    return escape(str(text), quote=True)


@contextlib.contextmanager
def figure(figsize: tuple[float, float]) -> Iterator:
    """A new figure (Agg canvas, mathtext off) inside a ``with``."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"text.parse_math": False}):
        fig = Figure(figsize=figsize)
        FigureCanvasAgg(fig)
        yield fig


def data_uri(data: bytes, mime: str) -> str:
    """``data:`` URI of ``data`` (base64)."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def figure_data_uri(fig, dpi: float = 100) -> str:
    """A figure as a PNG ``data:`` URI."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return data_uri(buf.getvalue(), "image/png")


def _img(uri: str, alt: str, caption: str | None = None, css: str = "figure") -> str:
    cap = f"<figcaption>{esc(caption)}</figcaption>" if caption else ""
    return f'<figure class="{css}"><img src="{uri}" alt="{esc(alt)}">{cap}</figure>'


def _missing(what: str) -> str:
    return f'<p class="missing">{esc(what)}</p>'


def _list(lines: Sequence[str]) -> str:
    return "<ul>" + "".join(f"<li>{esc(line)}</li>" for line in lines) + "</ul>"


def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], raw: bool = False) -> str:
    """A table; cells are escaped unless ``raw`` (then the caller escaped them)."""
    head = "".join(f"<th>{esc(h)}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{c if raw else esc(c)}</td>" for c in row) + "</tr>"
                   for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def section(anchor: str, title: str, body: str) -> str:
    """One ``<section>`` with its heading; ``body`` is HTML already escaped."""
    return f'<section id="{esc(anchor)}"><h2>{esc(title)}</h2>{body}</section>'


def scenario_section(scenario) -> str:
    """The scenario summary and the workspace at the start and the goal.

    In 3-D for arms from URDF (:func:`~coordspace.viz.workspace3d.plot_workspace_3d`).
    """
    from coordspace.io.summary import scenario_summary
    from coordspace.viz.workspace import plot_workspace

    spatial = scenario.dimension == 3
    with figure((6.5, 6.0) if spatial else (5.5, 5.0)) as fig:
        ax = fig.add_subplot(projection="3d") if spatial else fig.subplots()
        plot_workspace(scenario, positions=((0.0, 0.0), (1.0, 1.0)), ax=ax)
        ax.set_title("workspace: both arms at the start (darker) and the goal", fontsize=9)
        uri = figure_data_uri(fig)
    what = ("3-D workspace: both arms' collision capsules at the start (darker) and the goal, "
            "their tool paths and bases" if spatial
            else "workspace: both arms at the start and at the goal")
    caption = ("Orthographic view, equal scales on x, y and z: each capsule shows with its "
               "true radius; grey: the table and the capsules' shadows on it."
               if spatial else None)
    body = (f"<pre>{esc(scenario_summary(scenario))}</pre>" + _img(uri, what, caption))
    return section("scenario", "Scenario", body)


def animation_section(gif: bytes | None) -> str:
    """The motion, as an embedded GIF."""
    if gif is None:
        return section("animation", "Motion", _missing("No animation (no trajectory)."))
    return section("animation", "Motion", _img(
        data_uri(gif, "image/gif"), "animation of both arms and of the point in the "
        "coordination space", "Both arms as capsules along their paths, the minimum capsule "
        "distance, and (right) the point (s1(t), s2(t)) in the coordination space.", "wide"))


def coordination_section(cmap, curves: Mapping | None) -> str:
    """The CS map with the chosen curve and the baselines, and its figures."""
    from coordspace.viz.cspace import plot_cspace

    if cmap is None:
        return section("cspace", "Coordination space", _missing("Not mapped."))
    curves = dict(curves or {})
    if cmap.monotone.exists:
        curves.setdefault("certified free, widest clearance", cmap.monotone.points)
    with figure((6.0, 5.5)) as fig:
        ax = fig.subplots()
        plot_cspace(cmap.distance_map, ax=ax, curves=curves, certificate=cmap.certificate)
        uri = figure_data_uri(fig)
    caption = ("Red: collision region d ≤ d0; green shading: distance; dots: uncertain cells. "
               + ("Curves: " + "; ".join(curves) + "." if curves else ""))
    lines = list(cmap.summary())
    scenario = getattr(getattr(cmap, "space", None), "scenario", None)
    if getattr(scenario, "dimension", 2) == 3:
        lines.append("GL1 (the paper's analytic method) does not apply: it is for planar "
                     "two-link arms; this map is sampled and certified over the capsules")
    return section("cspace", "Coordination space",
                   _img(uri, "coordination space with the curves", caption) + _list(lines))


def _cell(row, key: str):
    if isinstance(row, Mapping):
        return row.get(key)
    return getattr(row, key, None)


def comparison_section(rows: Sequence | None, lower_bound: float | None = None) -> str:
    """The method comparison table (rows: mappings or objects with the column keys).

    Args:
        rows: The rows.
        lower_bound: The makespan lower bound T_lb [s] the gaps refer to, if known.
    """
    if not rows:
        return section("comparison", "Method comparison", _missing("No methods compared."))
    present = [c for c in COMPARISON_COLUMNS
               if c[0] != "note" or any(_cell(r, "note") for r in rows)]
    cells = [[fmt(_cell(row, key)) for key, _, fmt in present] for row in rows]
    bound = ("" if lower_bound is None else
              f"Lower bound T_lb = max(T1*, T2*) = {lower_bound:.4f} s (each robot alone). ")
    return section("comparison", "Method comparison",
                   _table([header for _, header, _ in present], cells)
                   + f'<p class="note">{esc(bound)}Certified minimum clearance: a guaranteed '
                     "lower bound of the capsule distance along the whole curve; negative: the "
                     "curve collides.</p>")


def trajectory_section(trajectory) -> str:
    """Duration, method, saturation, and the torque, velocity, path-speed and phase figures."""
    from coordspace.viz.timing import (
        plot_joint_velocities,
        plot_path_speeds,
        plot_phase_plane,
        plot_torques,
    )

    if trajectory is None:
        return section("trajectory", "Trajectory", _missing("No trajectory."))
    sat = trajectory.saturation()
    lines = [f"along {trajectory.curve.label}: duration {trajectory.duration:.6f} s, method "
             f"{trajectory.method}, {len(trajectory.t)} knots",
             f"a torque saturated {sat.torque_saturated * 100:.1f} % of the time, only a "
             f"velocity or path-speed limit active {sat.velocity_limited * 100:.1f} %, neither "
             f"{sat.neither * 100:.1f} % (the paper: one joint always saturated)"]
    figures = []
    for title, plot, rows in (("joint torques (dashed: limits)", plot_torques, 2),
                              ("joint velocities (dashed: limits)", plot_joint_velocities, 2),
                              ("end-effector path speeds", plot_path_speeds, 1),
                              ("phase plane", plot_phase_plane, 1)):
        with figure((7.0, 5.0 if rows == 2 else 3.2)) as fig:
            axes = fig.subplots(rows, 1, sharex=True) if rows == 2 else fig.subplots()
            plot(trajectory, axes)
            figures.append(_img(figure_data_uri(fig), title, title))
    return section("trajectory", "Trajectory",
                   _list(lines) + '<div class="grid">' + "".join(figures) + "</div>")


def _badge(passed) -> str:
    if passed is None:
        return '<span class="badge info">info</span>'
    return ('<span class="badge pass">pass</span>' if passed
            else '<span class="badge fail">FAIL</span>')


def verification_section(verification) -> str:
    """Verification results: rows (check, passed, detail), or anything with ``lines()``."""
    if verification is None:
        return section("verification", "Verification", _missing("Not verified."))
    if hasattr(verification, "lines"):
        passed = getattr(verification, "passed", None)
        head = f"<p>{_badge(passed)}</p>" if isinstance(passed, bool) else ""
        body = head + f"<pre>{esc(chr(10).join(str(x) for x in verification.lines()))}</pre>"
        return section("verification", "Verification", body)
    rows = [(_badge(None if passed is None else bool(passed)), esc(check), esc(detail))
            for check, passed, detail in verification]
    if not rows:
        return section("verification", "Verification", _missing("No checks."))
    return section("verification", "Verification",
                   _table(["result", "check", "detail"], rows, raw=True))
