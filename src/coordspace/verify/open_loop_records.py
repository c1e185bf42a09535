"""The records that the compiled open loop (:mod:`coordspace.verify.open_loop`) reads.

Named tuples of arrays and numbers, which the compiled kernels take as arguments and read by
field name: the arm, the torque pieces, the integrator's tableau and tolerances, and the work
arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "ArmParameters",
    "DynamicsWork",
    "PieceTorque",
    "RightHandSide",
    "StageWork",
    "Tableau",
    "Tolerances",
    "TorquePieces",
]


class Tableau(NamedTuple):
    """A Runge–Kutta tableau with two embedded error estimates, s stages."""

    #: Stage coefficients, shape (s, s) (strictly lower triangular).
    a: np.ndarray
    #: Weights of the solution, shape (s,).
    b: np.ndarray
    #: Nodes (fractions of the step), shape (s,).
    c: np.ndarray
    #: Weights of the order-3 error estimate, shape (s + 1,) (the last on f at the step's end).
    e3: np.ndarray
    #: Weights of the order-5 error estimate, shape (s + 1,).
    e5: np.ndarray


class ArmParameters(NamedTuple):
    """The parameters of a planar arm (n joints) that its forward dynamics reads."""

    #: Direction of the first link at q = 0 [rad].
    base_angle: float
    #: Gravity along −y [m/s²].
    gravity: float
    #: Link lengths [m], shape (n,).
    lengths: np.ndarray
    #: Distance of each centre of mass from its joint, along the link [m], shape (n,).
    coms: np.ndarray
    #: Link masses [kg], shape (n,).
    masses: np.ndarray
    #: Inertias about the centres of mass [kg m²], shape (n,).
    inertias: np.ndarray
    #: Viscous friction coefficients [N m s/rad], shape (n,).
    viscous: np.ndarray


class DynamicsWork(NamedTuple):
    """Work arrays of :func:`_accelerations` for n joints (see :func:`_dynamics_work`)."""

    #: cos of each link's absolute angle, shape (n,).
    ux: np.ndarray
    #: sin of each link's absolute angle, shape (n,).
    uy: np.ndarray
    #: Absolute angular velocity of each link [rad/s], shape (n,).
    omega: np.ndarray
    #: x of each centre of mass' acceleration at q̈ = 0 [m/s²], shape (n,).
    com_ax: np.ndarray
    #: y of it [m/s²], shape (n,).
    com_ay: np.ndarray
    #: τ − C q̇ − g − friction [N m], then the forward solve's result, shape (n,).
    rhs: np.ndarray
    #: x row of a centre of mass' velocity Jacobian [m], shape (n,).
    jac_x: np.ndarray
    #: Mass matrix M [kg m²], shape (n, n).
    mass: np.ndarray
    #: Its Cholesky factor L (lower), shape (n, n).
    low: np.ndarray
    #: The applied torque at the evaluated instant [N m], shape (n,).
    tau: np.ndarray


class PieceTorque(NamedTuple):
    """The torque on one piece: τ(t) = base + slope (t − reference), minus ``coulomb``."""

    #: Torque at ``reference`` [N m], shape (n,).
    base: np.ndarray
    #: Its rate [N m/s], shape (n,).
    slope: np.ndarray
    #: Instant where the torque is ``base`` [s], shape (n,).
    reference: np.ndarray
    #: Coulomb friction torque, fixed on the piece [N m], shape (n,).
    coulomb: np.ndarray


class RightHandSide(NamedTuple):
    """The ODE y' = f(t, y) of one piece, y = (q, q̇) of shape (2n,): see :func:`_rhs`."""

    #: The piece's torque.
    torque: PieceTorque
    #: The arm.
    arm: ArmParameters
    #: Work arrays of its dynamics.
    work: DynamicsWork


class StageWork(NamedTuple):
    """Work arrays of one Runge–Kutta step of a state of size d = 2n, s stages."""

    #: f at the step's start (the accepted step's end, after it), shape (d,).
    f: np.ndarray
    #: The stages' derivatives, then f at the step's end, shape (s + 1, d).
    k: np.ndarray
    #: The state at a stage, shape (d,).
    trial: np.ndarray
    #: The state at the step's end, shape (d,).
    y_new: np.ndarray
    #: f there, shape (d,).
    f_new: np.ndarray


class Tolerances(NamedTuple):
    """The integrator's error control: scale ``atol + rtol·|y|`` of the local error."""

    #: Relative tolerance.
    rtol: float
    #: Absolute tolerance [rad, rad/s].
    atol: float


class TorquePieces(NamedTuple):
    """P consecutive pieces of linear torque of one arm (n joints), in time order."""

    #: Start of each piece [s], shape (P,).
    starts: np.ndarray
    #: End of each piece [s], shape (P,).
    ends: np.ndarray
    #: τ(t) = base + slope (t − reference) on each piece [N m], shape (P, n).
    base: np.ndarray
    #: [N m/s], shape (P, n).
    slope: np.ndarray
    #: [s], shape (P, n).
    reference: np.ndarray
    #: The Coulomb friction torque on each piece [N m], shape (P, n).
    coulomb: np.ndarray
    #: Row of the output states that receives the state at the piece's end, −1 for none,
    #: int64, shape (P,).
    sample: np.ndarray
