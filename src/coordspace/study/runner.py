"""One variant of a study: its scenario planned by the workflow, as one row of the results.

:func:`run_variant` is what every execution engine runs (a plain module-level function of a
picklable :class:`VariantTask`, so that local processes and Dask workers can run it). It
never raises for the variant's own sake: a scenario the reader refuses (an unreachable path,
a singular configuration, start or goal in collision, a given curve that collides) is an
``invalid`` row, a proven deadlock a ``deadlock`` row, anything else that stops the planning
an ``error`` row, each with its reason on one line. Only an interrupt (Ctrl-C) goes through.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

from coordspace.exceptions import (
    CoordspaceError,
    CurveCollisionError,
    CurveError,
    EndpointCollisionError,
    JointLimitError,
    ModelError,
    NoCoordinationError,
    PathError,
    SingularityError,
    UnreachableError,
)

__all__ = ["RESULT_COLUMNS", "STATUSES", "VariantTask", "run_variant"]

_log = logging.getLogger(__name__)

#: The columns of a row after the variant's index and its varied values.
RESULT_COLUMNS = ("makespan_s", "lower_bound_s", "gap", "order", "min_clearance_m", "status",
                  "reason", "planning_time_s")
#: The statuses of a row: a plan was found; the map proves that none exists (deadlock); the
#: variant's scenario is not valid for its robots; the planning failed otherwise.
STATUSES = ("planned", "deadlock", "invalid", "error")
#: Longest ``reason`` kept [characters].
_REASON_LIMIT = 500
# what the scenario's own data makes impossible: the variant is invalid, not the planner wrong
_INVALID = (ModelError, PathError, CurveError, UnreachableError, SingularityError,
            JointLimitError, EndpointCollisionError, CurveCollisionError)


@dataclass(frozen=True)
class VariantTask:
    """What a worker needs to plan one variant.

    Attributes:
        index: The variant's index in the study.
        values: (field path, value) of each varied parameter.
        scenario: The variant's scenario mapping (plain YAML data).
        source: The scenario's file, for messages and relative URDF paths (or None).
        threads: numba threads for the planning (None: numba's default). Parallel engines
            give 1: their workers share the cores (numba's setting is per thread, so the
            task sets it in the thread that runs it).
    """

    index: int
    values: tuple[tuple[str, object], ...]
    scenario: dict
    source: str | None = None
    threads: int | None = None


def _one_line(text: str) -> str:
    line = " ".join(str(text).split())
    return line if len(line) <= _REASON_LIMIT else line[:_REASON_LIMIT - 1] + "…"


def _orders_text(orders: tuple[int, ...]) -> str:
    """Per collision component the robot that passes it first, e.g. "1" or "1/2"; "none"."""
    return "/".join(str(r + 1) for r in orders) if orders else "none"


def _planned_figures(outcome) -> dict:
    """The row's figures of a plan (the planner's bound, order and gap; or a given curve's)."""
    makespan = float(outcome.duration)
    if outcome.planned is None:  # the scenario's own curve: no bound of every coordination
        bound, order = math.nan, "given curve"
    else:
        bound = float(outcome.planned.optimum_bound)
        order = _orders_text(outcome.planned.passing_orders)
    return {"makespan_s": makespan, "lower_bound_s": bound,
            "gap": makespan / bound - 1.0 if math.isfinite(bound) else math.nan,
            "order": order, "min_clearance_m": float(outcome.clearance.lower_bound),
            "status": "planned", "reason": ""}


def _failed(status: str, reason: str) -> dict:
    return {"makespan_s": math.nan, "lower_bound_s": math.nan, "gap": math.nan, "order": "",
            "min_clearance_m": math.nan, "status": status, "reason": _one_line(reason)}


def _plan(task: VariantTask) -> dict:
    from coordspace.io import scenario_from_dict
    from coordspace.workflow import plan_scenario

    try:
        scenario = scenario_from_dict(task.scenario, task.source)
        return _planned_figures(plan_scenario(scenario))
    except NoCoordinationError as exc:
        if exc.decided:
            return _failed("deadlock", str(exc))
        return _failed("error", str(exc))
    except _INVALID as exc:
        return _failed("invalid", str(exc))
    except CoordspaceError as exc:
        return _failed("error", str(exc))
    except (KeyboardInterrupt, SystemExit):
        raise
    except Exception as exc:  # a bug in coordspace: the study goes on, the row says so
        _log.exception("variant %d: internal error", task.index)
        return _failed("error", f"internal error ({type(exc).__name__}: {exc}); please "
                                "report it to the coordspace developers")


def run_variant(task: VariantTask) -> dict:
    """Plan one variant; its row: ``variant``, the varied values, then :data:`RESULT_COLUMNS`.

    ``planning_time_s`` is the variant's wall time [s] (reading its scenario included).
    """
    started = time.perf_counter()
    if task.threads is None:
        figures = _plan(task)
    else:  # this thread's numba setting, for this variant only
        import numba

        previous = numba.get_num_threads()
        numba.set_num_threads(max(1, min(task.threads, numba.config.NUMBA_NUM_THREADS)))
        try:
            figures = _plan(task)
        finally:
            numba.set_num_threads(previous)
    return {"variant": task.index, **dict(task.values), **figures,
            "planning_time_s": time.perf_counter() - started}
