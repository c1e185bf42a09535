r"""The two robots as one system along a coordination curve (paper Section 4).

Along a curve σ ↦ (s1(σ), s2(σ)), the joint vector of both robots is
:math:`q(\sigma) = [\theta^1(s_1(\sigma)), \theta^2(s_2(\sigma))]`, so with ' = d/dσ

.. math::

    q' = \theta_s\, s', \qquad q'' = \theta_{ss}\, s'^2 + \theta_s\, s'',\qquad
    \dot q = q' \dot\sigma, \qquad \ddot q = q' \ddot\sigma + q'' \dot\sigma^2,

and the torques of every joint are

.. math::

    \tau = a(\sigma)\,\ddot\sigma + b(\sigma)\,\dot\sigma^2 + c(\sigma) + v(\sigma)\,\dot\sigma,
    \quad a = M q', \quad b = M q'' + C(q, q') q', \quad c = g(q) + F_c\,\mathrm{sign}(q'),
    \quad v = F_v q'

(for σ̇ > 0). The system is block-diagonal: each robot's coefficients come from one
compiled call over all σ (three Newton–Euler passes per point,
:func:`~coordspace.robots.dynamics.coefficients`), no per-point callbacks.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from coordspace.curves import Curve, FunctionCurve
from coordspace.exceptions import CurveError, ModelError
from coordspace.scenario import Scenario
from coordspace.timing.stops import CurveEvents, curve_events

__all__ = ["CoupledSystem", "SystemLimits", "SystemSample"]


@dataclass(frozen=True)
class SystemSample:
    """The coupled system at σ samples; joints of robot 1 first, then robot 2 (m = n1 + n2).

    Attributes:
        sigma: Curve parameter, shape (N,).
        s: Path parameters (s1, s2), shape (N, 2).
        ds: ds_r/dσ, shape (N, 2).
        dds: d²s_r/dσ², shape (N, 2).
        q: Joint angles [rad], shape (N, m).
        dq: dq/dσ [rad], shape (N, m).
        ddq: d²q/dσ² [rad], shape (N, m).
        a: Torque per unit σ̈ [N m s²], shape (N, m).
        b: Torque per unit σ̇² [N m s²], shape (N, m).
        c: Torque independent of the motion (gravity, Coulomb friction) [N m], shape (N, m).
        v: Torque per unit σ̇ (viscous friction) [N m s], shape (N, m).
    """

    sigma: np.ndarray
    s: np.ndarray
    ds: np.ndarray
    dds: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    v: np.ndarray

    def take(self, index: np.ndarray) -> SystemSample:
        """The sample at some of its points (an index or a boolean mask over N)."""
        return SystemSample(*(getattr(self, f.name)[index] for f in dataclasses.fields(self)))

    def torque(self, ddsigma: np.ndarray, dsigma: np.ndarray) -> np.ndarray:
        """τ for σ̈ and σ̇ of shape (N,) [N m], shape (N, m)."""
        dsigma = np.asarray(dsigma, dtype=float)[:, None]
        return (self.a * np.asarray(ddsigma, dtype=float)[:, None] + self.b * dsigma**2
                + self.c + self.v * dsigma)


@dataclass(frozen=True)
class SystemLimits:
    """Every limit of the coupled system, per joint (m,) or per robot (2,).

    Infinite bounds mean "no limit".

    Attributes:
        torque_lower: Lower torque limits [N m], (m,).
        torque_upper: Upper torque limits [N m], (m,).
        no_load_speed: DC-motor no-load speeds ω0 [rad/s], (m,), inf where none: the torque
            bounds scale by (1 − |q̇|/ω0).
        velocity_lower: Lower joint velocity limits [rad/s], (m,).
        velocity_upper: Upper joint velocity limits [rad/s], (m,).
        acceleration_lower: Lower joint acceleration limits [rad/s²], (m,).
        acceleration_upper: Upper joint acceleration limits [rad/s²], (m,).
        path_speed: End-effector speed limit along each path [m/s], (2,), inf where none.
        path_length: Length of each path [m], (2,).
        robot: Robot index (0 or 1) of each joint, (m,).
        joint: Joint index within its robot, (m,).
        names: Robot names.
    """

    torque_lower: np.ndarray
    torque_upper: np.ndarray
    no_load_speed: np.ndarray
    velocity_lower: np.ndarray
    velocity_upper: np.ndarray
    acceleration_lower: np.ndarray
    acceleration_upper: np.ndarray
    path_speed: np.ndarray
    path_length: np.ndarray
    robot: np.ndarray
    joint: np.ndarray
    names: tuple[str, str]

    @property
    def has_torque_speed(self) -> bool:
        """Whether any joint has a torque–speed line (velocity-dependent torque limits)."""
        return bool(np.any(np.isfinite(self.no_load_speed)))

    @property
    def has_acceleration(self) -> bool:
        """Whether any joint has acceleration limits."""
        return bool(np.any(np.isfinite(self.acceleration_lower))
                    or np.any(np.isfinite(self.acceleration_upper)))

    def joint_name(self, k: int) -> str:
        """'joint j of robot r (name)' for stacked joint index k."""
        r = int(self.robot[k])
        return f"joint {int(self.joint[k]) + 1} of robot {r + 1} ({self.names[r]})"

    def torque_bounds(self, dq_dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Torque bounds [N m] at joint velocities ``dq_dt`` (N, m), torque–speed lines applied."""
        scale = np.clip(1.0 - np.abs(dq_dt) / self.no_load_speed, 0.0, None)
        return self.torque_lower * scale, self.torque_upper * scale


def _bounds(values, n: int) -> tuple[np.ndarray, np.ndarray]:
    if values is None:
        return np.full(n, -np.inf), np.full(n, np.inf)
    arr = np.asarray(values, dtype=float)
    return arr[:, 0].copy(), arr[:, 1].copy()


class CoupledSystem:
    """Both robots of a scenario along a coordination curve.

    Args:
        scenario: The scenario (its joint paths give θ(s), θ'(s), θ''(s)).
        curve: The coordination curve, a :class:`~coordspace.curves.Curve` (its exact
            σ-derivatives, breakpoints and corners are used; turn an expression or points
            into one with :func:`~coordspace.curves.as_curve`).

    Raises:
        CurveError: ``curve`` is not a :class:`~coordspace.curves.Curve`, or is a
            :class:`~coordspace.curves.FunctionCurve`, whose derivatives are finite
            differences (off by ~1e-6 in s'' and blind to corners: a time scaling on it would
            not be the motion the robots execute).

    Its :attr:`breakpoints` and :attr:`stops` (see :mod:`~coordspace.timing.stops`) are the
    one place that decides where the coefficients may jump and where σ̇ must be 0; every
    time-scaling method and the audit use them.
    """

    def __init__(self, scenario: Scenario, curve: Curve):
        if not isinstance(curve, Curve):
            raise CurveError("curve", type(curve).__name__,
                             "must be a Curve (evaluate, breakpoints, corners, label); "
                             "coordspace.curves.as_curve turns an expression or points into "
                             "one")
        if isinstance(curve, FunctionCurve):
            raise CurveError("curve", curve.label,
                             "needs exact σ-derivatives, breakpoints and corners for time "
                             "scaling; a function σ ↦ (s1, s2) has finite differences only: "
                             "give an expression of s1, (K, 2) points or a "
                             "CoordinationCurve spline",
                             message="a function σ ↦ (s1, s2) has finite-difference "
                             "derivatives only; time scaling needs exact ones: give an "
                             "expression of s1, (K, 2) points or a CoordinationCurve spline")
        self.scenario = scenario
        self.curve = curve
        self.paths = scenario.joint_paths
        self.arms = scenario.arms
        self.n_joints = tuple(a.n_joints for a in self.arms)
        self.limits = self._limits()

    def _limits(self) -> SystemLimits:
        parts = {k: [] for k in ("tl", "tu", "w", "vl", "vu", "al", "au", "robot", "joint")}
        for r, arm in enumerate(self.arms):
            n = arm.n_joints
            parts["tl"].append(arm.torque_lower)
            parts["tu"].append(arm.torque_upper)
            parts["w"].append(np.full(n, np.inf) if arm.no_load_speeds is None
                              else np.asarray(arm.no_load_speeds, dtype=float))
            for key, values in (("v", arm.joint_velocity_limits),
                                ("a", arm.joint_acceleration_limits)):
                lo, hi = _bounds(values, n)
                parts[key + "l"].append(lo)
                parts[key + "u"].append(hi)
            parts["robot"].append(np.full(n, r))
            parts["joint"].append(np.arange(n))
        cat = {k: np.concatenate(v) for k, v in parts.items()}
        speeds = np.array([np.inf if t.path_speed_limit is None else t.path_speed_limit
                           for t in self.scenario.robots])
        return SystemLimits(
            cat["tl"], cat["tu"], cat["w"], cat["vl"], cat["vu"], cat["al"], cat["au"],
            speeds, np.array([t.path.length for t in self.scenario.robots]),
            cat["robot"].astype(int), cat["joint"].astype(int),
            (self.scenario.robots[0].name, self.scenario.robots[1].name))

    @cached_property
    def events(self) -> CurveEvents:
        """Breakpoints, stops and the robots' passages through their paths' corners."""
        return curve_events(self.curve, self.paths)

    @property
    def breakpoints(self) -> np.ndarray:
        """σ where the coefficients may jump, from 0 to 1, shape (B,)."""
        return self.events.breakpoints

    @property
    def stops(self) -> np.ndarray:
        """Interior σ where σ̇ must be 0 (curve corners, corners of the paths), shape (S,)."""
        return self.events.stops

    def evaluate(self, sigma: np.ndarray, side: str = "right") -> SystemSample:
        """Coefficients and joint motion at curve parameters ``sigma`` in [0, 1], shape (N,).

        Args:
            sigma: Curve parameters, shape (N,).
            side: ``"right"`` (where derivatives jump, those of the following piece) or
                ``"left"`` (those of the preceding piece: the curve and the paths are
                evaluated one floating-point step before σ and s_r, so that the left-hand
                limits are seen exactly at breakpoints of either).
        """
        if side not in ("right", "left"):
            raise ModelError("side", side, "must be 'right' or 'left'")
        sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        at = sigma if side == "right" else np.maximum(np.nextafter(sigma, -np.inf), 0.0)
        cs = self.curve.evaluate(at)
        s = np.stack((cs.s1, cs.s2), axis=1)
        ds = np.stack((cs.ds1, cs.ds2), axis=1)
        dds = np.stack((cs.dds1, cs.dds2), axis=1)
        cols = {k: [] for k in ("q", "dq", "ddq", "a", "b", "c", "v")}
        for r, (path, arm) in enumerate(zip(self.paths, self.arms, strict=True)):
            s_r = np.clip(s[:, r], 0.0, 1.0)
            if side == "left":
                s_r = np.maximum(np.nextafter(s_r, -np.inf), 0.0)
            jp = path.evaluate(s_r)
            q = jp.q
            dq = jp.dq * ds[:, r, None]
            ddq = jp.ddq * ds[:, r, None] ** 2 + jp.dq * dds[:, r, None]
            a, b, c = arm.coefficients(q, dq, ddq)  # the robot interface, either kind
            c = c + np.asarray(arm.coulomb_friction) * np.sign(dq)
            v = np.asarray(arm.viscous_friction) * dq
            for key, value in (("q", q), ("dq", dq), ("ddq", ddq), ("a", a), ("b", b),
                               ("c", c), ("v", v)):
                cols[key].append(value)
        cat = {k: np.concatenate(v, axis=1) for k, v in cols.items()}
        return SystemSample(sigma, s, ds, dds, cat["q"], cat["dq"], cat["ddq"], cat["a"],
                            cat["b"], cat["c"], cat["v"])
