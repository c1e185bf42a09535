"""Exports a controller can read: trajectory.csv, trajectory.json, summary.json.

Each file is written whole or not at all (temporary file, then rename). SI units: s, rad,
rad/s, rad/s², N m. Robots are ``r1_`` and ``r2_`` in every column.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coordspace.io.atomic import atomic_path, write_text

__all__ = [
    "ExportEstimate",
    "check_export_budget",
    "csv_header",
    "export_estimate",
    "summary",
    "write_csv",
    "write_json",
    "write_summary",
]

# bytes per sample, measured on the demo (2 + 2 joints) and rounded up: a CSV value takes at
# most 24 characters ("%.17g" and a comma), a JSON point ~200 bytes of keys and time plus
# ~25 per value; Python objects while the JSON is built ~100 bytes per value
_CSV_PER_VALUE = 24
_JSON_PER_POINT = 220
_JSON_PER_VALUE = 27
_MEMORY_PER_VALUE = 160


@dataclass(frozen=True)
class ExportEstimate:
    """The size of the exports of a plan, estimated before sampling it.

    Attributes:
        samples: Rows of the CSV (instants).
        output_bytes: trajectory.csv and trajectory.json together [bytes] (an upper estimate).
        memory_bytes: Peak working memory of sampling and writing [bytes].
    """

    samples: int
    output_bytes: float
    memory_bytes: float


def export_estimate(duration: float, rate_hz: float, n_joints: tuple[int, int]) -> ExportEstimate:
    """Estimate the exports of a plan of ``duration`` [s] sampled at ``rate_hz`` [Hz]."""
    samples = math.floor(duration * rate_hz) + 2
    values = 3 + 4 * sum(n_joints)
    csv_bytes = samples * values * _CSV_PER_VALUE
    json_bytes = samples * sum(_JSON_PER_POINT + 4 * n * _JSON_PER_VALUE for n in n_joints)
    return ExportEstimate(samples, float(csv_bytes + json_bytes),
                          float(samples * values * _MEMORY_PER_VALUE))


def check_export_budget(duration: float, rate_hz: float, n_joints: tuple[int, int],
                        budget) -> ExportEstimate:
    """Refuse (ResourceLimitError) exports that would exceed ``budget``; return the estimate."""
    estimate = export_estimate(duration, rate_hz, n_joints)
    what = (f"the export of the {duration:.6g} s plan at {rate_hz:.6g} Hz "
            f"({estimate.samples} samples)")
    fits = max(1.0, rate_hz * budget.output_bytes / max(estimate.output_bytes, 1.0))
    hint = f"lower --rate (about {fits:.3g} Hz fits)"
    budget.check_memory(what, estimate.memory_bytes, hint)
    budget.check_output(what, estimate.output_bytes, hint)
    return estimate


def csv_header(n_joints: tuple[int, int]) -> list[str]:
    """The CSV columns: t, s1, s2, then r1_q*, r1_dq*, r1_ddq*, r1_tau*, then r2_…."""
    cols = ["t", "s1", "s2"]
    for r, n in enumerate(n_joints, start=1):
        for quantity in ("q", "dq", "ddq", "tau"):
            cols += [f"r{r}_{quantity}{j}" for j in range(1, n + 1)]
    return cols


def write_csv(path: str | Path, sample) -> Path:
    """Write a :class:`~coordspace.timing.TrajectorySample` as CSV (full double precision)."""
    r1, r2 = sample.robots
    data = [sample.t[:, None], r1.s[:, None], r2.s[:, None]]
    for robot in (r1, r2):
        data += [robot.q, robot.dq, robot.ddq, robot.tau]
    table = np.hstack(data) + 0.0  # no "-0" in the file
    header = ",".join(csv_header((r1.q.shape[1], r2.q.shape[1])))
    with atomic_path(path) as tmp:
        np.savetxt(tmp, table, delimiter=",", header=header, comments="", fmt="%.17g")
    return Path(path)


def _duration(t: float) -> dict:
    sec = math.floor(t)
    nanosec = round((t - sec) * 1e9)
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return {"sec": int(sec), "nanosec": int(nanosec)}


def write_json(path: str | Path, sample) -> Path:
    """One ROS JointTrajectory-like object per robot (joint_names, points)."""
    robots = []
    for r, robot in enumerate(sample.robots, start=1):
        n = robot.q.shape[1]
        points = [
            {"positions": robot.q[k].tolist(), "velocities": robot.dq[k].tolist(),
             "accelerations": robot.ddq[k].tolist(), "effort": robot.tau[k].tolist(),
             "time_from_start": _duration(float(sample.t[k])),
             "time_from_start_s": float(sample.t[k])}
            for k in range(len(sample.t))
        ]
        robots.append({"robot": f"robot {r}", "name": robot.name,
                       "joint_names": [f"r{r}_joint{j}" for j in range(1, n + 1)],
                       "points": points})
    return write_text(path, json.dumps({"robots": robots}, indent=1) + "\n")


def summary(trajectory, audit, saturation, clearance=None, **extra) -> dict:
    """The figures of ``summary.json``."""
    from coordspace.io.plan_folder import PLAN_FORMAT

    out = {
        "format": PLAN_FORMAT,
        "duration_s": trajectory.duration,
        "method": trajectory.method,
        "method_requested": trajectory.solution.info.method_requested or trajectory.method,
        "time_stretch": trajectory.solution.info.time_stretch,
        "curve": trajectory.curve.label,
        "min_clearance_m": None if clearance is None else clearance.lower_bound,
        "sampled_min_clearance_m": None if clearance is None else clearance.sampled_minimum,
        "max_torque_ratio": audit.max_torque_ratio,
        "max_velocity_ratio": audit.max_velocity_ratio,
        "max_path_speed_ratio": audit.max_path_speed_ratio,
        "max_acceleration_ratio": audit.max_acceleration_ratio,
        "audit_passed": audit.passed,
        "audit_max_ratio": audit.max_ratio,
        "audit_constraint": audit.constraint,
        "audit_failures": list(audit.failures),
        "max_velocity_jump_rad_s": (None if audit.continuity is None
                                    or audit.continuity.jump is None
                                    else audit.continuity.jump.size),
        "saturated_fraction": saturation.torque_saturated,
        "velocity_limited_fraction": saturation.velocity_limited,
        "knots": len(trajectory.t),
        "robots": [r.name for r in trajectory.robots],
    }
    out.update(extra)
    return out


def write_summary(path: str | Path, figures: dict) -> Path:
    """Write ``summary.json``."""
    return write_text(path, json.dumps(figures, indent=2, allow_nan=False) + "\n")
