"""The HTML report of a scenario: plan it as ``coordspace plan`` does, verify, animate, write.

The page itself is laid out by :mod:`coordspace.viz.report`, which only draws what it is
given; this module computes what it is given and writes the page.
"""

from __future__ import annotations

import logging
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.defaults import EXPORT_RATE_HZ, PLANNER_RESOLUTION
from coordspace.exceptions import CoordspaceError, ResourceLimitError

__all__ = ["ReportOutcome", "build_report", "report_outcome", "verify_outcome", "write_report"]

logger = logging.getLogger(__name__)

Progress = Callable[[float, str], None]

Check = tuple[str, "bool | None", str]


@dataclass(frozen=True)
class ReportOutcome:
    """A written report and the verdict of its checks.

    Attributes:
        path: The report file.
        checks: Rows (check, passed, detail); passed None for information only.
        plan: The planned motion it reports, or None (deadlock, colliding curve).
    """

    path: Path
    checks: tuple[Check, ...]
    plan: object | None = None

    @property
    def checks_total(self) -> int:
        """Number of checks with a verdict."""
        return sum(1 for _, p, _ in self.checks if p is not None)

    @property
    def checks_passed(self) -> int:
        """Number of checks that passed."""
        return sum(1 for _, p, _ in self.checks if p)

    @property
    def passed(self) -> bool:
        """Every check with a verdict passed (and there was one)."""
        return self.checks_total > 0 and self.checks_passed == self.checks_total

    @property
    def failures(self) -> tuple[str, ...]:
        """The failed checks, with their details."""
        return tuple(f"{c}: {d}" for c, p, d in self.checks if p is False)


def _step(progress: Progress | None, fraction: float, name: str) -> None:
    if progress is not None:
        progress(fraction, name)


def verify_outcome(outcome, scenario_text: str, rate: float = EXPORT_RATE_HZ,
                   budget: Budget = DEFAULT_BUDGET):
    """Export ``outcome`` to a temporary plan folder and verify it independently."""
    from coordspace.verify import verify_plan
    from coordspace.workflow.folders import write_plan_folder

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "plan"
        write_plan_folder(outcome, folder, rate=rate, scenario_text=scenario_text,
                          budget=budget, figures=False)
        return verify_plan(folder, require_manifest=True)


def write_report(scenario, out_dir: str | Path, **results) -> Path:
    """Write ``out_dir/report.html``, whole or not at all; return its path.

    ``results`` are the keyword arguments of :func:`coordspace.viz.report.render_report`.
    """
    from coordspace.io.atomic import write_text
    from coordspace.viz.report import REPORT_NAME, render_report

    progress = results.get("progress")
    target = write_text(Path(out_dir) / REPORT_NAME, render_report(scenario, **results))
    if progress is not None:
        progress(1.0, "report written")
    return target


def report_outcome(outcome, out_dir: str | Path, *, scenario_text: str, verification=None,
                   gif: bytes | None = None, budget: Budget = DEFAULT_BUDGET,
                   progress: Progress | None = None) -> ReportOutcome:
    """Write the report of a planned ``outcome`` into ``out_dir``.

    Verifies the plan (unless ``verification``, a :class:`~coordspace.verify.
    VerificationReport`, is given) and animates it (unless ``gif`` is given). A verifier
    that cannot check the plan (it raises a :class:`~coordspace.exceptions.CoordspaceError`,
    e.g. a simulation that cannot go on) is a failed check on the page, with its error; a
    resource limit still raises.
    """
    from coordspace.workflow.animation import animation_gif

    trajectory, audit = outcome.trajectory, outcome.audit
    scenario = outcome.scenario
    checks: list[Check] = [
        ("the chosen curve is certified collision-free", True,
         f"certified clearance ≥ {outcome.clearance.lower_bound * 1000:.2f} mm, margin "
         f"{scenario.safety_margin * 1000:g} mm"),
        ("every limit holds in continuous time (planner's audit)", audit.passed, str(audit)),
    ]
    if verification is None:
        _step(progress, 0.3, "verifying the exported plan independently")
        try:
            verification = verify_outcome(outcome, scenario_text, budget=budget)
        except ResourceLimitError:
            raise
        except CoordspaceError as exc:  # the report says the check failed, with why (a bug
            # in the verifier is not a verdict: it raises)
            logger.warning("report: the independent verification could not run", exc_info=True)
            checks.append(("independent verification of the export", False,
                           f"the verifier could not check this plan: "
                           f"{type(exc).__name__}: {exc}"))
    if verification is not None:
        checks.append((f"independent verification of the {verification.rate_hz:g} Hz export",
                       verification.passed,
                       "; ".join(verification.reasons)
                       or "simulation, limits and clearance re-checked"))
        checks += [("verification detail", None, line.strip())
                   for line in verification.lines()[1:]]
    if gif is None:
        _step(progress, 0.6, "animating")
        gif = animation_gif(outcome, budget=budget)
    planned = outcome.planned
    path = write_report(
        scenario, out_dir, plan=planned if planned is not None else trajectory.system.curve,
        trajectory=trajectory, verification=checks,
        coordination_map=None if planned is None else planned.coordination_map,
        animation_gif=gif,
        progress=None if progress is None else (lambda f, m: _step(progress, 0.8 + 0.2 * f, m)))
    return ReportOutcome(Path(path), tuple(checks), outcome)


def build_report(scenario_path: str | Path, out_dir: str | Path, *,
                 budget: Budget = DEFAULT_BUDGET, progress: Progress | None = None,
                 resolution: int | None = None) -> ReportOutcome:
    """Plan a scenario file as ``coordspace plan`` does, verify, animate, write the report.

    The scenario's curve when it gives one, else the planner (with its map, lower bound and
    baselines). A deadlock or a colliding curve is reported on the page, with the map, as a
    failed check. The folder is written whole or not at all.

    Args:
        scenario_path: The scenario file (YAML).
        out_dir: Output folder.
        budget: Limits (memory, output, the plan's duration).
        progress: Called with (fraction, message).
        resolution: Grid points per axis of the coordination-space map (default: the
            planner's).

    Returns:
        The report's path and checks; ``passed`` tells whether every check passed.
    """
    from coordspace.cspace import map_coordination_space
    from coordspace.exceptions import (
        CurveCollisionError,
        EndpointCollisionError,
        NoCoordinationError,
    )
    from coordspace.io import load_scenario
    from coordspace.io.plan_folder import staged_folder
    from coordspace.viz.report import REPORT_NAME
    from coordspace.workflow.plan import plan_scenario

    _step(progress, 0.0, "loading the scenario")
    scenario = load_scenario(scenario_path)
    text = Path(scenario_path).read_text(encoding="utf-8")
    with staged_folder(out_dir) as folder:
        try:
            outcome = plan_scenario(
                scenario, budget=budget, resolution=resolution,
                progress=None if progress is None
                else (lambda f, m: _step(progress, 0.05 + 0.45 * f, f"planning: {m}")))
        except (NoCoordinationError, EndpointCollisionError, CurveCollisionError) as exc:
            checks = (("a collision-free coordination exists", False, str(exc)),)
            cmap = map_coordination_space(scenario, resolution=resolution or PLANNER_RESOLUTION,
                                          budget=budget)
            write_report(scenario, folder, verification=list(checks), coordination_map=cmap)
            result = ReportOutcome(Path(folder), checks)
        else:
            result = report_outcome(
                outcome, folder, scenario_text=text, budget=budget,
                progress=None if progress is None
                else (lambda f, m: _step(progress, 0.5 + 0.5 * f, m)))
    return ReportOutcome(Path(out_dir) / REPORT_NAME, result.checks, result.plan)
