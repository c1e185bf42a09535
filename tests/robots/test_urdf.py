"""UrdfArm (pinocchio) against independent references: UR's DH parameters, finite differences,
pinocchio called directly, the planar closed form, and the definition of the path torques."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from coordspace.exceptions import ModelError
from coordspace.robots import Link, PlanarArm
from coordspace.robots.capsules import Capsule
from coordspace.robots.dynamics import coefficients as planar_coefficients
from coordspace.robots.models import load_model, model_path
from coordspace.robots.urdf import UrdfArm, rpy_matrix

# Universal Robots, "DH parameters for calculations of kinematics and dynamics", UR5e
DH_D = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
DH_A = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
BASE = {"xyz": [0.3, -0.2, 0.75], "rpy": [0.2, -0.4, 1.1]}


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out


def dh_frames(q):
    """DH frames 0..6 of the UR5e at one configuration: T_{i-1,i} = Rz Tz Tx Rx."""
    frames = [np.eye(4)]
    for qi, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA, strict=True):
        frames.append(frames[-1] @ rot_z(qi) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha))
    return frames


def base_matrix(base):
    out = np.eye(4)
    out[:3, :3] = rpy_matrix(base["rpy"])
    out[:3, 3] = base["xyz"]
    return out


def configs(rng, count, n=6):
    return rng.uniform(-math.pi, math.pi, (count, n))


@pytest.fixture(scope="module")
def ur5e():
    return load_model("ur5e", gravity=9.81, base=BASE)


@pytest.fixture(scope="module")
def ur5e_origin():
    return load_model("ur5e")


# ------------------------------------------------------------------ kinematics
def test_rpy_is_urdf_convention():
    r, p, y = 0.3, -0.7, 1.9
    expected = rot_z(y)[:3, :3] @ np.array(
        [[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]]
    ) @ rot_x(r)[:3, :3]
    np.testing.assert_allclose(rpy_matrix([r, p, y]), expected, atol=1e-15)


def test_ur5e_fk_equals_published_dh(ur5e_origin):
    q = configs(np.random.default_rng(1), 50)
    pose = ur5e_origin.tcp_pose(q)
    for i, qi in enumerate(q):
        tool = dh_frames(qi)[-1]
        np.testing.assert_allclose(pose.position[i], tool[:3, 3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(pose.rotation[i], tool[:3, :3], rtol=0, atol=1e-12)


def test_ur5e_fk_in_the_world_frame(ur5e):
    q = configs(np.random.default_rng(2), 20)
    pose = ur5e.tcp_pose(q)
    world = base_matrix(BASE)
    for i, qi in enumerate(q):
        tool = world @ dh_frames(qi)[-1]
        np.testing.assert_allclose(pose.position[i], tool[:3, 3], atol=1e-12)
        np.testing.assert_allclose(pose.rotation[i], tool[:3, :3], atol=1e-12)


def test_single_configuration_drops_the_leading_axis(ur5e):
    q = configs(np.random.default_rng(3), 1)
    assert ur5e.tcp_pose(q[0]).position.shape == (3,)
    assert ur5e.tcp_pose(q[0]).rotation.shape == (3, 3)
    assert ur5e.tcp_jacobian(q[0]).shape == (6, 6)
    assert ur5e.tcp_jdot_qdot(q[0], q[0]).shape == (6,)
    assert ur5e.capsule_points(q[0]).shape == (len(ur5e.capsules), 2, 3)
    np.testing.assert_array_equal(ur5e.tcp_jacobian(q[0]), ur5e.tcp_jacobian(q)[0])


def test_six_configurations_are_six_rows_not_one_jacobian(ur5e):
    """(6, 6) input is six configurations: each row equals the single-configuration call."""
    rng = np.random.default_rng(30)
    q, dq = configs(rng, 6), rng.uniform(-2, 2, (6, 6))
    bias, jac = ur5e.tcp_jdot_qdot(q, dq), ur5e.tcp_jacobian(q)
    for i in range(6):
        np.testing.assert_allclose(bias[i], ur5e.tcp_jdot_qdot(q[i], dq[i]), atol=1e-13)
        np.testing.assert_allclose(jac[i], ur5e.tcp_jacobian(q[i]), atol=1e-13)


def test_frame_pose_of_a_link_follows_the_dh_frames(ur5e):
    """upper_arm_link's frame is DH frame 1 turned by θ2 about its z axis."""
    q = configs(np.random.default_rng(31), 10)
    pose = ur5e.frame_pose(q, "upper_arm_link")
    world = base_matrix(BASE)
    for i, qi in enumerate(q):
        frame = world @ dh_frames(qi)[1] @ rot_z(qi[1])
        np.testing.assert_allclose(pose.position[i], frame[:3, 3], atol=1e-12)
        np.testing.assert_allclose(pose.rotation[i], frame[:3, :3], atol=1e-12)
    with pytest.raises(ModelError, match=r"ur5e\.frame: must be a frame of the URDF"):
        ur5e.frame_pose(q, "hand")


def test_an_arm_pickles_as_its_arguments(ur5e):
    import pickle

    copy = pickle.loads(pickle.dumps(ur5e))
    assert copy.name == ur5e.name and copy.capsules == ur5e.capsules
    np.testing.assert_array_equal(copy.base, ur5e.base)
    q = configs(np.random.default_rng(32), 3)
    np.testing.assert_array_equal(copy.inverse_dynamics(q, q, q), ur5e.inverse_dynamics(q, q, q))


def _angular_difference(r_plus, r_minus, h):
    """ω from the rotation's central difference: skew part of (R+ − R−)/(2h) Rᵀ."""
    r_mid = (r_plus + r_minus) / 2
    w = (r_plus - r_minus) / (2 * h) @ r_mid.T
    return np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / 2


def test_jacobian_against_finite_differences(ur5e):
    rng = np.random.default_rng(4)
    h = 1e-6
    for qi in configs(rng, 10):
        jac = ur5e.tcp_jacobian(qi)
        for k in range(6):
            step = np.zeros(6)
            step[k] = h
            plus, minus = ur5e.tcp_pose(qi + step), ur5e.tcp_pose(qi - step)
            linear = (plus.position - minus.position) / (2 * h)
            angular = _angular_difference(plus.rotation, minus.rotation, h)
            np.testing.assert_allclose(jac[:3, k], linear, atol=1e-8)
            np.testing.assert_allclose(jac[3:, k], angular, atol=1e-8)


def test_jdot_qdot_against_finite_differences(ur5e):
    rng = np.random.default_rng(5)
    h = 1e-6
    q, dq = configs(rng, 10), rng.uniform(-2, 2, (10, 6))
    bias = ur5e.tcp_jdot_qdot(q, dq)
    for i in range(10):
        jp = ur5e.tcp_jacobian(q[i] + h * dq[i])
        jm = ur5e.tcp_jacobian(q[i] - h * dq[i])
        np.testing.assert_allclose(bias[i], (jp - jm) @ dq[i] / (2 * h), atol=1e-7)


def test_jdot_qdot_is_the_classical_tcp_acceleration(ur5e):
    """p̈ of the TCP along q(t) = q0 + t q̇ (q̈ = 0), by differences of positions."""
    rng = np.random.default_rng(6)
    q0, dq = configs(rng, 1)[0], rng.uniform(-2, 2, 6)
    h = 1e-4
    p = ur5e.tcp_pose(np.array([q0 - h * dq, q0, q0 + h * dq])).position
    np.testing.assert_allclose(ur5e.tcp_jdot_qdot(q0, dq)[:3], (p[0] - 2 * p[1] + p[2]) / h**2,
                               atol=1e-5)


# ------------------------------------------------------------------ dynamics
def _direct_model(base, gravity):
    """pinocchio called directly on the bundled URDF, gravity rotated into the base frame."""
    model = pin.buildModelFromUrdf(str(model_path("ur5e")))
    model.gravity.linear = rpy_matrix(base["rpy"]).T @ np.array([0.0, 0.0, -gravity])
    return model, model.createData()


def test_inverse_dynamics_and_coefficients_match_pinocchio_directly(ur5e):
    rng = np.random.default_rng(7)
    model, data = _direct_model(BASE, 9.81)
    q, d1, d2 = configs(rng, 10), rng.uniform(-2, 2, (10, 6)), rng.uniform(-5, 5, (10, 6))
    a, b, c = ur5e.coefficients(q, d1, d2)
    tau = ur5e.inverse_dynamics(q, d1, d2)
    zero = np.zeros(6)
    for i in range(10):
        g = pin.rnea(model, data, q[i], zero, zero).copy()
        np.testing.assert_allclose(c[i], g, atol=1e-12)
        np.testing.assert_allclose(a[i], pin.rnea(model, data, q[i], zero, d1[i]) - g,
                                   atol=1e-11)
        np.testing.assert_allclose(b[i], pin.rnea(model, data, q[i], d1[i], d2[i]) - g,
                                   atol=1e-10)
        np.testing.assert_allclose(tau[i], pin.rnea(model, data, q[i], d1[i], d2[i]),
                                   atol=1e-11)
    np.testing.assert_allclose(a[0], ur5e.mass_matrix(q[0]) @ d1[0], atol=1e-12)


def test_gravity_torque_is_the_gradient_of_potential_energy(ur5e):
    """c = ∂V/∂q with V = m_total g z_com in the WORLD frame (gravity along world −z)."""
    model = pin.buildModelFromUrdf(str(model_path("ur5e")))
    data = model.createData()
    world = base_matrix(BASE)
    mass = sum(inertia.mass for inertia in model.inertias)

    def energy(q):
        com = world[:3, :3] @ pin.centerOfMass(model, data, q) + world[:3, 3]
        return mass * 9.81 * com[2]

    h = 1e-6
    for q in configs(np.random.default_rng(8), 5):
        grad = [(energy(q + h * e) - energy(q - h * e)) / (2 * h) for e in np.eye(6)]
        np.testing.assert_allclose(ur5e.gravity_torque(q), grad, atol=1e-7)


def test_path_torques_are_a_sdd_plus_b_sd2_plus_c(ur5e):
    """τ(t) of a motion along q(s) = q0 + s v + s² w equals a s̈ + b ṡ² + c."""
    rng = np.random.default_rng(9)
    q0, v, w = configs(rng, 1)[0], rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    s = np.linspace(0, 1, 7)
    sd, sdd = rng.uniform(0.1, 2, 7), rng.uniform(-3, 3, 7)
    q = q0 + s[:, None] * v + s[:, None] ** 2 * w
    dq_ds = v + 2 * s[:, None] * w
    ddq_ds = np.broadcast_to(2 * w, q.shape)
    tau = ur5e.inverse_dynamics(q, dq_ds * sd[:, None],
                                ddq_ds * sd[:, None] ** 2 + dq_ds * sdd[:, None])
    a, b, c = ur5e.coefficients(q, dq_ds, ddq_ds)
    np.testing.assert_allclose(tau, a * sdd[:, None] + b * sd[:, None] ** 2 + c, atol=1e-10)


def test_forward_dynamics_inverts_inverse_dynamics():
    arm = load_model("ur5e", gravity=9.81, base=BASE, viscous_friction=0.3,
                     coulomb_friction=[0.5, 0.5, 0.5, 0.1, 0.1, 0.1])
    rng = np.random.default_rng(10)
    q, dq, ddq = configs(rng, 10), rng.uniform(-2, 2, (10, 6)), rng.uniform(-5, 5, (10, 6))
    tau = arm.inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(arm.forward_dynamics(q, dq, tau), ddq, atol=1e-9)
    rest = arm.inverse_dynamics(q, dq, np.zeros_like(q)) - arm.friction(dq)
    np.testing.assert_allclose(rest, arm.coriolis(q, dq) + arm.gravity_torque(q), atol=1e-10)


def test_mass_matrix_is_symmetric_positive_definite_and_equals_rnea_columns(ur5e):
    q = configs(np.random.default_rng(11), 3)
    mass = ur5e.mass_matrix(q)
    zero = np.zeros(6)
    for i in range(3):
        np.testing.assert_allclose(mass[i], mass[i].T, atol=0)
        assert np.linalg.eigvalsh(mass[i]).min() > 0
        cols = np.array([ur5e.coefficients(q[i], zero, e)[1] for e in np.eye(6)]).T
        np.testing.assert_allclose(mass[i], cols, atol=1e-12)


# ------------------------------------------------------------------ SCARA = planar arm
@pytest.fixture(scope="module")
def scara_pair():
    planar = PlanarArm(
        links=(Link(0.5, 4.0, com=0.22, inertia=0.09, radius=0.03),
               Link(0.4, 2.0, com=0.2, radius=0.025)),
        torque_limits=(25.0, 7.0), joint_velocity_limits=(6.0, 8.0))
    return planar, load_model("scara")


def test_scara_urdf_reproduces_the_planar_kinematics(scara_pair):
    planar, urdf = scara_pair
    rng = np.random.default_rng(12)
    q, dq = configs(rng, 50, 2), rng.uniform(-5, 5, (50, 2))
    pose = urdf.tcp_pose(q)
    np.testing.assert_allclose(pose.position[:, :2], planar.end_effector(q), atol=1e-12)
    np.testing.assert_allclose(pose.position[:, 2], 0.0, atol=1e-15)
    jac = urdf.tcp_jacobian(q)
    np.testing.assert_allclose(jac[:, :2], planar.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(jac[:, 5], 1.0, atol=1e-15)  # ω_z = q̇1 + q̇2
    np.testing.assert_allclose(urdf.tcp_jdot_qdot(q, dq)[:, :2],
                               planar.jacobian_dot_qdot(q, dq), atol=1e-9)


def test_scara_urdf_reproduces_the_planar_dynamics(scara_pair):
    planar, urdf = scara_pair
    rng = np.random.default_rng(13)
    q, dq, ddq = configs(rng, 50, 2), rng.uniform(-5, 5, (50, 2)), rng.uniform(-20, 20, (50, 2))
    np.testing.assert_allclose(urdf.mass_matrix(q), planar.mass_matrix(q), atol=1e-9)
    np.testing.assert_allclose(urdf.coriolis(q, dq), planar.coriolis(q, dq), atol=1e-9)
    np.testing.assert_allclose(urdf.inverse_dynamics(q, dq, ddq),
                               planar.inverse_dynamics(q, dq, ddq), atol=1e-9)
    for mine, theirs in zip(urdf.coefficients(q, dq, ddq),
                            planar_coefficients(planar, q, dq, ddq, 0.0), strict=True):
        np.testing.assert_allclose(mine, theirs, atol=1e-9)


def test_scara_limits_and_capsules_match_the_demo(scara_pair):
    planar, urdf = scara_pair
    np.testing.assert_array_equal(urdf.torque_upper, planar.torque_upper)
    assert urdf.joint_velocity_limits == planar.joint_velocity_limits
    assert urdf.joint_limits == ((-2.6, 2.6), (-2.7, 2.7))
    q = configs(np.random.default_rng(14), 10, 2)
    points = urdf.capsule_points(q)
    joints = planar.forward_kinematics(q)
    np.testing.assert_allclose(points[:, :, 0, :2], joints[:, :2], atol=1e-12)
    np.testing.assert_allclose(points[:, :, 1, :2], joints[:, 1:], atol=1e-12)
    np.testing.assert_allclose(urdf.capsule_radii, planar.radii)


# ------------------------------------------------------------------ capsules
def test_a_capsule_on_the_last_link_moves_with_the_tcp(ur5e):
    arm = UrdfArm(model_path("ur5e"), base=BASE, capsules=[
        Capsule("wrist_3_link", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0996), 0.04),
        Capsule("tool0", (0.0, 0.0, 0.05), (0.1, 0.0, 0.05), 0.01)])
    q = configs(np.random.default_rng(15), 20)
    pose, points = arm.tcp_pose(q), arm.capsule_points(q)
    z_axis, x_axis = pose.rotation[:, :, 2], pose.rotation[:, :, 0]
    np.testing.assert_allclose(points[:, 0, 1], pose.position, atol=1e-12)
    np.testing.assert_allclose(points[:, 0, 0], pose.position - 0.0996 * z_axis, atol=1e-12)
    np.testing.assert_allclose(points[:, 1, 0], pose.position + 0.05 * z_axis, atol=1e-12)
    np.testing.assert_allclose(points[:, 1, 1], points[:, 1, 0] + 0.1 * x_axis, atol=1e-12)


def test_bundled_ur5e_capsules_follow_the_dh_frames(ur5e):
    """The upper-arm capsule ends at DH frame 2 (the elbow) offset 0.138 m along its z."""
    q = configs(np.random.default_rng(16), 10)
    index = next(i for i, c in enumerate(ur5e.capsules)
                 if c.frame == "upper_arm_link" and c.b[0] < 0)
    points = ur5e.capsule_points(q)[:, index]
    world = base_matrix(BASE)
    for i, qi in enumerate(q):
        elbow = world @ dh_frames(qi)[2]
        np.testing.assert_allclose(points[i, 1], elbow[:3, 3] + 0.138 * elbow[:3, 2],
                                   atol=1e-12)


# ------------------------------------------------------------------ inputs and errors
URDF_TWO = """<?xml version="1.0"?>
<robot name="{robot}">
  <link name="base"/>
  <joint name="j1" type="{type1}">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="{effort}" velocity="2"/>
  </joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="{type2}">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>
"""


def write_urdf(tmp_path, robot="two", type1="revolute", type2="revolute", effort="5"):
    path = tmp_path / f"{robot}.urdf"
    path.write_text(URDF_TWO.format(robot=robot, type1=type1, type2=type2, effort=effort))
    return path


def test_a_generic_urdf_defaults(tmp_path):
    arm = UrdfArm(write_urdf(tmp_path, type2="continuous"))
    assert arm.name == "two" and arm.n_joints == 2 and arm.model.nq == 2
    assert arm.joint_names == ("j1", "j2")
    assert arm.tcp_frame == "l2"  # no tool0: the last link
    assert arm.joint_limits == ((-1.0, 1.0), (-math.inf, math.inf))
    assert arm.torque_limits == ((-5.0, 5.0), (-5.0, 5.0))
    assert arm.joint_velocity_limits == ((-2.0, 2.0), (-2.0, 2.0))
    assert arm.joint_acceleration_limits is None and arm.no_load_speeds is None
    assert arm.viscous_friction == (0.0, 0.0) and arm.coulomb_friction == (0.0, 0.0)
    assert arm.capsules == ()
    # the continuous joint is one angle: a full turn gives the same pose
    q = np.array([0.3, 0.4])
    np.testing.assert_allclose(arm.tcp_pose(q + np.array([0.0, 2 * math.pi])).position,
                               arm.tcp_pose(q).position, atol=1e-12)


def test_overrides_replace_the_urdf_limits(ur5e_origin):
    arm = load_model("ur5e", torque_limits=[100] * 6, joint_velocity_limits=[3.14] * 3 + [6.28] * 3,
                     joint_limits=[[-3, 3]] * 6, joint_acceleration_limits=[10] * 6,
                     no_load_speeds=[8] * 6)
    np.testing.assert_array_equal(arm.torque_lower, [-100] * 6)
    assert arm.joint_velocity_limits[3] == (-6.28, 6.28)
    assert arm.joint_limits[0] == (-3.0, 3.0)
    assert arm.joint_acceleration_limits[0] == (-10.0, 10.0)
    assert arm.no_load_speeds == (8.0,) * 6


def test_the_arm_is_read_only(ur5e_origin):
    with pytest.raises(AttributeError, match="read-only"):
        ur5e_origin.gravity = 1.0
    with pytest.raises(ValueError):
        ur5e_origin.torque_lower[0] = 0.0


def test_a_missing_urdf_file(tmp_path):
    missing = tmp_path / "nowhere.urdf"
    with pytest.raises(ModelError, match="urdf: must be an existing URDF file") as info:
        UrdfArm(missing)
    assert info.value.value == str(missing)


def test_a_malformed_urdf(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(ModelError, match="well-formed URDF"):
        UrdfArm(path)


def test_a_prismatic_joint_is_refused(tmp_path):
    with pytest.raises(ModelError, match=r"two\.joints\.j2: is a prismatic joint") as info:
        UrdfArm(write_urdf(tmp_path, type2="prismatic"))
    assert "only revolute (or continuous)" in str(info.value)
    assert info.value.value == "prismatic"


def test_a_floating_joint_is_refused(tmp_path):
    with pytest.raises(ModelError, match=r"two\.joints\.j1: is a floating joint"):
        UrdfArm(write_urdf(tmp_path, type1="floating"))


def test_an_unknown_tcp_frame(tmp_path):
    with pytest.raises(ModelError, match=r"two\.tcp_frame: must be a frame of the URDF") as info:
        UrdfArm(write_urdf(tmp_path), tcp_frame="flange")
    assert info.value.value == "flange" and "'l2'" in str(info.value)


def test_a_tcp_frame_not_moved_by_every_joint(tmp_path):
    with pytest.raises(ModelError, match=r"two\.tcp_frame: must be moved by every joint"):
        UrdfArm(write_urdf(tmp_path), tcp_frame="l1")


def test_torque_limits_of_the_wrong_length():
    with pytest.raises(ModelError, match=r"ur5e\.torque_limits: must have one entry per joint "
                                         r"\(6\), has 3"):
        load_model("ur5e", torque_limits=[150, 150, 150])


def test_negative_torque_limits():
    with pytest.raises(ModelError, match=r"ur5e\.torque_limits\[4\]: must be > 0") as info:
        load_model("ur5e", torque_limits=[150, 150, 150, 28, -28, 28])
    assert info.value.value == -28


def test_a_urdf_without_effort_limits(tmp_path):
    with pytest.raises(ModelError, match=r"two\.torque_limits: the URDF gives no positive "
                                         r"<limit effort> for joint 'j1'"):
        UrdfArm(write_urdf(tmp_path, effort="0"))
    arm = UrdfArm(write_urdf(tmp_path, effort="0"), torque_limits=[3, 4])
    assert arm.torque_limits == ((-3.0, 3.0), (-4.0, 4.0))


def test_a_bad_base():
    with pytest.raises(ModelError, match=r"ur5e\.base\.rpy: must be three numbers"):
        load_model("ur5e", base={"xyz": [0, 0, 0], "rpy": [0, 0]})
    with pytest.raises(ModelError, match=r"ur5e\.base: must have only the keys"):
        load_model("ur5e", base={"xyz": [0, 0, 0], "angle": 1.0})
    with pytest.raises(ModelError, match=r"ur5e\.base: must be \{xyz"):
        load_model("ur5e", base=np.ones((4, 4)))


def test_a_negative_gravity():
    with pytest.raises(ModelError, match=r"ur5e\.gravity: must be ≥ 0"):
        load_model("ur5e", gravity=-9.81)


def test_a_capsule_on_an_unknown_link():
    with pytest.raises(ModelError, match=r"ur5e\.capsules\[0\]\.link: must be a link of the URDF"
                       ) as info:
        UrdfArm(model_path("ur5e"), capsules=[Capsule("hand", (0, 0, 0), (0, 0, 0.1), 0.05)])
    assert info.value.value == "hand" and "'wrist_3_link'" in str(info.value)


def test_configurations_of_the_wrong_shape(ur5e_origin):
    with pytest.raises(ModelError, match=r"ur5e\.q: must have shape \(N, 6\) or \(6,\)"):
        ur5e_origin.tcp_pose(np.zeros(5))
    with pytest.raises(ModelError, match=r"ur5e\.dq: must match the shape of q"):
        ur5e_origin.inverse_dynamics(np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6)))
