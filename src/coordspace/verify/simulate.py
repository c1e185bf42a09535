r"""Open-loop forward-dynamics simulation of both arms under the planned torques.

Each arm starts from the plan's initial state :math:`(q(0), \dot q(0))` and is driven by the
CSV's torques, **linear in time between two samples** (the same model as
:mod:`coordspace.verify.interpolation`); its equations of motion are the scenario's robot
model, :math:`\ddot q = M(q)^{-1}(\tau - C(q, \dot q)\dot q - g(q) - \text{friction})`
(:meth:`~coordspace.robots.arm.PlanarArm.forward_dynamics`). The integration restarts at
every sample, so that each step sees a smooth torque, with :func:`scipy.integrate.solve_ivp`
at tight tolerances.

Nothing closes the loop, so the end effector drifts: from its path (the distance to the
nearest point of the scenario's Cartesian path) and from where the plan puts it at the same
instant. The drift measures how well the file's samples pin the motion down: the torque's
linear interpolation departs from the planner's exact torque by O(h²) where that is smooth
and O(h) over each jump, so the drift shrinks as the export rate 1/h rises.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from coordspace.exceptions import CoordspaceError
from coordspace.robots.arm import PlanarArm
from coordspace.verify.path_distance import distance_to_path
from coordspace.verify.plan_file import PlannedMotion, RobotSamples

__all__ = ["DriftResult", "OpenLoopSimulation", "SimulationError", "simulate_open_loop"]

logger = logging.getLogger(__name__)


class SimulationError(CoordspaceError):
    """The forward-dynamics integration failed.

    Attributes:
        robot: Name of the robot.
        t: Instant [s] where the integrator stopped.
        reason: The integrator's message.
    """

    def __init__(self, robot: str, t: float, reason: str):
        self.robot, self.t, self.reason = robot, float(t), reason
        super().__init__(f"{robot}: the open-loop simulation failed at t = {t:.6g} s: {reason}")


@dataclass(frozen=True)
class DriftResult:
    """How far one open-loop simulated end effector drifts.

    Attributes:
        robot: Name of the robot.
        t: The sample instants [s], shape (N,).
        q: Simulated joint angles [rad], shape (N, n).
        dq: Simulated joint velocities [rad/s], shape (N, n).
        path_distance: Distance of the simulated end effector from its Cartesian path [m],
            shape (N,).
        tracking_distance: Distance of the simulated end effector from the planned one at the
            same instant [m], shape (N,).
        evaluations: Right-hand-side evaluations of the integrator.
    """

    robot: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    path_distance: np.ndarray
    tracking_distance: np.ndarray
    evaluations: int

    @property
    def max_path_drift(self) -> float:
        """Largest distance from the path [m]."""
        return float(self.path_distance.max())

    @property
    def end_path_drift(self) -> float:
        """Distance from the path at the end [m]."""
        return float(self.path_distance[-1])

    @property
    def max_tracking_drift(self) -> float:
        """Largest distance from the planned end-effector position [m]."""
        return float(self.tracking_distance.max())

    @property
    def end_tracking_drift(self) -> float:
        """Distance from the planned end-effector position at the end [m]."""
        return float(self.tracking_distance[-1])

    @property
    def time_of_max_path_drift(self) -> float:
        """When the distance from the path is largest [s]."""
        return float(self.t[int(np.argmax(self.path_distance))])


@dataclass(frozen=True)
class OpenLoopSimulation:
    """Both robots' open-loop drift and the integrator's settings.

    Attributes:
        robots: Robot 1's and robot 2's drift.
        method: The solve_ivp method.
        rtol: Relative tolerance.
        atol: Absolute tolerance.
        seconds: Wall time [s].
    """

    robots: tuple[DriftResult, DriftResult]
    method: str
    rtol: float
    atol: float
    seconds: float


def _simulate_robot(arm: PlanarArm, t: np.ndarray, robot: RobotSamples, method: str,
                    rtol: float, atol: float, report: Callable[[float], None]):
    n = arm.n_joints
    states = np.empty((len(t), 2 * n))
    states[0] = np.concatenate((robot.q[0], robot.dq[0]))
    evaluations = 0
    every = max(1, (len(t) - 1) // 50)
    for k in range(len(t) - 1):
        t0, h = t[k], t[k + 1] - t[k]
        tau0, slope = robot.tau[k], (robot.tau[k + 1] - robot.tau[k]) / h

        def rhs(time_, y, t0=t0, tau0=tau0, slope=slope):
            tau = tau0 + slope * (time_ - t0)
            return np.concatenate((y[n:], arm.forward_dynamics(y[:n], y[n:], tau)))

        sol = solve_ivp(rhs, (t0, t[k + 1]), states[k], method=method, rtol=rtol, atol=atol,
                        first_step=h)
        if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise SimulationError(arm.name, float(sol.t[-1]), sol.message)
        states[k + 1] = sol.y[:, -1]
        evaluations += sol.nfev
        if k % every == 0:
            report((k + 1) / (len(t) - 1))
    return states, evaluations


def simulate_open_loop(
    motion: PlannedMotion,
    *,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    progress: Callable[[float, str], None] | None = None,
) -> OpenLoopSimulation:
    """Simulate both arms open loop under the plan's torques (linear between samples).

    Args:
        motion: The plan.
        method: A :func:`scipy.integrate.solve_ivp` method (``"DOP853"``, ``"Radau"``...).
        rtol: Relative tolerance of the integrator.
        atol: Absolute tolerance of the integrator [rad, rad/s].
        progress: Called as ``progress(fraction, message)`` with fraction in [0, 1].

    Returns:
        The drift of each end effector at the sample instants.

    Raises:
        SimulationError: The integrator failed.
    """
    start = time.perf_counter()
    results = []
    for r, (task, robot) in enumerate(zip(motion.scenario.robots, motion.robots, strict=True)):
        arm = task.arm
        message = f"simulating robot {r + 1} ({arm.name})"

        def report(fraction, r=r, message=message):
            if progress is not None:
                progress((r + fraction) / 2, message)

        states, evaluations = _simulate_robot(arm, motion.t, robot, method, rtol, atol, report)
        n = arm.n_joints
        simulated = arm.end_effector(states[:, :n])
        planned = arm.end_effector(robot.q)
        results.append(DriftResult(
            arm.name, motion.t, states[:, :n], states[:, n:],
            distance_to_path(task.path, simulated),
            np.linalg.norm(simulated - planned, axis=1), evaluations))
        logger.info("%s: open-loop drift from the path ≤ %.3g m (%.3g m at the end), from the "
                    "plan ≤ %.3g m, %d evaluations", arm.name, results[-1].max_path_drift,
                    results[-1].end_path_drift, results[-1].max_tracking_drift, evaluations)
    seconds = time.perf_counter() - start
    return OpenLoopSimulation(tuple(results), method, rtol, atol, seconds)  # type: ignore[arg-type]
