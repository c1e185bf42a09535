"""Exports a controller can read: trajectory.csv, trajectory.json, summary.json.

Each file is written whole or not at all (temporary file, then rename). SI units: s, rad,
rad/s, rad/s², N m. Robots are ``r1_`` and ``r2_`` in every column.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from coordspace.io.atomic import atomic_path, write_text

__all__ = ["csv_header", "summary", "write_csv", "write_json", "write_summary"]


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
    out = {
        "duration_s": trajectory.duration,
        "method": trajectory.method,
        "method_requested": trajectory.solution.info.get("method_requested",
                                                          trajectory.method),
        "time_stretch": trajectory.solution.info.get("time_stretch", 1.0),
        "curve": trajectory.curve,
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
