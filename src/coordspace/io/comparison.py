"""``comparison.csv``: the planner and every baseline, one row each (the one schema)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping
from pathlib import Path

from coordspace.io.atomic import write_text

__all__ = ["COMPARISON_FIELDS", "write_comparison"]

COMPARISON_FIELDS = ("method", "makespan_s", "gap_to_lower_bound", "min_clearance_m",
                     "planning_time_s", "note")
"""The columns of ``comparison.csv``, in order (SI units; the gap is a fraction)."""


def write_comparison(path: str | Path, rows: Iterable[Mapping]) -> Path:
    """Write ``rows`` (mappings with :data:`COMPARISON_FIELDS`) to ``path``; non-finite → empty."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COMPARISON_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                         for k, v in row.items() if k in COMPARISON_FIELDS})
    return write_text(path, buf.getvalue())
