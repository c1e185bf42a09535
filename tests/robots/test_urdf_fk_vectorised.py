"""The compiled kinematics of UrdfArm (coordspace.robots.urdf_kinematics) against pinocchio
called directly, one configuration at a time, and against finite differences."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from coordspace.robots.capsules import Capsule
from coordspace.robots.models import load_model
from coordspace.robots.urdf import UrdfArm

BASE = {"xyz": [0.3, -0.2, 0.75], "rpy": [0.2, -0.4, 1.1]}
TOL = 1e-12

# a chain pinocchio models with unaligned and negative axes, and fixed joints between them
_GENERIC = """<?xml version="1.0"?>
<robot name="generic">
  <link name="base"/>
  <joint name="fixed0" type="fixed"><parent link="base"/><child link="plate"/>
    <origin xyz="0.1 0.05 0.2" rpy="0.3 0.1 -0.2"/></joint>
  <link name="plate"/>
  <joint name="j1" type="revolute"><parent link="plate"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0.05" rpy="0.5 -0.3 0.2"/><axis xyz="0.6 0 0.8"/>
    <limit effort="10" velocity="2"/></joint>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <joint name="fixed2" type="fixed"><parent link="l2"/><child link="l2b"/>
    <origin xyz="0.05 0.1 0" rpy="0 0.4 0"/></joint>
  <link name="l2b"/>
  <joint name="j3" type="revolute"><parent link="l2b"/><child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.7"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <link name="l3"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tool0"/>
    <origin xyz="0.1 -0.02 0.03" rpy="0.1 0.2 0.3"/></joint>
  <link name="tool0"/>
</robot>
"""


def _generic(tmp_path_factory) -> UrdfArm:
    path = tmp_path_factory.mktemp("urdf") / "generic.urdf"
    path.write_text(_GENERIC)
    caps = [Capsule("plate", (0, 0, 0), (0, 0, 0.1), 0.05),
            Capsule("l2b", (0, 0, 0), (0.3, 0, 0), 0.04),
            Capsule("tool0", (0, 0, 0), (0, 0, 0.05), 0.02)]
    return UrdfArm(path, base=BASE, capsules=caps)


@pytest.fixture(scope="module", params=["ur5e", "scara", "generic"])
def arm(request, tmp_path_factory):
    if request.param == "generic":
        return _generic(tmp_path_factory)
    return load_model(request.param, base=BASE, gravity=9.81)


def _world(arm: UrdfArm) -> pin.SE3:
    return pin.SE3(np.asarray(arm.base[:3, :3]), np.asarray(arm.base[:3, 3]))


def _configs(arm: UrdfArm, count: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, (count, arm.n_joints))


def _close(actual, expected, scale=1.0):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


def test_frame_poses_match_pinocchio(arm):
    """Every frame of the model (links, joints, TCP), in the world, at random q."""
    model, data, world = arm.model, arm.model.createData(), _world(arm)
    q = _configs(arm, 40, 1)
    names = [f.name for f in model.frames]
    poses = {name: arm.frame_pose(q, name) for name in names}
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        for fid, name in enumerate(names):
            ref = world * data.oMf[fid]
            _close(poses[name].position[i], ref.translation)
            _close(poses[name].rotation[i], ref.rotation)


def test_capsule_points_match_pinocchio(arm):
    model, data, world = arm.model, arm.model.createData(), _world(arm)
    q = _configs(arm, 40, 2)
    points = arm.capsule_points(q)
    assert points.shape == (40, len(arm.capsules), 2, 3)
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        for c, cap in enumerate(arm.capsules):
            placement = world * data.oMf[model.getFrameId(cap.frame)]
            for e, end in enumerate((cap.a, cap.b)):
                _close(points[i, c, e], placement.act(np.asarray(end, dtype=float)))


def test_tcp_jacobian_matches_pinocchio(arm):
    model, data = arm.model, arm.model.createData()
    rot = np.asarray(arm.base[:3, :3])
    q = _configs(arm, 40, 3)
    jac = arm.tcp_jacobian(q)
    pose, jac2 = arm.tcp_pose_jacobian(q)
    np.testing.assert_array_equal(jac, jac2)
    np.testing.assert_array_equal(pose.position, arm.tcp_pose(q).position)
    for i, qi in enumerate(q):
        ref = pin.computeFrameJacobian(model, data, qi, arm._tcp_id, pin.LOCAL_WORLD_ALIGNED)
        _close(jac[i], np.vstack((rot @ ref[:3], rot @ ref[3:])))


def test_tcp_jacobian_against_finite_differences(arm):
    """Central differences of the TCP position, and of the rotation (ω = Ṙ Rᵀ)."""
    q = _configs(arm, 10, 4)
    jac = arm.tcp_jacobian(q)
    h = 1e-6
    for j in range(arm.n_joints):
        step = np.zeros(arm.n_joints)
        step[j] = h
        plus, minus = arm.tcp_pose(q + step), arm.tcp_pose(q - step)
        dp = (plus.position - minus.position) / (2 * h)
        np.testing.assert_allclose(jac[:, :3, j], dp, atol=1e-8)
        rdot = (plus.rotation - minus.rotation) / (2 * h)
        omega = rdot @ np.swapaxes(arm.tcp_pose(q).rotation, 1, 2)
        w = np.stack((omega[:, 2, 1], omega[:, 0, 2], omega[:, 1, 0]), axis=1)
        np.testing.assert_allclose(jac[:, 3:, j], w, atol=1e-8)


def test_jdot_qdot_matches_pinocchio(arm):
    """The classical TCP acceleration at q̈ = 0 (pinocchio, gravity-free model)."""
    model = arm.model.copy()
    model.gravity = pin.Motion.Zero()
    data = model.createData()
    rot = np.asarray(arm.base[:3, :3])
    rng = np.random.default_rng(5)
    q = _configs(arm, 40, 6)
    dq = rng.uniform(-3.0, 3.0, q.shape)
    bias = arm.tcp_jdot_qdot(q, dq)
    zero = np.zeros(arm.n_joints)
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i], dq[i], zero)
        acc = pin.getFrameClassicalAcceleration(model, data, arm._tcp_id,
                                                pin.LOCAL_WORLD_ALIGNED).vector
        ref = np.concatenate((rot @ acc[:3], rot @ acc[3:]))
        _close(bias[i], ref, scale=max(1.0, float(np.abs(ref).max())))


def test_jdot_qdot_against_finite_differences_of_the_jacobian(arm):
    """J̇q̇ = d/dt (J(q + t q̇)) q̇ at t = 0."""
    rng = np.random.default_rng(7)
    q = _configs(arm, 10, 8)
    dq = rng.uniform(-2.0, 2.0, q.shape)
    h = 1e-6
    djac = (arm.tcp_jacobian(q + h * dq) - arm.tcp_jacobian(q - h * dq)) / (2 * h)
    np.testing.assert_allclose(arm.tcp_jdot_qdot(q, dq), (djac @ dq[:, :, None])[:, :, 0],
                               atol=1e-7)


def test_single_configurations_and_rows_agree(arm):
    q = _configs(arm, 5, 9)
    for i in range(5):
        np.testing.assert_allclose(arm.tcp_jacobian(q[i]), arm.tcp_jacobian(q)[i], atol=1e-15)
        np.testing.assert_allclose(arm.capsule_points(q[i]), arm.capsule_points(q)[i],
                                   atol=1e-15)
        assert arm.tcp_pose_jacobian(q[i])[1].shape == (6, arm.n_joints)


def test_the_generic_chain_has_unaligned_axes(tmp_path_factory):
    """The fixture exercises axes that are not +x, +y, +z (pinocchio's unaligned joints)."""
    arm = _generic(tmp_path_factory)
    kinds = {arm.model.joints[j].shortname() for j in range(1, arm.model.njoints)}
    assert any("Unaligned" in k for k in kinds)
    assert arm.n_joints == 3


def test_inverse_dynamics_terms_match_pinocchio(arm):
    """The compiled RNEA (torques, gravity, Coriolis, path coefficients) against pinocchio's."""
    model, data = arm.model, arm.model.createData()
    model0 = model.copy()
    model0.gravity = pin.Motion.Zero()
    data0 = model0.createData()
    rng = np.random.default_rng(10)
    q = _configs(arm, 30, 11)
    dq, ddq = rng.uniform(-3.0, 3.0, q.shape), rng.uniform(-5.0, 5.0, q.shape)
    tau = arm.inverse_dynamics(q, dq, ddq) - arm.friction(dq)
    grav, cor = arm.gravity_torque(q), arm.coriolis(q, dq)
    a, b, c = arm.coefficients(q, dq, ddq)
    zero = np.zeros(arm.n_joints)
    for i in range(len(q)):
        ref = pin.rnea(model, data, q[i], dq[i], ddq[i])
        scale = max(1.0, float(np.abs(ref).max()))
        _close(tau[i], ref, scale)
        _close(grav[i], pin.computeGeneralizedGravity(model, data, q[i]), scale)
        _close(cor[i], pin.rnea(model0, data0, q[i], dq[i], zero), scale)
        _close(a[i], pin.rnea(model0, data0, q[i], zero, dq[i]), scale)
        _close(b[i], pin.rnea(model0, data0, q[i], dq[i], ddq[i]), scale)
        _close(c[i], grav[i], scale)
