"""Rigid-body dynamics of planar arms, against pinocchio on an equivalent 3-D model."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from coordspace.robots import Link, PlanarArm, scara
from coordspace.robots.dynamics import coefficients

SMALL = 1e-3  # inertia about the axes normal to the joint axis (irrelevant in the plane)
RTOL = 1e-11
ATOL = 1e-10


def random_arm(rng, n, gravity, friction=False):
    links = []
    for _ in range(n):
        length = rng.uniform(0.1, 1.2)
        links.append(Link(
            length=length,
            mass=rng.uniform(0.2, 10.0),
            com=rng.uniform(-0.2, 1.2) * length,
            inertia=rng.uniform(0.0, 0.5),
        ))
    return PlanarArm(
        links=tuple(links),
        torque_limits=tuple(100.0 for _ in range(n)),
        base=tuple(rng.uniform(-2.0, 2.0, 2)),
        base_angle=rng.uniform(-math.pi, math.pi),
        viscous_friction=tuple(rng.uniform(0.0, 2.0, n)) if friction else None,
        coulomb_friction=tuple(rng.uniform(0.0, 3.0, n)) if friction else None,
        gravity=gravity,
    )


def pinocchio_model(arm):
    model = pin.Model()
    parent = 0
    for j, link in enumerate(arm.links):
        if j == 0:
            rotation = pin.utils.rotate("z", arm.base_angle)
            placement = pin.SE3(rotation, np.array([arm.base[0], arm.base[1], 0.0]))
        else:
            placement = pin.SE3(np.eye(3), np.array([arm.links[j - 1].length, 0.0, 0.0]))
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{j}")
        inertia = pin.Inertia(link.mass, np.array([link.com, 0.0, 0.0]),
                              np.diag([SMALL, SMALL, link.inertia]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent = jid
    model.gravity.linear = np.array([0.0, -arm.gravity, 0.0])
    return model, model.createData()


def random_state(rng, n, size):
    return (rng.uniform(-math.pi, math.pi, (size, n)), rng.uniform(-5.0, 5.0, (size, n)),
            rng.uniform(-20.0, 20.0, (size, n)))


CASES = [(n, g) for n in (1, 2, 3, 4) for g in (0.0, 9.81)]


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_inverse_dynamics_matches_pinocchio_rnea(n, gravity):
    rng = np.random.default_rng(1000 + 10 * n + int(gravity))
    for _ in range(4):
        arm = random_arm(rng, n, gravity)
        model, data = pinocchio_model(arm)
        q, dq, ddq = random_state(rng, n, 25)
        tau = arm.inverse_dynamics(q, dq, ddq)
        assert tau.shape == (25, n)
        expected = np.array([pin.rnea(model, data, q[i], dq[i], ddq[i]) for i in range(25)])
        assert np.abs(expected).max() > 1.0  # a meaningful comparison
        np.testing.assert_allclose(tau, expected, rtol=RTOL, atol=ATOL)
        # single configuration
        np.testing.assert_allclose(arm.inverse_dynamics(q[0], dq[0], ddq[0]), expected[0],
                                   rtol=RTOL, atol=ATOL)


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_mass_matrix_matches_pinocchio_crba(n, gravity):
    rng = np.random.default_rng(2000 + 10 * n + int(gravity))
    arm = random_arm(rng, n, gravity)
    model, data = pinocchio_model(arm)
    q, _, _ = random_state(rng, n, 25)
    mass = arm.mass_matrix(q)
    assert mass.shape == (25, n, n)
    for i in range(25):
        upper = np.triu(pin.crba(model, data, q[i]))
        expected = upper + np.triu(upper, 1).T
        np.testing.assert_allclose(mass[i], expected, rtol=RTOL, atol=ATOL)
        np.testing.assert_array_equal(mass[i], mass[i].T)
        assert np.all(np.linalg.eigvalsh(mass[i]) > 0)
    np.testing.assert_allclose(arm.mass_matrix(q[0]), mass[0], rtol=0, atol=1e-14)


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_gravity_and_coriolis_match_pinocchio(n, gravity):
    rng = np.random.default_rng(3000 + 10 * n + int(gravity))
    arm = random_arm(rng, n, gravity)
    model, data = pinocchio_model(arm)
    q, dq, _ = random_state(rng, n, 25)
    grav = arm.gravity_torque(q)
    cor = arm.coriolis(q, dq)
    for i in range(25):
        g_exp = pin.computeGeneralizedGravity(model, data, q[i])
        np.testing.assert_allclose(grav[i], g_exp, rtol=RTOL, atol=ATOL)
        c_exp = pin.computeCoriolisMatrix(model, data, q[i], dq[i]) @ dq[i]
        np.testing.assert_allclose(cor[i], c_exp, rtol=RTOL, atol=ATOL)
    if gravity == 0.0:
        np.testing.assert_array_equal(grav, 0.0)


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_dynamics_decomposition(n, gravity):
    rng = np.random.default_rng(4000 + 10 * n + int(gravity))
    arm = random_arm(rng, n, gravity)
    q, dq, ddq = random_state(rng, n, 40)
    tau = arm.inverse_dynamics(q, dq, ddq)
    parts = (arm.coriolis(q, dq) + arm.gravity_torque(q)
             + np.einsum("nij,nj->ni", arm.mass_matrix(q), ddq))
    np.testing.assert_allclose(parts, tau, rtol=RTOL, atol=ATOL)


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_forward_dynamics_inverts_inverse_dynamics(n, gravity):
    rng = np.random.default_rng(5000 + 10 * n + int(gravity))
    for friction in (False, True):
        arm = random_arm(rng, n, gravity, friction=friction)
        q, dq, ddq = random_state(rng, n, 30)
        tau = arm.inverse_dynamics(q, dq, ddq)
        back = arm.forward_dynamics(q, dq, tau)
        assert back.shape == (30, n)
        np.testing.assert_allclose(back, ddq, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(arm.forward_dynamics(q[0], dq[0], tau[0]), ddq[0],
                                   rtol=1e-9, atol=1e-9)
        if not friction:
            model, data = pinocchio_model(arm)
            t = rng.uniform(-50.0, 50.0, n)
            np.testing.assert_allclose(arm.forward_dynamics(q[0], dq[0], t),
                                       pin.aba(model, data, q[0], dq[0], t),
                                       rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_friction_is_added_to_inverse_dynamics(n):
    rng = np.random.default_rng(6000 + n)
    arm = random_arm(rng, n, 9.81, friction=True)
    bare = dataclasses.replace(arm, viscous_friction=None, coulomb_friction=None)
    q, dq, ddq = random_state(rng, n, 30)
    dq[::5, 0] = 0.0  # no Coulomb friction at rest
    b = np.array(arm.viscous_friction)
    c = np.array(arm.coulomb_friction)
    expected = b * dq + c * np.sign(dq)
    np.testing.assert_allclose(arm.friction(dq), expected, rtol=0, atol=1e-14)
    diff = arm.inverse_dynamics(q, dq, ddq) - bare.inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(diff, expected, rtol=1e-12, atol=1e-11)
    np.testing.assert_array_equal(bare.friction(dq), 0.0)
    # friction does not enter the friction-free parts
    np.testing.assert_array_equal(arm.coriolis(q, dq), bare.coriolis(q, dq))
    np.testing.assert_array_equal(arm.gravity_torque(q), bare.gravity_torque(q))
    np.testing.assert_array_equal(arm.mass_matrix(q), bare.mass_matrix(q))


def test_coulomb_friction_sign_explicit():
    arm = dataclasses.replace(scara(), viscous_friction=(0.5, 0.25), coulomb_friction=(2.0, 1.0))
    dq = np.array([[1.0, -2.0], [0.0, 3.0], [-4.0, 0.0]])
    np.testing.assert_allclose(
        arm.friction(dq),
        [[0.5 + 2.0, -0.5 - 1.0], [0.0, 0.75 + 1.0], [-2.0 - 2.0, 0.0]],
        rtol=0, atol=1e-15,
    )


def test_uniform_rod_pendulum_closed_form():
    # one uniform rod of mass m, length l, hinged at one end, in the vertical plane
    m, length, g, beta = 3.0, 0.8, 9.81, 0.3
    arm = PlanarArm(links=(Link(length=length, mass=m),), torque_limits=(100.0,),
                    base_angle=beta, gravity=g)
    q = np.array([[0.0], [0.7], [-2.0]])
    dq = np.array([[1.0], [-3.0], [0.5]])
    ddq = np.array([[2.0], [0.0], [-1.5]])
    inertia_joint = m * length**2 / 3
    expected = inertia_joint * ddq + m * g * length / 2 * np.cos(beta + q)
    np.testing.assert_allclose(arm.inverse_dynamics(q, dq, ddq), expected, rtol=1e-13,
                               atol=1e-13)
    np.testing.assert_allclose(arm.mass_matrix(q[0]), [[inertia_joint]], rtol=1e-14)
    np.testing.assert_allclose(arm.coriolis(q, dq), 0.0, atol=1e-14)


def test_horizontal_two_link_closed_form():
    # textbook 2-link mass matrix and Coriolis terms (no gravity)
    arm = scara()
    (l1, _), (m1, m2) = arm.lengths, arm.masses
    c1, c2 = arm.coms
    i1, i2 = arm.inertias
    rng = np.random.default_rng(11)
    q, dq, _ = random_state(rng, 2, 20)
    for i in range(20):
        cq2, sq2 = math.cos(q[i, 1]), math.sin(q[i, 1])
        m11 = i1 + i2 + m1 * c1**2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * cq2)
        m12 = i2 + m2 * (c2**2 + l1 * c2 * cq2)
        m22 = i2 + m2 * c2**2
        np.testing.assert_allclose(arm.mass_matrix(q[i]), [[m11, m12], [m12, m22]],
                                   rtol=1e-13, atol=1e-13)
        h = m2 * l1 * c2 * sq2
        cor = [-h * (2 * dq[i, 0] * dq[i, 1] + dq[i, 1] ** 2), h * dq[i, 0] ** 2]
        np.testing.assert_allclose(arm.coriolis(q[i], dq[i]), cor, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(arm.gravity_torque(q), 0.0)


@pytest.mark.parametrize(("n", "gravity"), CASES)
def test_path_coefficients_match_pinocchio(n, gravity):
    """a = M q', b = M q'' + C(q, q') q', c = g(q): pinocchio's CRBA, Coriolis matrix, gravity."""
    rng = np.random.default_rng(5000 + 10 * n + int(gravity))
    arm = random_arm(rng, n, gravity)
    model, data = pinocchio_model(arm)
    q, dq, ddq = random_state(rng, n, 25)
    a, b, c = coefficients(arm, q, dq, ddq, gravity)
    for i in range(25):
        upper = np.triu(pin.crba(model, data, q[i]))
        mass = upper + np.triu(upper, 1).T
        np.testing.assert_allclose(a[i], mass @ dq[i], rtol=RTOL, atol=ATOL)
        cor = pin.computeCoriolisMatrix(model, data, q[i], dq[i]) @ dq[i]
        np.testing.assert_allclose(b[i], mass @ ddq[i] + cor, rtol=RTOL, atol=ATOL)
        grav = pin.computeGeneralizedGravity(model, data, q[i])
        np.testing.assert_allclose(c[i], grav, rtol=RTOL, atol=ATOL)
