"""Figures of a layout study: a heat map of makespan over two varied parameters, a best table.

Both take the study's rows as plain data (one mapping per variant, the columns of
``results.csv``) and draw or format what they are given; they write no file. Several rows in
one cell of the map (more varied parameters than the two shown, or a zip study repeating a
pair) are drawn as one, by the precedence ``planned > deadlock > invalid > error``
(:data:`STATUSES`): the planned row of least makespan (ties: the lower variant index), else
the first status present; a row marked planned without a finite makespan counts as an error.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from coordspace.viz.workspace import plain_text, with_fonts

__all__ = ["STATUSES", "study_best_table", "study_heatmap"]

STATUSES = ("planned", "deadlock", "invalid", "error")
"""A variant's statuses, in the precedence a cell of the map uses (first present wins)."""

#: face colour, hatch and the label written in the cell, for the cells without a makespan
_STATUS_STYLES = {
    "deadlock": {"facecolor": "tab:red", "hatch": "xx", "alpha": 0.6},
    "invalid": {"facecolor": "0.75", "hatch": "//", "alpha": 0.9},
    "error": {"facecolor": "tab:pink", "hatch": "..", "alpha": 0.7},
}
_MISSING = "—"
_LABEL_BOX = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none"}
#: cells beyond which values are no longer written in the cells (colours and hatches remain)
_MAX_WRITTEN = 400
#: tick labels beyond which only every k-th is shown
_MAX_TICKS = 20
#: field paths whose unit is known (matched on the whole path)
_UNITS = ((re.compile(r"robots\[\d+\]\.base\[\d+\]"), "m"), (re.compile(r"safety_margin"), "m"))


@dataclass(frozen=True)
class _Axis:
    """One axis of the map: its parameter, the values' keys in display order, their labels."""

    name: str
    keys: tuple
    labels: tuple[str, ...]

    def index(self, value) -> int:
        return self.keys.index(_key(value))


@dataclass(frozen=True)
class _Cell:
    """What one cell of the map shows: its status, the row drawn, how many rows fell in it."""

    status: str
    row: Mapping
    count: int


def _is_number(value) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and not math.isnan(float(value)))


def _key(value):
    """A hashable key of a parameter's value: numbers as floats, lists as tuples."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, (list, tuple)):
        return tuple(_key(v) for v in value)
    try:
        hash(value)
    except TypeError:  # a mapping, a set: its text
        return repr(value)
    return value


def _label(value) -> str:
    if _is_number(value):
        return f"{float(value):.4g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_label(v) for v in value) + "]"
    return str(value)


def _axis(rows: Sequence[Mapping], name: str) -> _Axis:
    """Numeric values sorted ascending; any other values in order of first appearance."""
    values = [row[name] for row in rows]
    first: dict = {}
    for value in values:
        first.setdefault(_key(value), value)
    keys = tuple(sorted(first)) if all(_is_number(v) for v in values) else tuple(first)
    return _Axis(name, keys, tuple(plain_text(_label(first[k])) for k in keys))


def _makespan(row: Mapping) -> float:
    return _float(row.get("makespan_s"))


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _status(row: Mapping) -> str:
    """The row's status; planned without a finite makespan counts as an error."""
    planned = row["status"] == "planned"
    return "error" if planned and not math.isfinite(_makespan(row)) else row["status"]


def _check_rows(rows: Sequence[Mapping], needed: Sequence[str]) -> None:
    if len(rows) == 0:
        raise ValueError("rows is empty: a study figure needs at least one variant")
    for i, row in enumerate(rows):
        for key in ("variant", "status", *needed):
            if key not in row:
                raise ValueError(f"row {i} (variant {row.get('variant', '?')}) has no column "
                                 f"{key!r}")
        if row["status"] not in STATUSES:
            raise ValueError(f"row {i} (variant {row['variant']}): status {row['status']!r} "
                             f"is not one of {', '.join(STATUSES)}")


def _choose_axes(parameters: Sequence[str], x: str | None, y: str | None):
    parameters = list(parameters)
    if not parameters:
        raise ValueError("parameters is empty: name the varied field paths")
    valid = ", ".join(parameters)
    x = parameters[0] if x is None else x
    if y is None and len(parameters) > 1:
        y = parameters[1] if x != parameters[1] else parameters[0]
    for axis, name in (("x", x), ("y", y)):
        if name is not None and name not in parameters:
            raise ValueError(f"{axis} = {name!r} is not a varied parameter; valid: {valid}")
    if x == y:
        raise ValueError(f"x and y are both {x!r}: choose two different parameters of {valid}")
    return x, y


def _best(rows: Sequence[Mapping]) -> Mapping | None:
    """The planned row of least makespan (ties: the lower variant index), or None."""
    planned = [row for row in rows if _status(row) == "planned"]
    return min(planned, key=lambda r: (_makespan(r), int(r["variant"]))) if planned else None


def _cell(rows: Sequence[Mapping]) -> _Cell:
    """The best planned row, else the first row of the first status present (STATUSES)."""
    status = next(s for s in STATUSES if any(_status(r) == s for r in rows))
    shown = _best(rows) if status == "planned" else min(
        (r for r in rows if _status(r) == status), key=lambda r: int(r["variant"]))
    return _Cell(status, shown, len(rows))


def _grid(rows, x_axis: _Axis, y_axis: _Axis | None) -> dict[tuple[int, int], _Cell]:
    """The cells (ix, iy) that hold rows, each with what it shows."""
    groups: dict[tuple[int, int], list] = {}
    for row in rows:
        iy = 0 if y_axis is None else y_axis.index(row[y_axis.name])
        groups.setdefault((x_axis.index(row[x_axis.name]), iy), []).append(row)
    return {ij: _cell(group) for ij, group in groups.items()}


def _axis_label(path: str) -> str:
    """A varied field path as an axis label, with its unit where it is known."""
    for pattern, unit in _UNITS:
        if pattern.fullmatch(path):
            return f"{plain_text(path)} [{unit}]"
    return plain_text(path)


def _counts(rows) -> str:
    counts = {s: sum(_status(row) == s for row in rows) for s in STATUSES}
    parts = ", ".join(f"{counts[s]} {s}" for s in STATUSES)
    return f"{len(rows)} variant{'s' if len(rows) != 1 else ''}: {parts}"


def _ticks(ax, axis: _Axis, which: str) -> None:
    positions = list(range(0, len(axis.keys), max(1, math.ceil(len(axis.keys) / _MAX_TICKS))))
    labels = [axis.labels[i] for i in positions]
    if which == "y":
        ax.set_yticks(positions, labels, fontsize=7)
        return
    long = max(map(len, labels)) > 5
    ax.set_xticks(positions, labels, fontsize=7, rotation=45 if long else 0,
                  ha="right" if long else "center")


def _text_color(mesh, value: float) -> str:
    r, g, b, _ = mesh.cmap(mesh.norm(value))
    return "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"


def _cell_text_and_colour(cell: _Cell | None, mesh) -> tuple[str, str]:
    if cell is None:
        return _MISSING, "0.5"
    if cell.status == "planned":
        return f"{_makespan(cell.row):.3f}", _text_color(mesh, _makespan(cell.row))
    return cell.status, "black"


def _draw_cells(ax, mesh, cells, shape, write: bool) -> list:
    """Hatch status cells, write values and labels ("—": missing); the first of each labelled."""
    from matplotlib.patches import Rectangle

    patches, labelled = [], set()
    fontsize = 8 if max(shape) <= 8 else 6
    for iy, ix in np.ndindex(*shape):
        cell = cells.get((ix, iy))
        if cell is not None and cell.status != "planned":
            label = None if cell.status in labelled else cell.status
            labelled.add(cell.status)
            patches.append(ax.add_patch(Rectangle((ix - 0.5, iy - 0.5), 1, 1, edgecolor="0.2",
                                                  lw=0.5, label=label,
                                                  **_STATUS_STYLES[cell.status])))
        if write:
            text, colour = _cell_text_and_colour(cell, mesh)
            box = None if cell is None or cell.status == "planned" else _LABEL_BOX
            ax.text(ix, iy, text, ha="center", va="center", fontsize=fontsize, color=colour,
                    bbox=box)
    return patches


def _draw_best(ax, cells):
    """A double frame (black outside, white inside: seen on any colour) round the best cell.

    Returns a legend handle for it (None: no planned cell).
    """
    from matplotlib.patches import Rectangle

    planned = [(c.row, ij) for ij, c in cells.items() if c.status == "planned"]
    if not planned:
        return None
    best = _best([row for row, _ in planned])
    ix, iy = next(ij for row, ij in planned if row is best)
    for colour, lw, gid in (("black", 4.0, None), ("white", 1.8, "best")):
        ax.add_patch(Rectangle((ix - 0.5, iy - 0.5), 1, 1, fill=False, edgecolor=colour, lw=lw,
                               gid=gid))
    return Rectangle((0, 0), 1, 1, fill=False, edgecolor="black", lw=2.0,
                     label=f"best: {_makespan(best):.4f} s (variant {int(best['variant'])})")


def _subtitle(rows, parameters, x_axis, y_axis, cells, width: int) -> str:
    """The counts of each status and how cells are drawn, broken between parts at ``width``."""
    x, y = x_axis.name, None if y_axis is None else y_axis.name
    parts = [_counts(rows)]
    others = [p for p in parameters if p not in (x, y)]
    if others:
        parts.append("each cell: best over " + ", ".join(others))
    elif any(c.count > 1 for c in cells.values()):
        parts.append("each cell: best of its rows")
    if len(cells) < len(x_axis.keys) * (1 if y_axis is None else len(y_axis.keys)):
        parts.append(f"{_MISSING}: not computed")
    lines = [plain_text(parts[0])]
    for part in map(plain_text, parts[1:]):
        if len(lines[-1]) + 2 + len(part) > width:
            lines[-1] += ";"
            lines.append(part)
        else:
            lines[-1] += "; " + part
    return "\n".join(lines)


@with_fonts
def study_heatmap(rows: Sequence[Mapping[str, object]], parameters: Sequence[str], *,
                  x: str | None = None, y: str | None = None, title: str | None = None):
    """A heat map of a study's makespan over two of its varied parameters.

    Each cell of the grid of x and y values shows the makespan in colour (viridis, colour bar
    "makespan [s]") and written in it; cells without a makespan are hatched and labelled
    "deadlock", "invalid" or "error" (with a legend); a pair of values with no row (not
    computed) is blank with "—"; the best cell (least makespan) is framed. Where several rows
    fall in one cell (more than two varied parameters) the cell shows the best of them, by
    the precedence of :data:`STATUSES`, and the subtitle says so. Numeric values are sorted
    ascending; others are categories in order of first appearance. A study of one parameter
    is one row of cells; a zip study shows the cells that have values (the others "—").
    Beyond 400 cells the values are not written (colours and hatches remain).

    Args:
        rows: One mapping per variant: ``variant``, each parameter, ``makespan_s``,
            ``status`` (one of :data:`STATUSES`) and the study's other columns.
        parameters: The varied field paths, in order.
        x: The parameter along x (default: the first).
        y: The parameter along y (default: the second; none for a study of one parameter).
        title: The figure's title (default: "makespan over X and Y").

    Returns:
        The matplotlib Figure (the caller saves it, e.g. with
        :func:`coordspace.io.atomic.save_figure`).

    Raises:
        ValueError: Empty rows or parameters, an x or y that is not a parameter, x == y, a
            row without a needed column or with an unknown status.
    """
    import matplotlib.pyplot as plt

    x, y = _choose_axes(parameters, x, y)
    _check_rows(rows, [p for p in (x, y) if p is not None])
    x_axis = _axis(rows, x)
    y_axis = None if y is None else _axis(rows, y)
    ny, nx = (1 if y_axis is None else len(y_axis.keys)), len(x_axis.keys)
    cells = _grid(rows, x_axis, y_axis)
    values = np.full((ny, nx), np.nan)
    for (ix, iy), cell in cells.items():
        if cell.status == "planned":
            values[iy, ix] = _makespan(cell.row)

    width = float(np.clip(3.5 + 0.7 * nx, 6.5, 12.0))
    height = float(np.clip(2.4 + 0.55 * ny, 3.2, 9.0))
    fig, ax = plt.subplots(figsize=(width, height), layout="constrained")
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    mesh = ax.pcolormesh(np.arange(nx + 1) - 0.5, np.arange(ny + 1) - 0.5,
                         np.ma.masked_invalid(values), cmap="viridis", vmin=lo, vmax=hi,
                         shading="flat")
    mesh.set_gid("makespan")
    bar = fig.colorbar(mesh, ax=ax, fraction=0.05, pad=0.02, aspect=min(max(5, 10 * ny), 30))
    bar.set_label("makespan [s]", fontsize=8)
    bar.ax.tick_params(labelsize=7)

    status_patches = _draw_cells(ax, mesh, cells, (ny, nx), write=nx * ny <= _MAX_WRITTEN)
    best = _draw_best(ax, cells)
    ax.set_xlim(-0.5, nx - 0.5)
    ax.set_ylim(-0.5, ny - 0.5)
    ax.set_facecolor("white")
    _ticks(ax, x_axis, "x")
    ax.set_xlabel(_axis_label(x), fontsize=9)
    if y_axis is None:
        ax.set_yticks([])
    else:
        _ticks(ax, y_axis, "y")
        ax.set_ylabel(_axis_label(y), fontsize=9)
    default = f"makespan over {x}" + ("" if y is None else f" and {y}")
    fig.suptitle(plain_text(title if title is not None else default), fontsize=10)
    ax.set_title(_subtitle(rows, parameters, x_axis, y_axis, cells, int(14 * width)),
                 fontsize=8)
    handles = [p for p in status_patches if p.get_label() in STATUSES]
    handles += [] if best is None else [best]
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=7,
                   framealpha=0.9)
    return fig


def _number(value, scale: float, decimals: int) -> str:
    v = _float(value) * scale
    return f"{v:.{decimals}f}" if math.isfinite(v) else _MISSING


def _cell_text(value) -> str:
    return _label(value).replace("|", r"\|").replace("\n", " ")


def study_best_table(rows: Sequence[Mapping[str, object]], parameters: Sequence[str],
                     n: int = 10) -> str:
    """The best planned variants by makespan, as a Markdown table, and the count of each status.

    Rows planned with a finite makespan, sorted by makespan (ties: the lower variant index),
    the first ``n`` of them; columns: variant, each parameter, makespan [s] (4 decimals),
    lower bound [s] (4), gap [%] (2), order, clearance [mm] (1); "—" where a value is
    missing. The last line counts the variants of each status.

    Args:
        rows: One mapping per variant (the study's columns, see :func:`study_heatmap`).
        parameters: The varied field paths, in order.
        n: How many variants at most (≥ 1).

    Returns:
        The table and the count line, joined by newlines.

    Raises:
        ValueError: Empty rows, n < 1, a row without a needed column or with an unknown
            status.
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"n = {n!r}: the number of variants shown must be an integer ≥ 1")
    _check_rows(rows, list(parameters))
    planned = sorted((row for row in rows if _status(row) == "planned"),
                     key=lambda r: (_makespan(r), int(r["variant"])))
    header = ["variant", *parameters, "makespan [s]", "lower bound [s]", "gap [%]", "order",
              "clearance [mm]"]
    lines = ["| " + " | ".join(_cell_text(h) for h in header) + " |",
             "|" + "|".join("---:" if i != len(header) - 2 else ":---"
                            for i in range(len(header))) + "|"]
    for row in planned[:n]:
        cells = [str(int(row["variant"])), *(_cell_text(row[p]) for p in parameters),
                 _number(row.get("makespan_s"), 1.0, 4),
                 _number(row.get("lower_bound_s"), 1.0, 4),
                 _number(row.get("gap"), 100.0, 2), _cell_text(row.get("order", "")),
                 _number(row.get("min_clearance_m"), 1000.0, 1)]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"{_counts(rows)} (best {min(n, len(planned))} of {len(planned)} planned shown)"]
    return "\n".join(lines)
