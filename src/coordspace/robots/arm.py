"""The planar arm model: links, base, limits, friction and gravity.

A :class:`PlanarArm` is a chain of n ≥ 1 revolute joints whose axes are normal to one plane.
Joint angles follow the conventions of DESIGN.md: θ1 is measured from the base's x axis
(the plane's x axis rotated by ``base_angle``), counter-clockwise positive; θj (j > 1) is
relative to the previous link. The kinematics, inverse kinematics and dynamics are methods
of the arm, implemented in the sibling modules.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.robots import dynamics as _dyn
from coordspace.robots import ik as _ik
from coordspace.robots import kinematics as _kin
from coordspace.robots.limits import as_bounds, as_per_joint, finite_number

__all__ = ["Elbow", "Link", "PlanarArm"]

Elbow = Literal["positive", "negative"]


@dataclass(frozen=True)
class Link:
    """One rigid link, from its joint outwards.

    Attributes:
        length: Joint-to-joint (or joint-to-tool) length [m], > 0.
        mass: Mass [kg], > 0.
        com: Distance of the centre of mass from the link's joint, along the link [m].
            Default: ``length / 2``.
        inertia: Moment of inertia about the centre of mass, about the joint axis [kg m²].
            Default: uniform rod, ``mass * length**2 / 12``.
        radius: Capsule radius of the link's collision geometry [m], ≥ 0. Default 0.
    """

    length: float
    mass: float
    com: float | None = None
    inertia: float | None = None
    radius: float = 0.0

    def __post_init__(self) -> None:
        length = finite_number(self.length, "length")
        if length <= 0:
            raise ModelError("length", self.length, "must be > 0 [m]")
        mass = finite_number(self.mass, "mass")
        if mass <= 0:
            raise ModelError("mass", self.mass, "must be > 0 [kg]")
        com = length / 2 if self.com is None else finite_number(self.com, "com")
        inertia = (mass * length**2 / 12 if self.inertia is None
                   else finite_number(self.inertia, "inertia"))
        if inertia < 0:
            raise ModelError("inertia", self.inertia, "must be ≥ 0 [kg m^2]")
        radius = finite_number(self.radius, "radius")
        if radius < 0:
            raise ModelError("radius", self.radius, "must be ≥ 0 [m]")
        for name, value in (("length", length), ("mass", mass), ("com", com),
                            ("inertia", inertia), ("radius", radius)):
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class PlanarArm:
    """A planar serial arm of revolute joints.

    Attributes:
        links: The links from the base outwards, n ≥ 1.
        torque_limits: ``(lower, upper)`` per joint [N m]; pass n positive numbers for
            symmetric limits. Must contain 0.
        base: Base position in the plane [m], shape (2,).
        base_angle: Rotation of the base's x axis from the plane's x axis [rad].
        elbow: Inverse-kinematics branch of 2-link arms: ``"positive"`` (θ2 > 0) or
            ``"negative"`` (θ2 < 0).
        joint_limits: Optional ``(lower, upper)`` position limits per joint [rad].
        joint_velocity_limits: Optional ``(lower, upper)`` velocity limits per joint [rad/s];
            n positive numbers for symmetric limits.
        joint_acceleration_limits: Optional ``(lower, upper)`` acceleration limits per joint
            [rad/s²]; n positive numbers for symmetric limits.
        no_load_speeds: Optional DC-motor no-load speed ω0 per joint [rad/s]: the torque
            limits shrink linearly with speed, |τ| ≤ τ_max (1 − |q̇|/ω0) (torque–speed line).
        viscous_friction: Viscous friction coefficient per joint [N m s/rad] (τ += b q̇).
        coulomb_friction: Coulomb friction per joint [N m] (τ += c sign(q̇)).
        gravity: Gravity along −y of the plane [m/s²]; 0 for a horizontal (SCARA) arm.
        name: Name used in messages and outputs.
    """

    links: tuple[Link, ...]
    torque_limits: tuple[tuple[float, float], ...]
    base: tuple[float, float] = (0.0, 0.0)
    base_angle: float = 0.0
    elbow: Elbow = "positive"
    joint_limits: tuple[tuple[float, float], ...] | None = None
    joint_velocity_limits: tuple[tuple[float, float], ...] | None = None
    joint_acceleration_limits: tuple[tuple[float, float], ...] | None = None
    no_load_speeds: tuple[float, ...] | None = None
    viscous_friction: tuple[float, ...] | None = None
    coulomb_friction: tuple[float, ...] | None = None
    gravity: float = 0.0
    name: str = "robot"
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        links = tuple(self.links) if isinstance(self.links, Sequence) else self.links
        if not isinstance(links, tuple) or not links:
            raise ModelError("links", self.links, "must be a non-empty list of Link")
        for j, link in enumerate(links):
            if not isinstance(link, Link):
                raise ModelError(f"links[{j}]", link, "must be a Link")
        n = len(links)
        set_ = object.__setattr__
        set_(self, "links", links)
        set_(self, "torque_limits", as_bounds(self.torque_limits, n, "torque_limits",
                                              contain_zero=True))
        base = np.asarray(self.base, dtype=float) if not isinstance(self.base, str) else None
        if base is None or base.shape != (2,) or not np.all(np.isfinite(base)):
            raise ModelError("base", self.base, "must be a point [x, y] in metres")
        set_(self, "base", (float(base[0]), float(base[1])))
        set_(self, "base_angle", finite_number(self.base_angle, "base_angle"))
        if self.elbow not in ("positive", "negative"):
            raise ModelError("elbow", self.elbow,
                             "must be 'positive' (θ2 > 0) or 'negative' (θ2 < 0)")
        if self.joint_limits is not None:
            set_(self, "joint_limits", as_bounds(self.joint_limits, n, "joint_limits"))
        if self.joint_velocity_limits is not None:
            set_(self, "joint_velocity_limits", as_bounds(
                self.joint_velocity_limits, n, "joint_velocity_limits", contain_zero=True))
        if self.joint_acceleration_limits is not None:
            set_(self, "joint_acceleration_limits", as_bounds(
                self.joint_acceleration_limits, n, "joint_acceleration_limits", contain_zero=True))
        if self.no_load_speeds is not None:
            speeds = as_per_joint(self.no_load_speeds, n, "no_load_speeds")
            for j, w in enumerate(speeds):
                if w <= 0:
                    raise ModelError(f"no_load_speeds[{j}]", w, "must be > 0 [rad/s]")
            set_(self, "no_load_speeds", speeds)
        set_(self, "viscous_friction",
             as_per_joint(0.0 if self.viscous_friction is None else self.viscous_friction, n,
                          "viscous_friction"))
        set_(self, "coulomb_friction",
             as_per_joint(0.0 if self.coulomb_friction is None else self.coulomb_friction, n,
                          "coulomb_friction"))
        gravity = finite_number(self.gravity, "gravity")
        if gravity < 0:
            raise ModelError("gravity", self.gravity, "must be ≥ 0 [m/s^2] (it acts along -y)")
        set_(self, "gravity", gravity)
        if not isinstance(self.name, str) or not self.name:
            raise ModelError("name", self.name, "must be a non-empty string")

    # ----------------------------------------------------------------- parameters
    def _array(self, key: str, build) -> np.ndarray:
        value = self._cache.get(key)
        if value is None:
            value = np.asarray(build(), dtype=float)
            value.setflags(write=False)
            self._cache[key] = value
        return value

    @property
    def n_joints(self) -> int:
        """Number of joints n."""
        return len(self.links)

    @property
    def lengths(self) -> np.ndarray:
        """Link lengths [m], shape (n,)."""
        return self._array("lengths", lambda: [lk.length for lk in self.links])

    @property
    def masses(self) -> np.ndarray:
        """Link masses [kg], shape (n,)."""
        return self._array("masses", lambda: [lk.mass for lk in self.links])

    @property
    def coms(self) -> np.ndarray:
        """Centre-of-mass distances along each link [m], shape (n,)."""
        return self._array("coms", lambda: [lk.com for lk in self.links])

    @property
    def inertias(self) -> np.ndarray:
        """Moments of inertia about each centre of mass [kg m²], shape (n,)."""
        return self._array("inertias", lambda: [lk.inertia for lk in self.links])

    @property
    def radii(self) -> np.ndarray:
        """Capsule radius of each link [m], shape (n,)."""
        return self._array("radii", lambda: [lk.radius for lk in self.links])

    @property
    def torque_lower(self) -> np.ndarray:
        """Lower torque limits [N m], shape (n,)."""
        return self._array("tl", lambda: [b[0] for b in self.torque_limits])

    @property
    def torque_upper(self) -> np.ndarray:
        """Upper torque limits [N m], shape (n,)."""
        return self._array("tu", lambda: [b[1] for b in self.torque_limits])

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer radius of the reachable annulus [m] (2-link arms: |l1 − l2|, l1 + l2).

        For n ≠ 2 the inner radius is the largest of 0 and ``2 max(l) − sum(l)``.
        """
        lengths = self.lengths
        total = float(lengths.sum())
        return max(0.0, 2 * float(lengths.max()) - total), total

    # ----------------------------------------------------------------- kinematics
    def forward_kinematics(self, q: np.ndarray) -> np.ndarray:
        """Positions of every joint point: base, elbow(s), end effector.

        Args:
            q: Joint angles [rad], shape (N, n) or (n,).

        Returns:
            Points [m], shape (N, n+1, 2) or (n+1, 2).
        """
        return _kin.joint_points(self, q)

    def end_effector(self, q: np.ndarray) -> np.ndarray:
        """End-effector position [m], shape (N, 2) or (2,)."""
        return _kin.joint_points(self, q)[..., -1, :]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """End-effector Jacobian ∂x/∂q [m/rad], shape (N, 2, n) or (2, n)."""
        return _kin.jacobian(self, q)

    def jacobian_dot_qdot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The time-derivative term J̇(q, q̇) q̇ [m/s²], shape (N, 2) or (2,)."""
        return _kin.jacobian_dot_qdot(self, q, dq)

    def jacobian_dot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Time derivative of the Jacobian J̇(q, q̇) [m/(rad s)], shape (N, 2, n) or (2, n)."""
        return _kin.jacobian_dot(self, q, dq)

    def inverse_kinematics(self, point: np.ndarray, elbow: Elbow | None = None) -> np.ndarray:
        """Analytic inverse kinematics of a 2-link arm.

        Args:
            point: End-effector position(s) [m], shape (N, 2) or (2,).
            elbow: Branch, default the arm's own.

        Returns:
            Joint angles [rad], shape (N, 2) or (2,), θ1 in [−π, π), θ2 of the branch's sign.

        Raises:
            UnreachableError: A point lies outside the reachable annulus.
            ModelError: The arm does not have exactly two links.
        """
        return _ik.inverse_kinematics(self, point, self.elbow if elbow is None else elbow)

    @property
    def capsule_radii(self) -> np.ndarray:
        """Radius of each link's capsule [m], shape (n,) (the robot interface's name)."""
        return self.radii

    @property
    def capsule_labels(self) -> tuple[str, ...]:
        """How messages name each capsule (``link 1``, ``link 2``, …)."""
        return tuple(f"link {k + 1}" for k in range(self.n_joints))

    def capsule_points(self, q: np.ndarray) -> np.ndarray:
        """End points of every link's capsule in 3-D (z = 0) [m], shape (N, n, 2, 3).

        Link j runs from joint point j to joint point j + 1 (:meth:`forward_kinematics`).
        """
        pts = np.asarray(self.forward_kinematics(np.atleast_2d(q)))
        ends = np.stack((pts[:, :-1], pts[:, 1:]), axis=2)
        return np.concatenate((ends, np.zeros((*ends.shape[:-1], 1))), axis=-1)

    # ----------------------------------------------------------------- dynamics
    def coefficients(self, q: np.ndarray, dq_ds: np.ndarray, ddq_ds: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, b, c) of τ = a s̈ + b ṡ² + c along a path q(s) (no friction), each (N, n).

        See :func:`coordspace.robots.dynamics.coefficients`; the arm's own gravity.
        """
        return _dyn.coefficients(self, np.atleast_2d(q), np.atleast_2d(dq_ds),
                                 np.atleast_2d(ddq_ds), self.gravity)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix M(q) [kg m²], shape (N, n, n) or (n, n)."""
        return _dyn.mass_matrix(self, q)

    def coriolis(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Coriolis and centrifugal torques C(q, q̇) q̇ [N m], shape (N, n) or (n,)."""
        return _dyn.rnea(self, q, dq, np.zeros_like(np.asarray(dq, dtype=float)), gravity=0.0)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q) [N m], shape (N, n) or (n,)."""
        q = np.asarray(q, dtype=float)
        zeros = np.zeros_like(q)
        return _dyn.rnea(self, q, zeros, zeros, gravity=self.gravity)

    def friction(self, dq: np.ndarray) -> np.ndarray:
        """Friction torques b q̇ + c sign(q̇) [N m], shape (N, n) or (n,)."""
        return _dyn.friction_torque(self.viscous_friction, self.coulomb_friction, dq)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Joint torques τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + friction(q̇).

        Args:
            q: Joint angles [rad], shape (N, n) or (n,).
            dq: Joint velocities [rad/s], same shape.
            ddq: Joint accelerations [rad/s²], same shape.

        Returns:
            Torques [N m], same shape.
        """
        tau = _dyn.rnea(self, q, dq, ddq, gravity=self.gravity)
        return tau + self.friction(dq)

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint accelerations q̈ = M⁻¹ (τ − C q̇ − g − friction) [rad/s²], shape of ``q``."""
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        bias = self.inverse_dynamics(q, dq, np.zeros_like(q))
        rhs = np.asarray(tau, dtype=float) - bias
        return np.linalg.solve(self.mass_matrix(q), rhs[..., None])[..., 0]


def check_link_count(arm: PlanarArm, n: int, what: str) -> None:
    """Raise :class:`ModelError` unless ``arm`` has exactly ``n`` links."""
    if arm.n_joints != n:
        raise ModelError(f"{arm.name}.links", arm.n_joints, f"{what} needs exactly {n} links")

