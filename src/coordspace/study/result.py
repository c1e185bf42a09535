"""The results of a study: one row per variant, as a table (pandas, pyarrow, CSV).

A row holds ``variant`` (its index), each varied value under its field path (e.g.
``robots[1].base[0]``), then :data:`~coordspace.study.runner.RESULT_COLUMNS`. In the tables a
value that is not a number, a string or a boolean (a list of waypoints, say) is written as
its JSON text.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from coordspace.study.runner import RESULT_COLUMNS, STATUSES

__all__ = ["StudyResult", "cell_value"]

_FLOAT_COLUMNS = ("makespan_s", "lower_bound_s", "gap", "min_clearance_m", "planning_time_s")


def cell_value(value: object) -> object:
    """A value as the tables hold it: numbers, strings and booleans as they are, else JSON."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return json.dumps(value, separators=(", ", ": "))


def _column_type(values: list):
    """The pyarrow type of a column of table values (int, float, bool or string)."""
    import pyarrow as pa

    kinds = {type(v) for v in values if v is not None}
    if kinds <= {bool}:
        return pa.bool_()
    if kinds <= {int}:
        return pa.int64()
    if kinds <= {int, float}:
        return pa.float64()
    return pa.string()


def _text(value: object) -> str:
    """A CSV cell: floats in their shortest exact form (nan, inf as such), the rest as text."""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    return "" if value is None else str(value)


@dataclass(frozen=True)
class StudyResult:
    """The rows of a study, in variant order.

    Attributes:
        parameters: The varied field paths, in the study file's order.
        rows: One mapping per finished variant (``variant``, the values, the figures).
        total: The number of variants in the study.
        computed: How many of the rows this run computed (the others were resumed).
        directory: The study folder, where it was written; else None.
    """

    parameters: tuple[str, ...]
    rows: tuple[dict, ...]
    total: int
    computed: int = 0
    directory: Path | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        """The table's columns: variant, the parameters, then the figures."""
        return ("variant", *self.parameters, *RESULT_COLUMNS)

    @property
    def complete(self) -> bool:
        """Whether every variant has its row."""
        return len(self.rows) == self.total

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> list:
        """The table values of one column, in row order."""
        if name not in self.columns:
            raise KeyError(f"no column {name!r}; the columns are {', '.join(self.columns)}")
        return [cell_value(row.get(name)) for row in self.rows]

    def counts(self) -> dict[str, int]:
        """How many rows have each status (every status listed, zeros included)."""
        found = Counter(row["status"] for row in self.rows)
        return {status: found.get(status, 0) for status in STATUSES}

    def best(self, n: int = 10) -> tuple[dict, ...]:
        """The n planned rows of least makespan (ties: the lower variant index first)."""
        planned = [r for r in self.rows if r["status"] == "planned"]
        return tuple(sorted(planned, key=lambda r: (r["makespan_s"], r["variant"]))[:n])

    def to_arrow(self):
        """The table as a ``pyarrow.Table`` (a column per :attr:`columns`)."""
        import pyarrow as pa

        arrays, fields = [], []
        for name in self.columns:
            values = self.column(name)
            kind = pa.float64() if name in _FLOAT_COLUMNS else _column_type(values)
            if kind == pa.string():
                values = [None if v is None else str(v) for v in values]
            arrays.append(pa.array(values, type=kind))
            fields.append(pa.field(name, kind))
        return pa.Table.from_arrays(arrays, schema=pa.schema(fields))

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` (needs pandas)."""
        try:
            import pandas  # noqa: F401
        except ImportError:
            raise ImportError("StudyResult.to_pandas needs pandas: pip install pandas") from None
        return self.to_arrow().to_pandas()

    def to_csv(self) -> str:
        """The table as CSV text (floats exact, nan where a figure does not exist)."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(self.columns)
        columns = [self.column(name) for name in self.columns]
        for values in zip(*columns, strict=True):
            writer.writerow([_text(v) for v in values])
        return out.getvalue()
