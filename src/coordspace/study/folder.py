"""A finished study's outputs: the tables, the heat map of makespan, the best variants."""

from __future__ import annotations

from pathlib import Path

from coordspace.io.atomic import save_figure, write_text
from coordspace.study.result import StudyResult

__all__ = ["best_text", "write_study_outputs"]

#: Rows in ``best.md``.
BEST_ROWS = 10


def best_text(result: StudyResult, n: int = BEST_ROWS) -> str:
    """The Markdown table of the ``n`` best variants, and the count of each status."""
    from coordspace.viz.study import study_best_table

    return study_best_table(result.rows, result.parameters, n=n)


def write_study_outputs(store, result: StudyResult) -> list[Path]:
    """``results.csv``, ``results.parquet``, ``heatmap.png`` and ``best.md`` in the folder.

    Each file is written whole or not at all. The heat map is over the first two varied
    parameters (the best over any others), deadlocks and invalid variants marked.
    """
    import matplotlib.pyplot as plt

    from coordspace.viz.study import study_heatmap

    written = store.write_tables(result)
    name = store.study.source or "study"
    fig = study_heatmap(result.rows, result.parameters, title=f"{Path(name).name}: makespan")
    try:
        written.append(save_figure(fig, store.directory / "heatmap.png"))
    finally:
        plt.close(fig)
    written.append(write_text(store.directory / "best.md", best_text(result) + "\n"))
    return written
