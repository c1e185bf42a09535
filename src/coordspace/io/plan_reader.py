"""Reading a plan folder (format ``coordspace-plan/1``): the one reader.

:func:`read_plan_folder` reads ``scenario.yaml``, ``trajectory.csv`` and ``summary.json``
(verify and animate use it); the writer is :func:`coordspace.workflow.write_plan_folder`.

Only the files are read: the scenario gives the robot models, paths and limits; the CSV gives
the planned motion. Nothing of the planner that produced them is used. A folder or file that
cannot be read raises :class:`PlanFileError`, which names the file and, where it applies, the
line and column (both 1-based) of the offending value.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coordspace.exceptions import PlanFileError
from coordspace.io.exports import csv_header
from coordspace.io.plan_folder import check_manifest
from coordspace.io.scenario_file import load_scenario
from coordspace.robots.motion import RobotMotion
from coordspace.scenario import Scenario

__all__ = [
    "PlanFileError",
    "PlannedMotion",
    "RobotMotion",
    "load_plan",
    "read_plan_folder",
    "read_trajectory_csv",
]

_QUANTITIES = ("q", "dq", "ddq", "tau")


@dataclass(frozen=True)
class PlannedMotion:
    """The motion a plan folder describes, with the scenario it was planned for.

    Attributes:
        scenario: The scenario read from ``scenario.yaml``.
        t: Sample instants [s], shape (N,), strictly increasing from 0.
        robots: Robot 1's and robot 2's samples.
        rate_hz: The export rate [Hz]: ``summary.json``'s ``rate_hz`` when present, else
            1 / (median sample interval).
        source: The folder.
    """

    scenario: Scenario
    t: np.ndarray
    robots: tuple[RobotMotion, RobotMotion]
    rate_hz: float
    source: Path

    @property
    def duration(self) -> float:
        """Duration of the plan [s]."""
        return float(self.t[-1])

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.t)


def _parse_rows(path: Path, lines: list[str], names: list[str]) -> np.ndarray:
    width = len(names)
    rows = []
    for number, text in enumerate(lines[1:], start=2):
        if not text.strip():
            continue
        fields = text.split(",")
        if len(fields) != width:
            raise PlanFileError(path, f"expected {width} comma-separated values, got "
                                      f"{len(fields)}", line=number)
        row = []
        for column, field in enumerate(fields, start=1):
            try:
                value = float(field)
            except ValueError:
                raise PlanFileError(path, f"not a number: {field.strip()!r}", number, column,
                                    names[column - 1]) from None
            if not math.isfinite(value):
                raise PlanFileError(path, f"must be a finite number, got {field.strip()!r}",
                                    number, column, names[column - 1])
            row.append(value)
        rows.append((number, row))
    if len(rows) < 2:
        raise PlanFileError(path, f"needs at least two samples, got {len(rows)}")
    numbers = np.array([n for n, _ in rows])
    table = np.array([r for _, r in rows])
    t = table[:, 0]
    if t[0] != 0.0:
        raise PlanFileError(path, f"the first sample must be at t = 0 s, got {float(t[0])!r}",
                            int(numbers[0]), 1, "t")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise PlanFileError(path, f"t must increase strictly: {float(t[k])!r} s follows "
                                  f"{float(t[k - 1])!r} s", int(numbers[k]), 1, "t")
    for column in (1, 2):
        bad = np.flatnonzero((table[:, column] < 0) | (table[:, column] > 1))
        if bad.size:
            k = int(bad[0])
            raise PlanFileError(path, f"must lie in [0, 1], got {float(table[k, column])!r}",
                                int(numbers[k]), column + 1, names[column])
    return table


def read_trajectory_csv(path: str | Path, scenario: Scenario) -> tuple[np.ndarray,
                                                                       tuple[RobotMotion, ...]]:
    """Read a ``trajectory.csv`` written for ``scenario``.

    The header must be exactly ``t,s1,s2,r1_q1..,r1_dq1..,r1_ddq1..,r1_tau1..,r2_...`` for
    the scenario's joint counts; every value must be a finite number; t must start at 0 and
    increase strictly; s1 and s2 must lie in [0, 1].

    Returns:
        The instants t [s], shape (N,), and each robot's samples.

    Raises:
        PlanFileError: The file is missing, unreadable or malformed (with line and column).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PlanFileError(path, "no such file (a plan folder holds the trajectory.csv "
                                  "that 'coordspace plan' writes)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFileError(path, f"cannot read: {exc}") from None
    lines = text.splitlines()
    arms = tuple(task.arm for task in scenario.robots)
    names = csv_header((arms[0].n_joints, arms[1].n_joints))
    if not lines:
        raise PlanFileError(path, "the file is empty", line=1)
    header = [h.strip() for h in lines[0].split(",")]
    for column, (got, want) in enumerate(zip(header, names, strict=False), start=1):
        if got != want:
            raise PlanFileError(path, f"header: expected column {want!r}, got {got!r}", 1,
                                column)
    if len(header) != len(names):
        raise PlanFileError(path, f"header: expected {len(names)} columns ({','.join(names)}) "
                                  f"for the scenario's robots, got {len(header)}", line=1)
    table = _parse_rows(path, lines, names)
    robots = []
    start = 3
    for r, arm in enumerate(arms):
        n = arm.n_joints
        parts = {}
        for quantity in _QUANTITIES:
            parts[quantity] = table[:, start:start + n].copy()
            start += n
        robots.append(RobotMotion(arm.name, table[:, 1 + r].copy(), **parts))
    return table[:, 0].copy(), tuple(robots)


def _rate(directory: Path, t: np.ndarray) -> float:
    path = directory / "summary.json"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return float(1.0 / np.median(np.diff(t)))
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFileError(path, f"cannot read: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFileError(path, f"invalid JSON: {exc.msg}", exc.lineno, exc.colno) from None
    rate = data.get("rate_hz") if isinstance(data, dict) else None
    if rate is None:
        return float(1.0 / np.median(np.diff(t)))
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate > 0:
        raise PlanFileError(path, f"rate_hz must be a number > 0 [Hz], got {rate!r}")
    return float(rate)


def load_plan(directory: str | Path, require_manifest: bool = False) -> PlannedMotion:
    """Read a plan folder: ``scenario.yaml``, ``trajectory.csv`` and (optional) ``summary.json``.

    Args:
        directory: The plan folder.
        require_manifest: Require its ``manifest.json`` and check that ``scenario.yaml`` and
            ``trajectory.csv`` are the files of the one run it describes
            (:func:`coordspace.io.plan_folder.check_manifest`).

    Raises:
        PlanFileError: The folder or a file is missing or malformed.
        FolderError: ``require_manifest`` and the folder is not the output of one run.
        ScenarioError: ``scenario.yaml`` is invalid.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise PlanFileError(directory, "no such plan folder (write one with 'coordspace plan "
                                       "SCENARIO -o DIR')")
    if require_manifest:
        check_manifest(directory, required=("scenario.yaml", "trajectory.csv"))
    scenario_file = directory / "scenario.yaml"
    if not scenario_file.is_file():
        raise PlanFileError(scenario_file, "no such file (a plan folder carries a copy of its "
                                           "scenario)")
    scenario = load_scenario(scenario_file)
    t, robots = read_trajectory_csv(directory / "trajectory.csv", scenario)
    return PlannedMotion(scenario, t, robots, _rate(directory, t), directory)  # type: ignore[arg-type]


read_plan_folder = load_plan
"""The one reader of a plan folder (the name :func:`load_plan` has in :mod:`coordspace.verify`)."""
