"""The layout study's figures: the heat map's colours sit at the right (x, y) cells, statuses
are marked and masked, the best cell is the argmin, and the best table's order and counts."""

from __future__ import annotations

import itertools
import math
import random

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import QuadMesh

from coordspace.viz.study import STATUSES, study_best_table, study_heatmap

BX, BY, MARGIN = "robots[1].base[0]", "robots[1].base[1]", "safety_margin"
XS = (1.05, 0.85, 0.95, 0.9)  # deliberately unsorted
YS = (-0.52, -0.62, -0.57)


def makespan(x, y, m=0.0):
    """A known makespan of a variant, distinct in every cell."""
    return 2.0 + 3.0 * (x - 0.93) ** 2 + 5.0 * (y + 0.6) ** 2 + 0.1 * x * y + 7.0 * m


def row(variant, values: dict, status="planned", value=None):
    ms = (makespan(*values.values()) if value is None else value) if status == "planned" \
        else math.nan
    return {"variant": variant, **values, "makespan_s": ms, "lower_bound_s": 1.9,
            "gap": ms / 1.9 - 1.0, "order": "1/2", "min_clearance_m": 0.01234,
            "status": status, "reason": "" if status == "planned" else f"{status} here",
            "planning_time_s": 0.5}


def product_rows(statuses=None, skip=(), margins=None):
    """One row per (x, y[, margin]); ``statuses[(x, y)]`` overrides a cell's status."""
    statuses = statuses or {}
    rows, v = [], 0
    for x, y in itertools.product(XS, YS):
        if (x, y) in skip:
            continue
        for m in margins or [None]:
            values = {BX: x, BY: y} if m is None else {BX: x, BY: y, MARGIN: m}
            rows.append(row(v, values, statuses.get((x, y), "planned")))
            v += 1
    random.Random(3).shuffle(rows)
    return rows


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _ax(fig):
    fig.canvas.draw()
    return fig.axes[0]


def _colours(ax) -> np.ma.MaskedArray:
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    rows, cols, _ = mesh.get_coordinates().shape
    return np.ma.asarray(mesh.get_array()).reshape(rows - 1, cols - 1)


def _texts(ax) -> dict[tuple[int, int], str]:
    out = {}
    for t in ax.texts:
        px, py = t.get_position()
        out[(round(px), round(py))] = t.get_text()
    return out


def _ticks(labels) -> list[str]:
    return [t.get_text() for t in labels]


def _best(ax) -> tuple[int, int]:
    (frame,) = [p for p in ax.patches if p.get_gid() == "best"]
    x0, y0 = frame.get_xy()
    return round(x0 + 0.5), round(y0 + 0.5)


def test_colours_sit_at_their_values_on_sorted_axes():
    ax = _ax(study_heatmap(product_rows(), (BX, BY)))
    xs, ys = sorted(XS), sorted(YS)
    assert _ticks(ax.get_xticklabels()) == [f"{v:.4g}" for v in xs]
    assert _ticks(ax.get_yticklabels()) == [f"{v:.4g}" for v in ys]
    expected = np.array([[makespan(x, y) for x in xs] for y in ys])
    colours = _colours(ax)
    assert not np.ma.is_masked(colours)
    np.testing.assert_allclose(colours.filled(np.nan), expected, rtol=0, atol=1e-12)
    texts = _texts(ax)
    for (iy, ix), value in np.ndenumerate(expected):
        assert texts[(ix, iy)] == f"{value:.3f}"
    assert ax.get_xlabel() == "robots[1].base[0] [m]"
    assert ax.get_ylabel() == "robots[1].base[1] [m]"
    assert ax.figure.axes[1].get_ylabel() == "makespan [s]"


def test_swapping_the_axes_transposes_the_map():
    rows = product_rows()
    plain = _colours(_ax(study_heatmap(rows, (BX, BY))))
    swapped = _colours(_ax(study_heatmap(rows, (BX, BY), x=BY, y=BX)))
    np.testing.assert_array_equal(swapped, plain.T)


def test_status_cells_are_masked_labelled_and_told_apart():
    xs, ys = sorted(XS), sorted(YS)
    marked = {(xs[0], ys[0]): "deadlock", (xs[3], ys[2]): "invalid", (xs[1], ys[2]): "error"}
    missing = (xs[2], ys[1])
    fig = study_heatmap(product_rows(marked, skip=[missing]), (BX, BY))
    ax = _ax(fig)
    colours, texts = _colours(ax), _texts(ax)
    hatches = {}
    for (x, y), status in marked.items():
        ix, iy = xs.index(x), ys.index(y)
        assert colours.mask[iy, ix]
        assert texts[(ix, iy)] == status
        (patch,) = [p for p in ax.patches if p.get_gid() != "best" and p.get_fill()
                    and p.get_xy() == (ix - 0.5, iy - 0.5)]
        hatches[status] = (patch.get_hatch(), patch.get_facecolor())
    assert len(set(hatches.values())) == 3
    ix, iy = xs.index(missing[0]), ys.index(missing[1])
    assert colours.mask[iy, ix] and texts[(ix, iy)] == "—"
    assert not [p for p in ax.patches if p.get_xy() == (ix - 0.5, iy - 0.5)]
    assert int((~colours.mask).sum()) == len(xs) * len(ys) - 4
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"deadlock", "invalid", "error"} <= set(legend)
    assert "1 deadlock, 1 invalid, 1 error" in ax.get_title()


def test_the_best_cell_is_framed_at_the_argmin():
    xs, ys = sorted(XS), sorted(YS)
    rows = product_rows({(0.95, -0.62): "deadlock"})
    ax = _ax(study_heatmap(rows, (BX, BY)))
    expected = np.array([[makespan(x, y) if (x, y) != (0.95, -0.62) else np.inf for x in xs]
                         for y in ys])
    iy, ix = np.unravel_index(np.argmin(expected), expected.shape)
    assert _best(ax) == (ix, iy)
    best = min((r for r in rows if r["status"] == "planned"), key=lambda r: r["makespan_s"])
    legend = [t.get_text() for t in ax.figure.legends[0].get_texts()]
    assert f"best: {best['makespan_s']:.4f} s (variant {best['variant']})" in legend


def test_a_third_parameter_takes_the_best_and_statuses_follow_their_precedence():
    margins = [0.0, 0.01, 0.02]
    rows = product_rows(margins=margins)
    xs, ys = sorted(XS), sorted(YS)
    by_cell = {}
    for r in rows:
        by_cell.setdefault((r[BX], r[BY]), []).append(r)
    # one cell: a deadlock beside planned rows (still planned, the best of those planned);
    # one: deadlock and invalid (deadlock); one: invalid and error (invalid); one: all errors
    for r, s in zip(by_cell[(xs[0], ys[0])], ("deadlock", "planned", "deadlock"), strict=True):
        r.update(status=s, makespan_s=math.nan if s != "planned" else r["makespan_s"])
    for (x, y), kinds in (((xs[1], ys[1]), ("invalid", "deadlock", "error")),
                          ((xs[2], ys[2]), ("error", "invalid", "error")),
                          ((xs[3], ys[0]), ("error", "error", "error"))):
        for r, s in zip(by_cell[(x, y)], kinds, strict=True):
            r.update(status=s, makespan_s=math.nan)
    ax = _ax(study_heatmap(rows, (BX, BY, MARGIN)))
    colours, texts = _colours(ax), _texts(ax)
    for (x, y), group in by_cell.items():
        ix, iy = xs.index(x), ys.index(y)
        planned = [r["makespan_s"] for r in group if r["status"] == "planned"]
        if planned:
            assert colours[iy, ix] == min(planned)
            assert texts[(ix, iy)] == f"{min(planned):.3f}"
        else:
            assert colours.mask[iy, ix]
    assert colours[0, 0] == makespan(xs[0], ys[0], 0.01)
    assert texts[(1, 1)] == "deadlock"
    assert texts[(2, 2)] == "invalid"
    assert texts[(3, 0)] == "error"
    assert "best over safety_margin" in ax.get_title()
    np.testing.assert_allclose(colours[1, 0], makespan(xs[0], ys[1], 0.0))


def test_one_parameter_is_one_row_of_cells():
    rows = [row(i, {MARGIN: m}, value=3.0 - 10 * m) for i, m in enumerate((0.02, 0.0, 0.01))]
    rows.append(row(3, {MARGIN: 0.03}, status="deadlock"))
    ax = _ax(study_heatmap(rows, (MARGIN,)))
    assert list(ax.get_yticks()) == []
    colours = _colours(ax)
    assert colours.shape == (1, 4)
    np.testing.assert_allclose(colours[0, :3], [3.0, 2.9, 2.8])
    assert colours.mask[0, 3] and _texts(ax)[(3, 0)] == "deadlock"
    assert _best(ax) == (2, 0)
    assert ax.get_xlabel() == "safety_margin [m]"


def test_a_zip_study_shows_its_cells_and_blanks_the_rest():
    pairs = list(zip(sorted(XS), [*sorted(YS), -0.47], strict=True))
    rows = [row(i, {BX: x, BY: y}) for i, (x, y) in enumerate(pairs)]
    ax = _ax(study_heatmap(rows, (BX, BY)))
    colours, texts = _colours(ax), _texts(ax)
    assert colours.shape == (4, 4)
    for i, (x, y) in enumerate(pairs):
        assert colours[i, i] == makespan(x, y)
    assert int((~colours.mask).sum()) == 4
    assert sum(t == "—" for t in texts.values()) == 12
    assert "not computed" in ax.get_title()


def test_a_large_zip_study_keeps_every_value_without_writing_them():
    n = 30
    rows = [row(i, {BX: 0.8 + 0.01 * i, BY: -0.7 + 0.005 * i}) for i in range(n)]
    ax = _ax(study_heatmap(rows, (BX, BY)))
    data = _colours(ax)
    np.testing.assert_allclose(np.diag(data), [r["makespan_s"] for r in rows])
    assert int((~data.mask).sum()) == n
    assert not ax.texts
    assert len(ax.get_xticklabels()) <= 20


def test_categorical_values_keep_their_first_appearance_order():
    names = ("auto", "2", "1")
    shapes = ([0, 1], [1, 0])
    rows, v = [], 0
    for shape, order in itertools.product(shapes, names):
        rows.append(row(v, {"coordination.order": order, "robots[0].elbow": shape},
                        value=1.0 + v))
        v += 1
    rows.append(row(v, {"coordination.order": "auto", "robots[0].elbow": True}, value=0.5))
    ax = _ax(study_heatmap(rows, ("coordination.order", "robots[0].elbow")))
    assert _ticks(ax.get_xticklabels()) == list(names)
    assert _ticks(ax.get_yticklabels()) == ["[0, 1]", "[1, 0]", "True"]
    colours = _colours(ax)
    np.testing.assert_allclose(colours[:2].filled(np.nan), [[1, 2, 3], [4, 5, 6]])
    assert colours[2, 0] == 0.5 and colours.mask[2, 1:].all()
    assert ax.get_xlabel() == "coordination.order"
    assert _best(ax) == (0, 2)


def test_mistakes_are_refused_with_the_valid_choices():
    rows = product_rows()
    with pytest.raises(ValueError, match=r"x = 'base'.*valid: robots\[1\]\.base\[0\], "
                                         r"robots\[1\]\.base\[1\]"):
        study_heatmap(rows, (BX, BY), x="base")
    with pytest.raises(ValueError, match="y = 'nope'"):
        study_heatmap(rows, (BX, BY), y="nope")
    with pytest.raises(ValueError, match="both"):
        study_heatmap(rows, (BX, BY), x=BY, y=BY)
    with pytest.raises(ValueError, match="empty"):
        study_heatmap([], (BX, BY))
    with pytest.raises(ValueError, match="status 'done'"):
        study_heatmap([dict(rows[0], status="done")], (BX, BY))
    with pytest.raises(ValueError, match=r"no column 'robots\[1\]\.base\[1\]'"):
        study_heatmap([{k: v for k, v in rows[0].items() if k != BY}], (BX, BY))


def test_the_best_table_orders_by_makespan_then_variant_and_counts_statuses():
    rows = [row(0, {BX: 0.9, MARGIN: 0.0}, value=2.5),
            row(1, {BX: 1.0, MARGIN: 0.0}, value=2.25),
            row(2, {BX: 0.9, MARGIN: 0.01}, status="deadlock"),
            row(3, {BX: 1.1, MARGIN: 0.0}, value=2.25),
            row(4, {BX: 1.2, MARGIN: 0.0}, status="invalid"),
            row(5, {BX: 1.3, MARGIN: 0.0}, value=3.0),
            row(6, {BX: 1.4, MARGIN: 0.0}, status="error")]
    rows[5]["order"] = "a|b"
    rows[5]["min_clearance_m"] = math.nan
    text = study_best_table(rows, (BX, MARGIN), n=3)
    lines = text.splitlines()
    assert lines[0] == ("| variant | robots[1].base[0] | safety_margin | makespan [s] | "
                        "lower bound [s] | gap [%] | order | clearance [mm] |")
    assert set(lines[1]) <= set("|-:") and lines[1].count("|") == 9
    body = [line.split(" | ") for line in lines[2:5]]
    assert [b[0] for b in body] == ["| 1", "| 3", "| 0"]
    assert body[0][1:] == ["1", "0", "2.2500", "1.9000", f"{100 * (2.25 / 1.9 - 1):.2f}",
                           "1/2", "12.3 |"]
    assert lines[5] == ""
    assert lines[6].startswith("7 variants: 4 planned, 1 deadlock, 1 invalid, 1 error")
    every = study_best_table(rows, (BX, MARGIN))
    assert len(every.splitlines()) == 2 + 4 + 2
    assert r"a\|b" in every and "| — |" in every
    assert all(s in every for s in STATUSES)
    with pytest.raises(ValueError, match="n = 0"):
        study_best_table(rows, (BX,), n=0)
    with pytest.raises(ValueError, match="empty"):
        study_best_table([], (BX,))
