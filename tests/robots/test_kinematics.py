"""Forward kinematics, Jacobians and analytic inverse kinematics of planar arms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from coordspace.exceptions import ModelError, UnreachableError
from coordspace.robots import Link, PlanarArm, scara


def make_arm(lengths, base=(0.0, 0.0), base_angle=0.0, elbow="positive", name="robot"):
    return PlanarArm(
        links=tuple(Link(length=float(l_), mass=1.0) for l_ in lengths),
        torque_limits=tuple(10.0 for _ in lengths),
        base=tuple(float(b) for b in base),
        base_angle=float(base_angle),
        elbow=elbow,
        name=name,
    )


def random_arm(rng, n, **kwargs):
    return make_arm(
        rng.uniform(0.1, 2.0, n),
        base=rng.uniform(-2.0, 2.0, 2),
        base_angle=rng.uniform(-math.pi, math.pi),
        **kwargs,
    )


def rot(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


# ------------------------------------------------------------------- forward kinematics
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_forward_kinematics_shapes_base_and_link_lengths(n):
    rng = np.random.default_rng(100 + n)
    arm = random_arm(rng, n)
    q = rng.uniform(-4.0, 4.0, (50, n))
    pts = arm.forward_kinematics(q)
    assert pts.shape == (50, n + 1, 2)
    assert arm.forward_kinematics(q[3]).shape == (n + 1, 2)
    np.testing.assert_allclose(arm.forward_kinematics(q[3]), pts[3], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(pts[:, 0, :], np.broadcast_to(arm.base, (50, 2)))
    seg = np.linalg.norm(np.diff(pts, axis=1), axis=2)
    np.testing.assert_allclose(seg, np.broadcast_to(arm.lengths, (50, n)), rtol=0, atol=1e-12)
    ee = arm.end_effector(q)
    assert ee.shape == (50, 2)
    np.testing.assert_array_equal(ee, pts[:, -1, :])
    assert arm.end_effector(q[0]).shape == (2,)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_forward_kinematics_explicit_formula(n):
    rng = np.random.default_rng(200 + n)
    arm = random_arm(rng, n)
    q = rng.uniform(-4.0, 4.0, (20, n))
    pts = arm.forward_kinematics(q)
    for i in range(20):
        p = np.array(arm.base, dtype=float)
        phi = arm.base_angle
        for j in range(n):
            phi += q[i, j]
            p = p + arm.lengths[j] * np.array([math.cos(phi), math.sin(phi)])
            np.testing.assert_allclose(pts[i, j + 1], p, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_base_angle_rotates_everything_about_the_base(n):
    rng = np.random.default_rng(300 + n)
    lengths = rng.uniform(0.1, 2.0, n)
    base = rng.uniform(-2.0, 2.0, 2)
    beta = rng.uniform(-math.pi, math.pi)
    flat = make_arm(lengths, base=base, base_angle=0.0)
    turned = make_arm(lengths, base=base, base_angle=beta)
    q = rng.uniform(-4.0, 4.0, (30, n))
    expected = base + (flat.forward_kinematics(q) - base) @ rot(beta).T
    np.testing.assert_allclose(turned.forward_kinematics(q), expected, rtol=0, atol=1e-12)
    # Jacobians rotate the same way
    np.testing.assert_allclose(turned.jacobian(q), rot(beta) @ flat.jacobian(q), rtol=0,
                               atol=1e-12)


def test_forward_kinematics_rejects_wrong_shape():
    arm = make_arm([1.0, 0.5])
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        arm.forward_kinematics(np.zeros(3))
    with pytest.raises(ValueError):
        arm.jacobian(np.zeros((4, 3)))


# ------------------------------------------------------------------- Jacobians
def _fd_jacobian(arm, q, h=1e-6):
    n = q.shape[-1]
    cols = []
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = h
        cols.append((arm.end_effector(q + dq) - arm.end_effector(q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_jacobian_matches_central_differences(n):
    rng = np.random.default_rng(400 + n)
    for _ in range(5):
        arm = random_arm(rng, n)
        q = rng.uniform(-4.0, 4.0, (40, n))
        jac = arm.jacobian(q)
        assert jac.shape == (40, 2, n)
        assert arm.jacobian(q[0]).shape == (2, n)
        scale = float(arm.lengths.sum())
        np.testing.assert_allclose(jac, _fd_jacobian(arm, q), rtol=0, atol=1e-7 * scale)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_jacobian_dot_matches_derivative_of_jacobian_along_motion(n):
    rng = np.random.default_rng(500 + n)
    h = 1e-6
    for _ in range(5):
        arm = random_arm(rng, n)
        q = rng.uniform(-4.0, 4.0, (30, n))
        dq = rng.uniform(-3.0, 3.0, (30, n))
        fd = (arm.jacobian(q + h * dq) - arm.jacobian(q - h * dq)) / (2 * h)
        jd = arm.jacobian_dot(q, dq)
        assert jd.shape == (30, 2, n)
        scale = float(arm.lengths.sum()) * (1 + np.abs(dq).sum(axis=1).max())
        np.testing.assert_allclose(jd, fd, rtol=0, atol=1e-7 * scale)
        # J̇ q̇ from the dedicated routine, against the finite-difference J̇ times q̇
        jdqd = arm.jacobian_dot_qdot(q, dq)
        assert jdqd.shape == (30, 2)
        np.testing.assert_allclose(jdqd, np.einsum("nik,nk->ni", fd, dq), rtol=0,
                                   atol=1e-7 * scale**2)
        np.testing.assert_allclose(jdqd, np.einsum("nik,nk->ni", jd, dq), rtol=0,
                                   atol=1e-12 * scale**2)
        # single configuration shapes
        assert arm.jacobian_dot(q[0], dq[0]).shape == (2, n)
        assert arm.jacobian_dot_qdot(q[0], dq[0]).shape == (2,)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_jacobian_dot_qdot_is_end_effector_acceleration_at_zero_ddq(n):
    # d²/dt² x(q + q̇ t) at t = 0 equals J̇ q̇ (q̈ = 0)
    rng = np.random.default_rng(600 + n)
    h = 1e-4
    arm = random_arm(rng, n)
    q = rng.uniform(-4.0, 4.0, (30, n))
    dq = rng.uniform(-3.0, 3.0, (30, n))
    ee = arm.end_effector
    fd = (ee(q + h * dq) - 2 * ee(q) + ee(q - h * dq)) / h**2
    scale = float(arm.lengths.sum()) * (1 + np.abs(dq).sum(axis=1).max()) ** 2
    np.testing.assert_allclose(arm.jacobian_dot_qdot(q, dq), fd, rtol=0, atol=1e-6 * scale)


# ------------------------------------------------------------------- inverse kinematics
MARGIN = 1e-3


@st.composite
def reachable_case(draw):
    l1 = draw(st.floats(0.1, 2.0))
    l2 = draw(st.floats(0.1, 2.0))
    bx = draw(st.floats(-3.0, 3.0))
    by = draw(st.floats(-3.0, 3.0))
    beta = draw(st.floats(-10.0, 10.0))
    inner, outer = abs(l1 - l2), l1 + l2
    lo = max(inner + MARGIN * (outer - inner), 0.02 * outer)
    hi = outer - MARGIN * (outer - inner)
    r = draw(st.floats(lo, hi))
    psi = draw(st.floats(-math.pi, math.pi))
    point = (bx + r * math.cos(psi), by + r * math.sin(psi))
    return (l1, l2), (bx, by), beta, point


@settings(max_examples=100, deadline=None)
@given(case=reachable_case(), elbow=st.sampled_from(["positive", "negative"]))
def test_fk_of_ik_round_trip(case, elbow):
    lengths, base, beta, point = case
    arm = make_arm(lengths, base=base, base_angle=beta, elbow=elbow)
    q = arm.inverse_kinematics(np.array(point))
    assert q.shape == (2,)
    assert -math.pi <= q[0] < math.pi
    if elbow == "positive":
        assert q[1] > 0
    else:
        assert q[1] < 0
    np.testing.assert_allclose(arm.end_effector(q), point, rtol=0, atol=1e-12)
    # the other branch, selected explicitly, is the mirror image
    other = "negative" if elbow == "positive" else "positive"
    q2 = arm.inverse_kinematics(np.array(point), elbow=other)
    assert np.sign(q2[1]) == -np.sign(q[1])
    np.testing.assert_allclose(q2[1], -q[1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(arm.end_effector(q2), point, rtol=0, atol=1e-12)


def test_ik_theta1_half_open_interval_at_minus_pi():
    arm = make_arm([0.5, 0.4])
    point = arm.end_effector(np.array([-math.pi, 0.1]))  # θ1 = −π exactly
    q = arm.inverse_kinematics(point)
    np.testing.assert_allclose(arm.end_effector(q), point, rtol=0, atol=1e-12)
    assert -math.pi <= q[0] < math.pi


@pytest.mark.parametrize("elbow", ["positive", "negative"])
def test_ik_vectorised_matches_pointwise(elbow):
    rng = np.random.default_rng(7)
    arm = make_arm([0.7, 0.45], base=(0.3, -0.2), base_angle=0.8, elbow=elbow)
    inner, outer = arm.reach
    r = rng.uniform(inner + 0.01, outer - 0.01, 200)
    psi = rng.uniform(-math.pi, math.pi, 200)
    pts = np.asarray(arm.base) + np.stack((r * np.cos(psi), r * np.sin(psi)), axis=1)
    q = arm.inverse_kinematics(pts)
    assert q.shape == (200, 2)
    np.testing.assert_allclose(arm.end_effector(q), pts, rtol=0, atol=1e-12)
    assert np.all(np.sign(q[:, 1]) == (1 if elbow == "positive" else -1))
    for i in range(0, 200, 37):
        np.testing.assert_array_equal(arm.inverse_kinematics(pts[i]), q[i])


def test_ik_recovers_configuration_of_its_branch():
    rng = np.random.default_rng(8)
    arm = make_arm([1.1, 0.6], base=(-0.5, 1.0), base_angle=-2.0)
    q = np.stack((rng.uniform(-math.pi, math.pi, 100), rng.uniform(0.05, math.pi - 0.05, 100)),
                 axis=1)
    back = arm.inverse_kinematics(arm.end_effector(q), elbow="positive")
    np.testing.assert_allclose(back, q, rtol=0, atol=1e-11)
    qn = q * np.array([1.0, -1.0])
    back = arm.inverse_kinematics(arm.end_effector(qn), elbow="negative")
    np.testing.assert_allclose(back, qn, rtol=0, atol=1e-11)


@settings(max_examples=60, deadline=None)
@given(
    l1=st.floats(0.1, 2.0),
    l2=st.floats(0.1, 2.0),
    base=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
    beta=st.floats(-math.pi, math.pi),
    psi=st.floats(-math.pi, math.pi),
    outside=st.booleans(),
    frac=st.floats(0.01, 0.9),
)
def test_unreachable_points_raise(l1, l2, base, beta, psi, outside, frac):
    inner, outer = abs(l1 - l2), l1 + l2
    if not outside and inner < 0.05:
        outside = True
    r = outer * (1 + frac) if outside else inner * (1 - frac)
    point = (base[0] + r * math.cos(psi), base[1] + r * math.sin(psi))
    arm = make_arm((l1, l2), base=base, base_angle=beta, name="left-arm")
    with pytest.raises(UnreachableError) as info:
        arm.inverse_kinematics(np.array(point))
    err = info.value
    assert err.robot == "left-arm"
    assert err.point == pytest.approx(point, abs=1e-15)
    assert err.distance == pytest.approx(r, rel=1e-12)
    assert err.inner == pytest.approx(inner, rel=1e-15, abs=1e-15)
    assert err.outer == pytest.approx(outer, rel=1e-15)
    assert err.s is None
    msg = str(err)
    assert msg.startswith("left-arm:")
    assert f"({point[0]:.6g}, {point[1]:.6g})" in msg
    assert f"{err.distance:.6g} m" in msg
    assert f"{inner:.6g} m ≤ r ≤ {outer:.6g} m" in msg


def test_unreachable_reports_first_bad_point_of_many():
    arm = make_arm([1.0, 0.5], name="r2")
    pts = np.array([[1.2, 0.0], [0.0, 2.0], [0.1, 0.0], [0.0, 1.0]])
    with pytest.raises(UnreachableError) as info:
        arm.inverse_kinematics(pts)
    assert info.value.point == (0.0, 2.0)
    assert info.value.distance == pytest.approx(2.0)
    assert (info.value.inner, info.value.outer) == pytest.approx((0.5, 1.5))


def test_annulus_edges_are_reachable():
    arm = make_arm([1.0, 0.5], base=(0.2, 0.3))
    for r, expected_q2 in ((1.5, 0.0), (0.5, math.pi)):
        p = np.array([0.2 + r, 0.3])
        q = arm.inverse_kinematics(p)
        assert abs(q[1]) == pytest.approx(expected_q2, abs=1e-7)
        np.testing.assert_allclose(arm.end_effector(q), p, rtol=0, atol=1e-12)


def test_ik_model_errors():
    with pytest.raises(ModelError, match="exactly 2 links"):
        make_arm([1.0, 0.5, 0.3]).inverse_kinematics(np.array([1.0, 0.0]))
    with pytest.raises(ModelError, match="elbow"):
        make_arm([1.0, 0.5]).inverse_kinematics(np.array([1.0, 0.0]), elbow="up")
    with pytest.raises(ValueError, match="shape"):
        make_arm([1.0, 0.5]).inverse_kinematics(np.zeros((3, 3)))


def test_scara_preset_reach_and_round_trip():
    arm = scara(base=(1.0, 2.0), base_angle=0.4, elbow="negative")
    assert arm.reach == pytest.approx((0.1, 0.9))
    p = np.array([1.3, 2.5])
    q = arm.inverse_kinematics(p)
    assert q[1] < 0
    np.testing.assert_allclose(arm.end_effector(q), p, rtol=0, atol=1e-12)
