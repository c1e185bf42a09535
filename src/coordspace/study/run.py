"""Run a study: every variant through the workflow's planning, on any executor, resumable.

:func:`run_study` is the library's entry point (the CLI's ``coordspace study`` calls it). With
a ``directory`` each row is written as its variant finishes, a rerun computes only what is
missing, and the tables and figures are written once every variant has its row.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from pathlib import Path

from coordspace.exceptions import StudyIncompleteError
from coordspace.study.engines import SerialExecutor
from coordspace.study.result import StudyResult
from coordspace.study.runner import VariantTask, run_variant
from coordspace.study.spec import Study, load_study, study_from_dict
from coordspace.study.store import StudyStore

__all__ = ["StudyIncompleteError", "run_study"]

_log = logging.getLogger(__name__)

#: Progress callback: (variants done, variants in all, the row just finished or None).
Progress = Callable[[int, int, dict | None], None]
# futures in flight per worker: enough to keep every worker busy, few enough to stop quickly
_IN_FLIGHT_PER_WORKER = 4
_IN_FLIGHT_UNKNOWN = 64


def _as_study(study, force: bool) -> Study:
    if isinstance(study, Study):
        return study
    if isinstance(study, (str, Path)):
        return load_study(study, force=force)
    if isinstance(study, Mapping):
        return study_from_dict(dict(study), force=force)
    raise TypeError(f"study must be a Study, a study file's path or a mapping, got "
                    f"{type(study).__name__}")


def _in_flight(executor: Executor) -> int:
    if isinstance(executor, SerialExecutor):
        return 1
    workers = getattr(executor, "_max_workers", None)
    return _IN_FLIGHT_PER_WORKER * workers if workers else _IN_FLIGHT_UNKNOWN


def _task(study: Study, index: int, threads: int | None) -> VariantTask:
    variant = study.variant(index)
    return VariantTask(index, variant.values, variant.scenario, study.scenario_source, threads)


def _execute(study: Study, todo: list[int], executor: Executor, rows: dict,
             store: StudyStore | None, report: Progress) -> list[tuple[int, str]]:
    """Run the ``todo`` variants, a bounded number in flight; the ones that could not run."""
    failures: list[tuple[int, str]] = []
    pending: dict[Future, int] = {}
    queue = iter(todo)
    limit = _in_flight(executor)
    # in this process numba keeps its threads; on any other engine each task takes one
    threads = None if isinstance(executor, SerialExecutor) else 1

    def fill() -> None:
        while len(pending) < limit:
            index = next(queue, None)
            if index is None:
                return
            pending[executor.submit(run_variant, _task(study, index, threads))] = index

    try:
        fill()
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                index = pending.pop(future)
                try:
                    row = future.result()
                except Exception as exc:  # the engine failed (worker lost, pickling)
                    _log.warning("variant %d could not be run: %r", index, exc)
                    failures.append((index, f"{type(exc).__name__}: {exc}".strip()))
                    continue
                if store is not None:
                    store.record(row)
                rows[index] = row
                report(len(rows), len(study), row)
            fill()
    except BaseException:
        for future in pending:
            future.cancel()
        raise
    return failures


def run_study(study, executor: Executor | None = None, *, directory: str | Path | None = None,
              progress: Progress | None = None, force: bool = False) -> StudyResult:
    """Plan every variant of ``study``; one row per variant.

    Args:
        study: A :class:`~coordspace.study.spec.Study`, a study file's path, or its mapping.
        executor: Where the variants run (default: in this process, one after the other);
            see :func:`~coordspace.study.engines.open_executor`.
        directory: The study folder: each finished row is stored there at once, a rerun
            with the same folder computes only the variants still missing, and the tables
            (``results.csv``, ``results.parquet``) and figures (``heatmap.png``,
            ``best.md``) are written when every variant has its row.
        progress: Called with (variants done, in all, the row just finished or None).
        force: Go ahead with more than :data:`~coordspace.study.spec.MAX_VARIANTS` variants.

    Returns:
        The :class:`~coordspace.study.result.StudyResult`, rows in variant order.

    Raises:
        ScenarioError: The study file is invalid.
        FolderError: ``directory`` holds another study's results.
        StudyIncompleteError: Some variants could not be run (the others are stored).
    """
    study = _as_study(study, force)
    store = StudyStore(directory, study) if directory is not None else None
    rows = store.finished() if store is not None else {}
    report = progress or (lambda done, total, row: None)
    report(len(rows), len(study), None)
    todo = [i for i in range(len(study)) if i not in rows]
    before = len(rows)
    failures = _execute(study, todo, executor or SerialExecutor(), rows, store, report)
    result = StudyResult(tuple(p.name for p in study.parameters),
                         tuple(rows[i] for i in sorted(rows)), len(study), len(rows) - before,
                         None if store is None else store.directory)
    if failures:
        where = f" in {store.directory}" if store is not None else ""
        raise StudyIncompleteError(sorted(failures), result, where)
    if store is not None:
        from coordspace.study.folder import write_study_outputs

        write_study_outputs(store, result)
    return result
