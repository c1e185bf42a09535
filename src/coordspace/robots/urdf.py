"""Serial arms of revolute joints loaded from URDF, with kinematics and dynamics by pinocchio.

A :class:`UrdfArm` wraps a pinocchio model built from a URDF file: one serial chain of
revolute joints (``continuous`` counts as revolute; prismatic, floating, planar and mimic
joints are refused). The mass matrix (CRBA), inverse (RNEA) and forward (ABA) dynamics come
from pinocchio. Forward kinematics, the TCP Jacobian and J̇q̇ (from the chain read off the
pinocchio model once: :mod:`coordspace.robots.urdf_kinematics`) and the path torque
coefficients (:mod:`coordspace.robots.urdf_rnea`) are evaluated over all configurations at
once in compiled kernels, tested against pinocchio.

Frames. Pinocchio works in the robot's base frame (the URDF root link); the arm's ``base`` is
the 4×4 pose of that frame in the WORLD frame, from ``xyz`` [m] and ``rpy`` [rad]
(roll-pitch-yaw as URDF: R = Rz(yaw) Ry(pitch) Rx(roll)). All outputs are in the world frame
(Jacobians and accelerations world-aligned, at the TCP). Gravity ``g`` [m/s²] acts along −z of
the world, so in the base frame it is baseᵀ (0, 0, −g).

Collision geometry: :class:`~coordspace.robots.capsules.Capsule` records fixed in frames of
the model, placed in the world by :meth:`UrdfArm.capsule_points`. Only robot-versus-robot
distance matters; self-collision (one robot's capsules against each other, adjacent links
included) is out of scope.

Arrays follow DESIGN.md: configurations (N, n) in, (N, ...) out; a single (n,) gives the
result without the leading axis.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coordspace.exceptions import ModelError
from coordspace.robots import urdf_kinematics as kin
from coordspace.robots.capsules import Capsule
from coordspace.robots.dynamics import friction_torque
from coordspace.robots.limits import as_bounds, as_per_joint, finite_number
from coordspace.robots.urdf_file import (
    UrdfJoint,
    base_transform,
    read_urdf,
    rpy_matrix,
)
from coordspace.robots.urdf_kinematics import frame_point
from coordspace.robots.urdf_rnea import chain_arrays, path_coefficients

__all__ = ["TcpPose", "UrdfArm", "rpy_matrix"]

class TcpPose(NamedTuple):
    """Poses of one frame in the world frame."""

    #: Positions [m], shape (N, 3) or (3,).
    position: np.ndarray
    #: Rotation matrices (frame axes as columns, in world coordinates), (N, 3, 3) or (3, 3).
    rotation: np.ndarray


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    a.setflags(write=False)
    return a


def _readonly_int(a: object) -> np.ndarray:
    a = np.array(a, dtype=np.int64)
    a.setflags(write=False)
    return a


class UrdfArm:
    """A serial chain of revolute joints from a URDF file, dynamics by pinocchio.

    Attributes (read-only):
        name: Robot name used in messages (default the URDF's ``<robot name>``).
        urdf_path: The URDF file.
        model: The pinocchio model (base frame; gravity ``baseᵀ (0, 0, −g)``).
        n_joints: Number of joints n.
        joint_names: Joint names in chain order (pinocchio's order), n entries.
        tcp_frame: Name of the tool-centre-point frame.
        base: World pose of the base (the URDF root link), 4×4.
        gravity: Gravity along −z of the world [m/s²], ≥ 0.
        torque_limits: ``(lower, upper)`` per joint [N m] (URDF ``<limit effort>`` by default).
        joint_limits: ``(lower, upper)`` per joint [rad] (URDF lower/upper by default;
            ``(-inf, inf)`` for a continuous joint).
        joint_velocity_limits: ``(lower, upper)`` per joint [rad/s] (URDF ``<limit
            velocity>`` by default), or None where the URDF gives none for some joint.
        joint_acceleration_limits: ``(lower, upper)`` per joint [rad/s²] or None.
        no_load_speeds: Torque–speed line's no-load speed per joint [rad/s] or None.
        viscous_friction: Per joint [N m s/rad] (τ += b q̇); zeros by default.
        coulomb_friction: Per joint [N m] (τ += c sign(q̇)); zeros by default.
        capsules: Collision capsules fixed in frames of the model.

    The methods share one pinocchio ``Data`` per arm: do not call one arm from several
    threads at once. An arm pickles as its constructor's arguments (processes are fine).
    """

    def __init__(
        self,
        urdf: str | Path,
        *,
        name: str | None = None,
        tcp_frame: str | None = None,
        base: Mapping | np.ndarray | None = None,
        gravity: float = 0.0,
        torque_limits: object = None,
        joint_limits: object = None,
        joint_velocity_limits: object = None,
        joint_acceleration_limits: object = None,
        no_load_speeds: object = None,
        viscous_friction: object = None,
        coulomb_friction: object = None,
        capsules: Sequence[Capsule] = (),
    ) -> None:
        """Load the URDF and check every setting.

        Args:
            urdf: Path of the URDF file.
            name: Robot name; default the URDF's robot name.
            tcp_frame: Frame of the tool centre point; default ``tool0`` if the URDF has
                one, else the last link.
            base: ``{xyz: [..], rpy: [..]}`` [m, rad] or a 4×4 transform; default identity.
            gravity: Gravity along −z of the world [m/s²].
            torque_limits: Override: n positive numbers or n ``[lower, upper]`` pairs [N m].
            joint_limits: Override: n ``[lower, upper]`` pairs (or n positive numbers) [rad].
            joint_velocity_limits: Override, as torque limits [rad/s].
            joint_acceleration_limits: Optional, as torque limits [rad/s²].
            no_load_speeds: Optional, n positive numbers [rad/s].
            viscous_friction: Optional, a number or n numbers ≥ 0 [N m s/rad].
            coulomb_friction: Optional, a number or n numbers ≥ 0 [N m].
            capsules: Collision capsules; each frame must exist in the model.

        Raises:
            ModelError: A missing or malformed file, a refused joint type, a model that is not
                one serial chain ending at the TCP, an unknown frame, a bad limit.
        """
        set_ = object.__setattr__
        set_(self, "_arguments", dict(
            name=name, tcp_frame=tcp_frame, base=base, gravity=gravity,
            torque_limits=torque_limits, joint_limits=joint_limits,
            joint_velocity_limits=joint_velocity_limits,
            joint_acceleration_limits=joint_acceleration_limits, no_load_speeds=no_load_speeds,
            viscous_friction=viscous_friction, coulomb_friction=coulomb_friction,
            capsules=tuple(capsules) if isinstance(capsules, Sequence) else capsules))
        path = Path(urdf)
        if not path.is_file():
            raise ModelError("urdf", str(urdf), "must be an existing URDF file")
        xml, robot, urdf_joints = read_urdf(path)
        if name is None:
            name = robot
        if not isinstance(name, str) or not name:
            raise ModelError("name", name, "must be a non-empty string")
        set_(self, "name", name)
        set_(self, "urdf_path", path)
        try:
            model = pin.buildModelFromXML(xml)
        except (RuntimeError, ValueError) as exc:
            raise ModelError("urdf", str(path), f"must be a URDF pinocchio can read: {exc}") \
                from exc
        if model.nq != model.nv:
            raise ModelError(f"{name}.joints", list(model.names[1:]),
                             "must all be one-angle revolute joints")
        n = model.njoints - 1
        names = tuple(model.names[1:])
        for j in range(1, model.njoints):
            if model.parents[j] != j - 1:
                raise ModelError(f"{name}.joints", list(names),
                                 f"must form one serial chain; {names[j - 1]!r} hangs off "
                                 f"{model.names[model.parents[j]]!r}")
        set_(self, "n_joints", n)
        set_(self, "joint_names", names)
        set_(self, "tcp_frame", self._choose_tcp(model, tcp_frame))
        set_(self, "_tcp_id", model.getFrameId(self.tcp_frame))
        set_(self, "base", _readonly(base_transform(base, f"{name}.base")))
        g = finite_number(gravity, f"{name}.gravity")
        if g < 0:
            raise ModelError(f"{name}.gravity", gravity,
                             "must be ≥ 0 [m/s^2] (it acts along -z of the world)")
        set_(self, "gravity", g)
        model.gravity = pin.Motion(np.r_[self.base[:3, :3].T @ [0.0, 0.0, -g], 0.0, 0.0, 0.0],)
        model0 = model.copy()
        model0.gravity = pin.Motion.Zero()
        set_(self, "model", model)
        set_(self, "_model0", model0)
        set_(self, "_data", model.createData())
        set_(self, "_data0", model0.createData())
        set_(self, "_chain", kin.chain_from_model(model, self.base))
        set_(self, "_tcp_point", frame_point(model, self._tcp_id))
        set_(self, "_rnea_chain", chain_arrays(model))
        self._set_limits([urdf_joints[jn] for jn in names], torque_limits, joint_limits,
                         joint_velocity_limits, joint_acceleration_limits, no_load_speeds)
        set_(self, "viscous_friction", as_per_joint(
            0.0 if viscous_friction is None else viscous_friction, n,
            f"{name}.viscous_friction"))
        set_(self, "coulomb_friction", as_per_joint(
            0.0 if coulomb_friction is None else coulomb_friction, n,
            f"{name}.coulomb_friction"))
        self._set_capsules(capsules)

    # ----------------------------------------------------------------- construction
    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError(f"UrdfArm is read-only: cannot set {key!r}")

    def __reduce__(self) -> tuple:
        """Pickle as the constructor's arguments (the URDF is read again on loading)."""
        return _rebuild, (str(self.urdf_path), self._arguments)

    def __repr__(self) -> str:
        return (f"UrdfArm(name={self.name!r}, urdf={str(self.urdf_path)!r}, "
                f"n_joints={self.n_joints}, tcp_frame={self.tcp_frame!r})")

    def _choose_tcp(self, model: pin.Model, tcp_frame: str | None) -> str:
        bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        if tcp_frame is None:
            tcp_frame = "tool0" if model.existFrame("tool0") else bodies[-1]
        if not isinstance(tcp_frame, str) or not model.existFrame(tcp_frame):
            raise ModelError(f"{self.name}.tcp_frame", tcp_frame,
                             f"must be a frame of the URDF, one of {bodies}")
        frame = model.frames[model.getFrameId(tcp_frame)]
        last = model.njoints - 1
        if frame.parentJoint != last:
            raise ModelError(f"{self.name}.tcp_frame", tcp_frame,
                             f"must be moved by every joint: a frame after the last joint "
                             f"{model.names[last]!r}")
        return tcp_frame

    def _set_limits(self, joints: list[UrdfJoint], torque: object, position: object,
                    velocity: object, acceleration: object, speeds: object) -> None:
        n, name, set_ = self.n_joints, self.name, object.__setattr__
        if torque is None:
            for jt in joints:
                if jt.effort is None or jt.effort <= 0:
                    raise ModelError(f"{name}.torque_limits", jt.effort,
                                     f"the URDF gives no positive <limit effort> for joint "
                                     f"{jt.name!r}: pass torque_limits (n positive numbers)")
            torque = [jt.effort for jt in joints]
        set_(self, "torque_limits", as_bounds(torque, n, f"{name}.torque_limits",
                                              contain_zero=True))
        if position is None:
            pairs = []
            for jt in joints:
                if jt.continuous:
                    pairs.append((-math.inf, math.inf))
                elif jt.lower is None or jt.upper is None or not jt.lower < jt.upper:
                    raise ModelError(f"{name}.joint_limits", [jt.lower, jt.upper],
                                     f"the URDF gives no lower < upper for joint {jt.name!r}: "
                                     "pass joint_limits (n [lower, upper] pairs)")
                else:
                    pairs.append((jt.lower, jt.upper))
            set_(self, "joint_limits", tuple(pairs))
        else:
            set_(self, "joint_limits", as_bounds(position, n, f"{name}.joint_limits"))
        if velocity is None and all(jt.velocity and jt.velocity > 0 for jt in joints):
            velocity = [jt.velocity for jt in joints]
        set_(self, "joint_velocity_limits", None if velocity is None else as_bounds(
            velocity, n, f"{name}.joint_velocity_limits", contain_zero=True))
        set_(self, "joint_acceleration_limits", None if acceleration is None else as_bounds(
            acceleration, n, f"{name}.joint_acceleration_limits", contain_zero=True))
        if speeds is not None:
            speeds = as_per_joint(speeds, n, f"{name}.no_load_speeds")
            for j, w in enumerate(speeds):
                if w <= 0:
                    raise ModelError(f"{name}.no_load_speeds[{j}]", w, "must be > 0 [rad/s]")
        set_(self, "no_load_speeds", speeds)

    def _set_capsules(self, capsules: Sequence[Capsule]) -> None:
        if not isinstance(capsules, Sequence) or isinstance(capsules, (str, bytes)):
            raise ModelError(f"{self.name}.capsules", capsules, "must be a list of Capsule")
        frames = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
        for i, cap in enumerate(capsules):
            if not isinstance(cap, Capsule):
                raise ModelError(f"{self.name}.capsules[{i}]", cap, "must be a Capsule")
            if not self.model.existFrame(cap.frame):
                raise ModelError(f"{self.name}.capsules[{i}].link", cap.frame,
                                 f"must be a link of the URDF, one of {frames}")
        object.__setattr__(self, "capsules", tuple(capsules))
        # each capsule's ends in the frame of the joint that carries it (0: the base)
        joints, ends = [], []
        for cap in capsules:
            frame = self.model.frames[self.model.getFrameId(cap.frame)]
            joints.append(frame.parentJoint)
            ends.append([frame.placement.act(np.asarray(p, dtype=float))
                         for p in (cap.a, cap.b)])
        object.__setattr__(self, "_capsule_joints", _readonly_int(joints))
        object.__setattr__(self, "_capsule_ends",
                           _readonly(np.array(ends, dtype=float).reshape(-1, 2, 3)))

    # ----------------------------------------------------------------- limits
    @property
    def torque_lower(self) -> np.ndarray:
        """Lower torque limits [N m], shape (n,)."""
        return _readonly([b[0] for b in self.torque_limits])

    @property
    def torque_upper(self) -> np.ndarray:
        """Upper torque limits [N m], shape (n,)."""
        return _readonly([b[1] for b in self.torque_limits])

    @property
    def kinematic_chain(self) -> tuple[kin.Chain, kin.FramePoint]:
        """The chain (world frame) and its TCP, for :mod:`~coordspace.robots.urdf_kinematics`."""
        return self._chain, self._tcp_point

    @property
    def capsule_radii(self) -> np.ndarray:
        """Radius of each capsule [m], shape (C,)."""
        return _readonly([c.radius for c in self.capsules])

    @property
    def capsule_labels(self) -> tuple[str, ...]:
        """How messages name each capsule (``capsule 4 (upper_arm_link)``, …)."""
        return tuple(f"capsule {k + 1} ({c.frame})" for k, c in enumerate(self.capsules))

    # ----------------------------------------------------------------- helpers
    def _configs(self, x: np.ndarray, field: str = "q") -> tuple[np.ndarray, bool]:
        x = np.asarray(x, dtype=float)
        single = x.ndim == 1
        x2 = x[None, :] if single else x
        if x2.ndim != 2 or x2.shape[1] != self.n_joints:
            raise ModelError(f"{self.name}.{field}", x.shape,
                             f"must have shape (N, {self.n_joints}) or ({self.n_joints},)")
        return x2, single

    def _frame_id(self, frame: str | None) -> int:
        if frame is None:
            return self._tcp_id
        if not isinstance(frame, str) or not self.model.existFrame(frame):
            raise ModelError(f"{self.name}.frame", frame, "must be a frame of the URDF")
        return self.model.getFrameId(frame)

    # ----------------------------------------------------------------- kinematics
    def frame_pose(self, q: np.ndarray, frame: str | None = None) -> TcpPose:
        """World pose of a frame of the model (default the TCP).

        Args:
            q: Joint angles [rad], shape (N, n) or (n,).
            frame: A frame name of the URDF; default :attr:`tcp_frame`.

        Returns:
            Positions [m] (N, 3) and rotations (N, 3, 3), or (3,) and (3, 3).
        """
        q2, single = self._configs(q)
        fid = self._frame_id(frame)
        point = self._tcp_point if fid == self._tcp_id else frame_point(self.model, fid)
        pos, rot = kin.frame_pose(self._chain, point, q2)
        return TcpPose(pos[0], rot[0]) if single else TcpPose(pos, rot)

    def tcp_pose(self, q: np.ndarray) -> TcpPose:
        """World pose of the TCP: positions [m] (N, 3) and rotations (N, 3, 3)."""
        return self.frame_pose(q)

    def tcp_jacobian(self, q: np.ndarray) -> np.ndarray:
        """TCP Jacobian [linear (m/rad); angular (1)], world-aligned at the TCP, (N, 6, n).

        Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian in world axes: ẋ = J q̇ with
        ẋ = (ṗ, ω) of the TCP in world coordinates (computed by
        :mod:`~coordspace.robots.urdf_kinematics`, checked against pinocchio).
        """
        q2, single = self._configs(q)
        out = kin.frame_jacobian(self._chain, self._tcp_point, q2)
        return out[0] if single else out

    def tcp_pose_jacobian(self, q: np.ndarray) -> tuple[TcpPose, np.ndarray]:
        """:meth:`tcp_pose` and :meth:`tcp_jacobian` together, from one pass over the chain."""
        q2, single = self._configs(q)
        pos, rot, jac = kin.frame_pose_jacobian(self._chain, self._tcp_point, q2)
        if single:
            return TcpPose(pos[0], rot[0]), jac[0]
        return TcpPose(pos, rot), jac

    def tcp_jdot_qdot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The acceleration bias J̇(q, q̇) q̇ of the TCP, world-aligned, shape (N, 6).

        Linear part: the classical acceleration p̈ at q̈ = 0 [m/s²]; angular part ω̇ at
        q̈ = 0 [rad/s²] (pinocchio's ``getFrameClassicalAcceleration``,
        ``LOCAL_WORLD_ALIGNED``, in world axes), so that (p̈, ω̇) = J q̈ + J̇ q̇.
        """
        q2, single = self._configs(q)
        dq2, _ = self._configs(dq, "dq")
        if len(dq2) != len(q2):
            raise ModelError(f"{self.name}.dq", np.shape(dq), "must match the shape of q")
        out = kin.frame_jdot_qdot(self._chain, self._tcp_point, q2, dq2)
        return out[0] if single else out

    def capsule_points(self, q: np.ndarray) -> np.ndarray:
        """World end points of every capsule's segment [m], shape (N, C, 2, 3) or (C, 2, 3)."""
        q2, single = self._configs(q)
        out = kin.capsule_points(self._chain, self._capsule_joints, self._capsule_ends, q2)
        return out[0] if single else out

    # ----------------------------------------------------------------- dynamics
    def _pairs(self, *arrays: tuple[np.ndarray, str]) -> tuple[list[np.ndarray], bool]:
        out, single, count = [], False, None
        for x, field in arrays:
            x2, single_x = self._configs(x, field)
            if count is not None and len(x2) != count:
                raise ModelError(f"{self.name}.{field}", np.shape(x), "must match the shape of q")
            count, single = len(x2), single or single_x
            out.append(x2)
        return out, single

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space mass matrix M(q) [kg m²] (pinocchio CRBA), (N, n, n) or (n, n)."""
        q2, single = self._configs(q)
        out = np.empty((len(q2), self.n_joints, self.n_joints))
        for i, qi in enumerate(q2):
            upper = np.triu(pin.crba(self.model, self._data, qi))
            out[i] = upper + np.triu(upper, 1).T
        return out[0] if single else out

    def friction(self, dq: np.ndarray) -> np.ndarray:
        """Friction torques b q̇ + c sign(q̇) [N m], shape of ``dq``."""
        return friction_torque(self.viscous_friction, self.coulomb_friction, dq)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Joint torques τ = M q̈ + C q̇ + g + friction (pinocchio RNEA) [N m].

        Args:
            q: Joint angles [rad], shape (N, n) or (n,).
            dq: Joint velocities [rad/s], same shape.
            ddq: Joint accelerations [rad/s²], same shape.

        Returns:
            Torques [N m], same shape.
        """
        (q2, dq2, ddq2), single = self._pairs((q, "q"), (dq, "dq"), (ddq, "ddq"))
        out = np.empty_like(q2)
        for i in range(len(q2)):
            out[i] = pin.rnea(self.model, self._data, q2[i], dq2[i], ddq2[i])
        out += self.friction(dq2)
        return out[0] if single else out

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Joint accelerations q̈ [rad/s²] from torques (pinocchio ABA, friction removed first)."""
        (q2, dq2, tau2), single = self._pairs((q, "q"), (dq, "dq"), (tau, "tau"))
        rhs = tau2 - self.friction(dq2)
        out = np.empty_like(q2)
        for i in range(len(q2)):
            out[i] = pin.aba(self.model, self._data, q2[i], dq2[i], rhs[i])
        return out[0] if single else out

    def coriolis(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Coriolis and centrifugal torques C(q, q̇) q̇ [N m], shape of ``q``."""
        (q2, dq2), single = self._pairs((q, "q"), (dq, "dq"))
        zero = np.zeros(self.n_joints)
        out = np.empty_like(q2)
        for i in range(len(q2)):
            out[i] = pin.rnea(self._model0, self._data0, q2[i], dq2[i], zero)
        return out[0] if single else out

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q) [N m], shape of ``q``."""
        q2, single = self._configs(q)
        out = np.empty_like(q2)
        for i, qi in enumerate(q2):
            out[i] = pin.computeGeneralizedGravity(self.model, self._data, qi)
        return out[0] if single else out

    def coefficients(self, q: np.ndarray, dq_ds: np.ndarray, ddq_ds: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""The torques of a path motion per unit path acceleration, speed² and at rest.

        Along a path q(s), :math:`\tau = a\,\ddot s + b\,\dot s^2 + c` (without friction), as
        :func:`coordspace.robots.dynamics.coefficients`:
        a = M(q) q', b = M(q) q'' + C(q, q') q', c = g(q): pinocchio's RNEA, compiled for all
        points at once (:func:`~coordspace.robots.urdf_rnea.path_coefficients`).

        Args:
            q: Joint angles [rad], shape (N, n) or (n,).
            dq_ds: q' [rad], same shape.
            ddq_ds: q'' [rad], same shape.

        Returns:
            a, b, c [N m s², N m s², N m], each of the shape of ``q``.
        """
        (q2, d1, d2), single = self._pairs((q, "q"), (dq_ds, "dq_ds"), (ddq_ds, "ddq_ds"))
        a, b, c = path_coefficients(self._rnea_chain, q2, d1, d2)
        if single:
            return a[0], b[0], c[0]
        return a, b, c


def _rebuild(urdf: str, arguments: dict) -> UrdfArm:
    """Unpickle a :class:`UrdfArm` (see ``UrdfArm.__reduce__``)."""
    return UrdfArm(urdf, **arguments)
