"""Tool orientation along 3-D paths: against scipy's rotations, finite differences, geometry."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation, Slerp

from coordspace.exceptions import PathError
from coordspace.paths.orientation import (
    Orientation,
    quaternion_to_rotation,
    rotation_to_quaternion,
    rotation_to_rpy,
    rpy_to_rotation,
    so3_exp,
    so3_log,
)
from coordspace.paths.path3d import Arc3D, Path3D

RNG = np.random.default_rng(1312)


def random_rpys(rng, n):
    return np.column_stack((rng.uniform(-math.pi, math.pi, n),
                            rng.uniform(-math.pi / 2, math.pi / 2, n),
                            rng.uniform(-math.pi, math.pi, n)))


def fd_omega(path, s, h):
    """ω from the log of R(s + h) R(s − h)ᵀ over 2h (world frame)."""
    plus, minus = path.evaluate(s + h).rotation, path.evaluate(s - h).rotation
    rel = np.einsum("nij,nkj->nik", plus, minus)
    return Rotation.from_matrix(rel).as_rotvec() / (2 * h)


def interior_s(path, n, rng, margin=1e-3):
    out = []
    while len(out) < n:
        s = rng.uniform(0.0, 1.0)
        if np.min(np.abs(path.breakpoints - s)) > margin:
            out.append(s)
    return np.array(out)


# ------------------------------------------------------------------- rotation helpers
def test_rpy_convention_is_urdf():
    rpys = random_rpys(RNG, 50)
    ours = rpy_to_rotation(rpys)
    # extrinsic x, y, z = Rz(yaw) Ry(pitch) Rx(roll)
    np.testing.assert_allclose(ours, Rotation.from_euler("xyz", rpys).as_matrix(), atol=1e-15)
    for rpy, r in zip(rpys, ours, strict=True):
        np.testing.assert_allclose(r, pin.rpy.rpyToMatrix(*rpy), atol=1e-15)
    np.testing.assert_allclose(rpy_to_rotation(rpys[0]), ours[0], atol=0)


def test_rpy_round_trip_and_gimbal_lock():
    rpys = random_rpys(RNG, 200)
    np.testing.assert_allclose(rotation_to_rpy(rpy_to_rotation(rpys)), rpys, atol=1e-12)
    lock = rpy_to_rotation([0.3, math.pi / 2, -0.4])
    np.testing.assert_allclose(rpy_to_rotation(rotation_to_rpy(lock)), lock, atol=1e-14)


def test_quaternions_match_scipy():
    rot = Rotation.random(300, random_state=5)
    mats = rot.as_matrix()
    # include rotations by π and near it, and the identity
    mats = np.concatenate((mats, Rotation.from_rotvec(
        [[math.pi, 0, 0], [0, 0, -math.pi], [1e-12, math.pi - 1e-10, 0], [0, 0, 0]]).as_matrix()))
    q = rotation_to_quaternion(mats)
    ref = Rotation.from_matrix(mats).as_quat()  # (x, y, z, w)
    same = np.minimum(np.abs(q - ref).max(axis=1), np.abs(q + ref).max(axis=1))
    assert same.max() < 1e-14
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(quaternion_to_rotation(q), mats, atol=1e-14)


def test_exp_and_log_match_scipy():
    vectors = Rotation.random(200, random_state=9).as_rotvec()
    vectors = np.concatenate((vectors, [[0, 0, 0], [1e-10, 0, 0], [0, 3.1, 0]]))
    np.testing.assert_allclose(so3_exp(vectors), Rotation.from_rotvec(vectors).as_matrix(),
                               atol=1e-15)
    np.testing.assert_allclose(so3_log(so3_exp(vectors)), vectors, atol=1e-13)


# ------------------------------------------------------------------- fixed orientation
def test_fixed_orientation():
    rpy = [3.14159, 0.2, -0.7]
    path = Path3D.from_moves((0, 0, 0), [("line", (1, 0, 0)), ("arc", (1.5, 0.5, 0.2),
                                                                 (1, 1, 0))],
                             orientation=Orientation.fixed(rpy))
    sample = path.evaluate(np.linspace(0, 1, 101))
    np.testing.assert_array_equal(sample.rotation, np.broadcast_to(rpy_to_rotation(rpy),
                                                                   (101, 3, 3)))
    np.testing.assert_array_equal(sample.omega, 0.0)
    np.testing.assert_array_equal(sample.omega_dot, 0.0)
    np.testing.assert_allclose(path.breakpoints, [0, 1 / path.length, 1])


def test_no_orientation_is_the_identity():
    sample = Path3D.from_waypoints([[0, 0, 0], [1, 2, 3]]).evaluate(0.4)
    np.testing.assert_array_equal(sample.rotation, np.eye(3))


# ------------------------------------------------------------------- per waypoint (slerp)
def per_waypoint_paths():
    rng = np.random.default_rng(21)
    pts = np.cumsum(rng.uniform(-1, 1, (6, 3)) + 0.3, axis=0)
    rpys = random_rpys(rng, 6) * 0.5
    yield Path3D.from_waypoints(pts, orientation=Orientation.per_waypoint(rpys))
    yield Path3D.from_waypoints(pts, blend_radius=0.3, orientation=Orientation.per_waypoint(rpys))
    yield Path3D.from_moves((0, 0, 0), [("line", (0.5, 0, 0.1)),
                                        ("arc", (0.8, 0.3, 0.4), (0.6, 0.7, 0.2)),
                                        ("line", (0, 0.7, 0))],
                            orientation=Orientation.per_waypoint(rpys[:4]))


@pytest.mark.parametrize("path", list(per_waypoint_paths()))
def test_slerp_hits_every_waypoint_rotation_exactly(path):
    rotations = path.orientation.rotations
    sample = path.evaluate(path.waypoint_s)
    np.testing.assert_array_equal(sample.rotation, rotations)


@pytest.mark.parametrize("path", list(per_waypoint_paths()))
def test_slerp_matches_scipy(path):
    knots = path.waypoint_s
    slerp = Slerp(knots, Rotation.from_matrix(path.orientation.rotations))
    s = np.linspace(0, 1, 501)
    np.testing.assert_allclose(path.evaluate(s).rotation, slerp(s).as_matrix(), atol=1e-13)


@pytest.mark.parametrize("path", list(per_waypoint_paths()))
def test_omega_matches_finite_differences_of_the_rotation(path):
    rng = np.random.default_rng(4)
    s = interior_s(path, 80, rng)
    h = 1e-6
    exact = path.evaluate(s)
    fd = fd_omega(path, s, h)
    scale = np.maximum(np.linalg.norm(exact.omega, axis=1), 1.0)
    assert (np.linalg.norm(fd - exact.omega, axis=1) / scale).max() < 1e-7
    # dR/ds = [ω]× R, against finite differences of R itself
    d_rot = (path.evaluate(s + h).rotation - path.evaluate(s - h).rotation) / (2 * h)
    omega = exact.omega
    skew = np.zeros((len(s), 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -omega[:, 2], omega[:, 1], -omega[:, 0]
    skew -= np.transpose(skew, (0, 2, 1))
    np.testing.assert_allclose(d_rot, skew @ exact.rotation, atol=1e-7 * scale.max())
    # ω′ against differences of ω
    fd_dot = (path.evaluate(s + h).omega - path.evaluate(s - h).omega) / (2 * h)
    np.testing.assert_allclose(fd_dot, exact.omega_dot, atol=1e-7)


def test_omega_is_the_rotation_angle_over_the_segment():
    rpys = [[0, 0, 0], [0, 0, 0.9], [0.4, 0, 0.9]]
    path = Path3D.from_waypoints([[0, 0, 0], [2, 0, 0], [2, 1, 0]],
                                 orientation=Orientation.per_waypoint(rpys))
    first, second = path.evaluate([0.3, 0.8]).omega
    np.testing.assert_allclose(first, [0, 0, 0.9 / (2 / 3)], atol=1e-15)
    # the second turn is about the tool's x axis, which is the world's Rz(0.9) x
    np.testing.assert_allclose(second, 0.4 / (1 / 3) * np.array([math.cos(0.9),
                                                                 math.sin(0.9), 0]), atol=1e-14)


def test_a_jump_of_omega_is_a_corner_even_on_a_straight_line():
    pts = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
    turning = Path3D.from_waypoints(pts, orientation=Orientation.per_waypoint(
        [[0, 0, 0], [0, 0, 0.5], [0, 0, 0.5], [0, 0, 1.5]]))
    np.testing.assert_allclose(turning.corners, [1 / 3, 2 / 3], atol=1e-15)
    assert turning.tangent_corners.size == 0
    steady = Path3D.from_waypoints(pts, orientation=Orientation.per_waypoint(
        [[0, 0, 0], [0, 0, 0.5], [0, 0, 1.0], [0, 0, 1.5]]))
    assert steady.corners.size == 0


def test_knots_at_junctions_are_the_junctions():
    pts = np.cumsum(np.random.default_rng(8).uniform(0.1, 1.0, (9, 3)), axis=0)
    pts[4] = 0.5 * (pts[3] + pts[5])  # a collinear waypoint, kept on a blended path
    rpys = random_rpys(np.random.default_rng(9), 9) * 0.3
    for radius in (0.0, 0.05):
        path = Path3D.from_waypoints(pts, blend_radius=radius,
                                     orientation=Orientation.per_waypoint(rpys))
        gaps = np.diff(path.breakpoints)
        assert gaps.min() > 1e-6  # no near-duplicate breakpoints
        assert np.diff(path.corners).min() > 1e-6


def test_on_a_fillet_the_waypoint_rotation_is_reached_at_its_nearest_point():
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 1.0]])
    rpys = [[0, 0, 0], [0.6, 0, 0], [0.6, 0.2, 0.4]]
    path = Path3D.from_waypoints(pts, blend_radius=0.2,
                                 orientation=Orientation.per_waypoint(rpys))
    knot = path.waypoint_s[1]
    arcs = [p for p in path.pieces if isinstance(p, Arc3D)]
    assert len(arcs) == 1 and len(path.breakpoints) == 5  # 0, fillet start, knot, end, 1
    assert knot == pytest.approx(0.5 * (path.breakpoints[1] + path.breakpoints[3]), rel=1e-14)
    # the fillet's own midpoint, from its centre and frame
    middle = arcs[0].center + arcs[0].radius * (math.cos(arcs[0].sweep / 2) * arcs[0].e1
                                                + math.sin(arcs[0].sweep / 2) * arcs[0].e2)
    np.testing.assert_allclose(path.position(knot), middle, atol=1e-14)
    s = np.linspace(path.breakpoints[1], path.breakpoints[3], 20001)
    nearest = s[np.argmin(np.linalg.norm(path.position(s) - pts[1], axis=1))]
    assert abs(nearest - knot) < 2 * (s[1] - s[0])
    np.testing.assert_array_equal(path.evaluate(knot).rotation, rpy_to_rotation(rpys[1]))
    assert knot in path.breakpoints and knot in path.corners
    assert path.tangent_corners.size == 0


# ------------------------------------------------------------------- bad inputs
def test_a_half_turn_between_waypoints_is_refused():
    with pytest.raises(PathError, match=r"orientation.rpys\[1\]: .*π rad.*ambiguous"):
        Orientation.per_waypoint([[0, 0, 0], [math.pi, 0, 0]])
    with pytest.raises(PathError, match=r"orientation.rpys\[2\]: .*ambiguous"):
        Orientation.per_waypoint([[0, 0, 0], [0, 0, 1], [0, 0, 1 - math.pi]])
    Orientation.per_waypoint([[0, 0, 0], [3.14159, 0, 0]])  # just under π: unambiguous


@pytest.mark.parametrize("rpy", [[0, 0], [0, float("nan"), 0], "abc", None])
def test_bad_fixed_rpy(rpy):
    with pytest.raises(PathError, match=r"orientation\.rpy: must be"):
        Orientation.fixed(rpy)


@pytest.mark.parametrize("rpys, match", [
    ([[0, 0, 0]], r"orientation.rpys: .*K ≥ 2"),
    ([0, 0, 0], r"orientation.rpys: .*shape \(K, 3\)"),
    ([[0, 0, 0], [0, float("inf"), 0]], r"orientation.rpys\[1\]: must be finite"),
])
def test_bad_per_waypoint_rpys(rpys, match):
    with pytest.raises(PathError, match=match):
        Orientation.per_waypoint(rpys)


def test_per_waypoint_count_must_match_the_moves():
    with pytest.raises(PathError, match=r"one row per waypoint \(3\), got 2"):
        Path3D.from_moves((0, 0, 0), [("line", (1, 0, 0)), ("line", (1, 1, 0))],
                          orientation=Orientation.per_waypoint([[0, 0, 0], [0, 0, 1]]))
