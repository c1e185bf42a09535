r"""Open-loop forward-dynamics simulation of both arms under the planned torques.

Each arm starts from the plan's initial state :math:`(q(0), \dot q(0))` and is driven by the
CSV's torques between samples as :mod:`coordspace.verify.torque_model` models them: linear,
except across a jump or kink of a joint's torque, where the lines of the neighbouring steps
meet at the switch instant that the step's velocity increment implies. Its equations of
motion are the scenario's robot model, :math:`\ddot q = M(q)^{-1}(\tau - C(q, \dot q)\dot q -
g(q) - \text{friction})` (the robot interface's ``forward_dynamics``: the planar closed
form, or pinocchio's ABA for an arm from URDF). The integration restarts at every sample and
at every switch, so that each piece sees a smooth torque, with DOP853 at tight tolerances
(rtol 1e-10, atol 1e-12): for planar arms by default the verifier's own compiled forward
dynamics and DOP853 (:mod:`coordspace.verify.open_loop`, the same method and step control as
:func:`scipy.integrate.solve_ivp`'s, ~0.05 s instead of ~8 s for the demo at 1000 Hz), else
``solve_ivp`` itself with the robot model (``engine="scipy"``; the two agree to ~1e-15 m of
drift). The compiled kernels are planar; arms from URDF take ``solve_ivp`` with pinocchio's
ABA (~13 µs a call: ~0.6 s per UR5e of a 1.1 s plan at 1000 Hz). Coulomb friction takes
the sign of the *planned* velocity (linear between samples, the step split where it crosses
zero): with the simulated one, a joint that the plan keeps at or near rest (a robot waiting,
the start of a slow one) chatters across q̇ = 0 and stalls the integrator; where the velocity
is not near zero both signs agree, and at zero friction is static and set-valued anyway.

Nothing closes the loop, so the tool (a planar arm's end effector, an arm from URDF's TCP)
drifts: from its path (the distance to the nearest point of the scenario's 2-D or 3-D path)
and from where the plan puts it at the same instant. The drift measures how well the file's
samples and torques pin the motion down. An arm that follows only some rows of its path (a
SCARA from URDF: x, y; :mod:`coordspace.verify.tool`) is measured in those rows: the others
are compared at the plan's own offset from the path at the same instant. For a 6-joint arm
the angle between the simulated and the planned TCP rotations is reported too (not gated).

**Drift gates the verdict.** The drift from the path must stay within
:func:`default_drift_tolerance` of the export period h = 1/rate:

.. math::

    \text{tolerance} = \max(0.5\ \text{mm},\ 2\ \text{m/s} \cdot h)
    \quad (2\ \text{mm at 1000 Hz, 8 mm at 250 Hz}).

Measured (largest of both robots, mm) on correct plans of the two-SCARA demo exported at
250/500/1000/2000/4000 Hz: the demo 0.64/0.18/0.047/0.012/0.0027; with Coulomb friction
[1, 0.3] N m 0.70/0.40/0.14/0.089/0.012; viscous friction [0.05, 0.02] N m s (integration)
0.63/0.16/0.046/0.010/0.0024; velocity limits [3, 4] rad/s that bind 0.20/0.053/0.022/
0.0014/0.0004; DC-motor lines (no-load speeds [20, 25] rad/s) 0.49/0.14/0.039/0.0097/
0.0025; three-waypoint paths with stops at the corners 0.86/0.24/0.055/0.009/0.005. It falls
as h² where only the smooth O(h²) interpolation error is left, but not everywhere (Coulomb
friction's sign switch, the switch instant's resolution), so the rule is the envelope
∝ h: every measured drift is below 0.22 m/s · h, and 2 m/s leaves a factor 9 (14 at 1000 Hz)
for noise and other plans. Infeasible plans are far above: the corner plans of a planner that
did not stop at corners drift 71 to 81 mm at every rate (10 to 160 times the tolerance);
torques scaled by 1.02 drift 9 to 21 mm (2.7 times the tolerance at 250 Hz, 10 at 1000 Hz),
and other checks fail both. The floor keeps the gate from tightening without end at high
rates, where the integrator and the Coulomb handling, not the samples, set the drift. Arms
from URDF at 1000 Hz (pinocchio's ABA) stay as far inside it: the SCARA-URDF plan drifts
0.029 mm, two UR5e (a 1.09 s plan) 0.020 mm; with their torques scaled by 1.02, 9 to 29 mm.

**Windows.** The rule was measured on plans of 0.47 to 0.75 s, and an open loop drifts more
the longer it runs (a correct 34 s plan drifted 36 mm in one open loop). So the simulation
runs in windows of :data:`DRIFT_WINDOW` (0.5 s): each starts again from the plan's state at
its first sample (the first at or after a multiple of the window), and the drift is that of
one window, for a plan of any length; a demo-length plan is one window. ``window=None``
gives one open loop over the whole plan (then pass ``drift_tolerance`` explicitly for long
plans, or None to report the drift only).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from coordspace.exceptions import ModelError, SimulationError
from coordspace.robots.arm import PlanarArm
from coordspace.robots.protocol import Robot
from coordspace.verify import open_loop
from coordspace.verify.path_distance import drift_distances
from coordspace.verify.plan_file import PlannedMotion, RobotMotion
from coordspace.verify.torque_pieces import _coulomb_cuts, _Pieces, _pieces  # noqa: F401

__all__ = [
    "DRIFT_FLOOR",
    "DRIFT_PER_PERIOD",
    "DRIFT_RULE",
    "DRIFT_WINDOW",
    "ENGINES",
    "DriftResult",
    "OpenLoopSimulation",
    "SimulationError",
    "default_drift_tolerance",
    "simulate_open_loop",
]

logger = logging.getLogger(__name__)

#: Length [s] of the open loop's windows (see the module notes).
DRIFT_WINDOW = 0.5
#: The integrators of :func:`simulate_open_loop`.
ENGINES = ("compiled", "scipy")




@dataclass(frozen=True)
class DriftResult:
    """How far one open-loop simulated end effector drifts.

    Attributes:
        robot: Name of the robot.
        t: The sample instants [s], shape (N,).
        q: Simulated joint angles [rad], shape (N, n).
        dq: Simulated joint velocities [rad/s], shape (N, n).
        path_distance: Distance of the simulated tool from its path [m], shape (N,).
        tracking_distance: Distance of the simulated tool from the planned one at the same
            instant [m], shape (N,).
        evaluations: Right-hand-side evaluations of the integrator.
        rotation_tracking: Angle between the simulated and the planned TCP rotations [rad],
            shape (N,), for an arm that follows its path's orientation; else None.
    """

    robot: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    path_distance: np.ndarray
    tracking_distance: np.ndarray
    evaluations: int
    rotation_tracking: np.ndarray | None = None

    @property
    def max_rotation_tracking(self) -> float | None:
        """Largest angle from the planned TCP rotation [rad], or None."""
        r = self.rotation_tracking
        return None if r is None else float(r.max())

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
        engine: ``"compiled"`` or ``"scipy"`` (see :func:`simulate_open_loop`).
        window: Length of the open loop's windows [s], None for one over the whole plan.
    """

    robots: tuple[DriftResult, DriftResult]
    method: str
    rtol: float
    atol: float
    seconds: float
    engine: str = "compiled"
    window: float | None = None


def _simulate_scipy(arm: Robot, pieces: _Pieces, states: np.ndarray, planned: np.ndarray,
                    restarts: np.ndarray, method: str, rtol: float, atol: float,
                    report: Callable[[float], None]) -> int:
    """The pieces one :func:`~scipy.integrate.solve_ivp` call each (slow; any method)."""
    n = arm.n_joints
    friction = np.asarray(arm.coulomb_friction, dtype=float)
    state, evaluations, total = states[0], 0, len(states) - 1
    every = max(1, total // 50)
    first = np.flatnonzero(np.diff(pieces.step, prepend=-1))  # each step's first piece
    restart = set(first[np.isin(pieces.step[first], restarts)].tolist())
    for p in range(len(pieces.starts)):
        if p in restart:
            state = planned[pieces.step[p]]
        base, slope, reference = pieces.base[p], pieces.slope[p], pieces.reference[p]
        coulomb = pieces.coulomb[p]

        def rhs(time_, y, base=base, slope=slope, reference=reference, coulomb=coulomb):
            # the robot model's friction has the simulated velocity's sign: swap it for the
            # piece's planned one
            tau = base + slope * (time_ - reference) + friction * np.sign(y[n:]) - coulomb
            return np.concatenate((y[n:], arm.forward_dynamics(y[:n], y[n:], tau)))

        start, end = float(pieces.starts[p]), float(pieces.ends[p])
        sol = solve_ivp(rhs, (start, end), state, method=method, rtol=rtol, atol=atol,
                        first_step=end - start)
        if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
            raise SimulationError(arm.name, float(sol.t[-1]), sol.message)
        state = sol.y[:, -1]
        evaluations += sol.nfev
        k = int(pieces.sample[p])
        if k >= 0:
            states[k] = state
            if (k - 1) % every == 0:
                report(k / total)
    return evaluations


def _simulate_compiled(arm: PlanarArm, pieces: _Pieces, states: np.ndarray,
                       planned: np.ndarray, restarts: np.ndarray, rtol: float, atol: float,
                       report: Callable[[float], None]) -> int:
    """The pieces by the compiled DOP853 (:mod:`coordspace.verify.open_loop`), in chunks.

    50 chunks for the progress, and one at every restart.
    """
    total = len(states) - 1
    cuts = np.unique(np.concatenate((np.linspace(0, total, 51).astype(int), restarts,
                                     [total])))  # step indices where a chunk begins
    first = np.searchsorted(pieces.step, cuts)  # the chunks' first pieces
    state, evaluations = states[0], 0
    for a, b, k in zip(first[:-1], first[1:], cuts[:-1], strict=True):
        if a == b:
            continue
        if k in restarts:
            state = planned[k]
        chunk = slice(int(a), int(b))
        status, count, t_fail, state = open_loop.integrate_pieces(
            arm, pieces.torque(chunk), state, states, rtol, atol)
        evaluations += count
        if status != open_loop.OK:
            reason = ("the step size fell below the rounding of t"
                      if status == open_loop.TOO_SMALL_STEP else "the state became non-finite")
            raise SimulationError(arm.name, t_fail, reason)
        report(int(pieces.sample[b - 1]) / total)
    return evaluations


def _restarts(t: np.ndarray, window: float | None) -> np.ndarray:
    """The steps (sample indices) where a window starts from the plan's state.

    The first sample at or after each multiple of ``window`` [s], 0 included.
    """
    if window is None:
        return np.zeros(1, dtype=np.int64)
    marks = np.arange(0.0, t[-1], window)
    return np.unique(np.minimum(np.searchsorted(t, marks), len(t) - 2)).astype(np.int64)


def _simulate_robot(arm: Robot, t: np.ndarray, robot: RobotMotion, method: str,
                    rtol: float, atol: float, engine: str, window: float | None,
                    report: Callable[[float], None]):
    n = arm.n_joints
    planned = np.concatenate((robot.q, robot.dq), axis=1)
    states = np.full((len(t), 2 * n), np.nan)
    states[0] = planned[0]
    pieces = _pieces(arm, t, robot)
    restarts = _restarts(t, window)
    if engine == "compiled":
        evaluations = _simulate_compiled(arm, pieces, states, planned, restarts, rtol, atol,
                                         report)
    else:
        evaluations = _simulate_scipy(arm, pieces, states, planned, restarts, method, rtol,
                                      atol, report)
    return states, evaluations


def simulate_open_loop(
    motion: PlannedMotion,
    *,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float = 1e-12,
    progress: Callable[[float, str], None] | None = None,
    engine: str = "auto",
    window: float | None = DRIFT_WINDOW,
) -> OpenLoopSimulation:
    """Simulate both arms open loop under the plan's torques (linear between samples).

    Args:
        motion: The plan.
        method: A :func:`scipy.integrate.solve_ivp` method (``"DOP853"``, ``"Radau"``...).
        rtol: Relative tolerance of the integrator.
        atol: Absolute tolerance of the integrator [rad, rad/s].
        progress: Called as ``progress(fraction, message)`` with fraction in [0, 1].
        engine: ``"compiled"``: the verifier's compiled DOP853 and forward dynamics
            (:mod:`coordspace.verify.open_loop`, planar arms only), ``method`` must be
            ``"DOP853"``; ``"scipy"``: :func:`~scipy.integrate.solve_ivp` with the robot
            model's forward dynamics on every piece, ~10³ times slower for planar arms (for
            cross-checks and other methods); ``"auto"`` (default): compiled for DOP853 and
            planar arms, else scipy.
        window: Length [s] of the open loop's windows: each starts from the plan's state at
            the first sample at or after a multiple of it (see the module notes); None: one
            open loop over the whole plan.

    Returns:
        The drift of each end effector at the sample instants.

    Raises:
        SimulationError: The integrator failed.
        ModelError: ``engine`` is unknown, or ``"compiled"`` with a method other than DOP853
            or with arms from URDF, or ``window`` is not None nor a number > 0.
    """
    if window is not None and (isinstance(window, bool) or not isinstance(window, (int, float))
                               or not (math.isfinite(window) and window > 0)):
        raise ModelError("window", window, "must be None or a number > 0 [s]")
    if engine not in (*ENGINES, "auto"):
        raise ModelError("engine", engine, f"must be 'auto' or one of {', '.join(ENGINES)}")
    planar = all(isinstance(arm, PlanarArm) for arm in motion.scenario.arms)
    if engine == "auto":
        engine = "compiled" if method == "DOP853" and planar else "scipy"
    if engine == "compiled" and method != "DOP853":
        raise ModelError("method", method, "the compiled engine integrates with DOP853 only; "
                                           "use engine='scipy' for other solve_ivp methods")
    if engine == "compiled" and not planar:
        raise ModelError("engine", engine, "the compiled engine simulates planar arms only; "
                                           "use engine='scipy' (or 'auto') for arms from URDF")
    start = time.perf_counter()
    results = []
    for r, (task, robot) in enumerate(zip(motion.scenario.robots, motion.robots, strict=True)):
        arm = task.arm
        message = f"simulating robot {r + 1} ({arm.name})"

        def report(fraction, r=r, message=message):
            if progress is not None:
                progress((r + fraction) / 2, message)

        states, evaluations = _simulate_robot(arm, motion.t, robot, method, rtol, atol, engine,
                                              window, report)
        n = arm.n_joints
        path, tracking, rotation = drift_distances(task, robot, states[:, :n])
        results.append(DriftResult(arm.name, motion.t, states[:, :n], states[:, n:], path,
                                   tracking, evaluations, rotation))
        logger.info("%s: open-loop drift from the path ≤ %.3g m (%.3g m at the end), from the "
                    "plan ≤ %.3g m, %d evaluations", arm.name, results[-1].max_path_drift,
                    results[-1].end_path_drift, results[-1].max_tracking_drift, evaluations)
    seconds = time.perf_counter() - start
    return OpenLoopSimulation(tuple(results), method, rtol, atol, seconds,  # type: ignore[arg-type]
                              engine, window)


#: The drift rule's floor [m] and slope [m/s] (see the module notes).
DRIFT_FLOOR = 0.5e-3
DRIFT_PER_PERIOD = 2.0
#: The drift rule, in words.
DRIFT_RULE = "the rule max(0.5 mm, 2 m/s · h) of the export period h"


def default_drift_tolerance(rate_hz: float) -> float:
    """The largest open-loop drift from the path that passes, for a plan exported at ``rate_hz``.

    ``max(0.5 mm, 2 m/s · h)`` with h = 1 / ``rate_hz``; see the module notes for the
    measurements behind it.

    Args:
        rate_hz: The export rate [Hz], > 0.

    Returns:
        The tolerance [m].

    Raises:
        ModelError: ``rate_hz`` is not a number > 0.
    """
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)) or not (
            math.isfinite(rate_hz) and rate_hz > 0):
        raise ModelError("rate_hz", rate_hz, "must be a number > 0 [Hz]")
    return max(DRIFT_FLOOR, DRIFT_PER_PERIOD / rate_hz)
