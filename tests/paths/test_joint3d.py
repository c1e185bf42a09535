"""IK continuation along 3-D tool paths (UR5e): round trip, exact derivatives, every error.

References independent of the code under test: the UR5e's DH product (``ur_fk``, the
bundled URDF is in DH frames) for the round trip, central finite differences for θ′ and θ″,
pinocchio's SVD at the known joint motion for the singular margin, the closed form for
reachability and branches.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from coordspace.exceptions import (
    BranchLostError,
    JacobianSingularityError,
    JointLimitError,
    PathError,
    PoseUnreachableError,
    SingularityError,
    UnreachableError,
)
from coordspace.paths.ik3d import dh_frames, rotation_error
from coordspace.paths.joint3d import UrdfArmPath
from coordspace.paths.orientation import Orientation, rotation_to_rpy
from coordspace.paths.path3d import Path3D
from coordspace.robots.models import load_model
from coordspace.robots.ur_ik import UR5E, branch_of, ur_fk, ur_ik

DOWN = Orientation.fixed([math.pi, 0.0, 0.0])
LUN = {"shoulder": "left", "elbow": "up", "wrist": "noflip"}


@pytest.fixture(scope="module")
def arm():
    return load_model("ur5e")


@pytest.fixture(scope="module")
def line(arm):
    path = Path3D.from_waypoints([[0.45, -0.30, 0.20], [0.45, 0.35, 0.20]], orientation=DOWN)
    return UrdfArmPath(arm, path, LUN)


@pytest.fixture(scope="module")
def arc(arm):
    tilt = Orientation.per_waypoint([[math.pi, 0.0, 0.0], [math.pi - 0.4, 0.3, 0.5]])
    path = Path3D.from_moves([0.40, -0.25, 0.30],
                             [("arc", [0.55, 0.0, 0.40], [0.35, 0.30, 0.25])], tilt)
    return UrdfArmPath(arm, path, LUN)


def dh_pose_error(jp, s):
    """Position [m] and rotation [rad] errors of the DH product at q(s) against the path."""
    q = jp.q(s)
    g = jp.path.evaluate(s)
    fk = np.array([ur_fk(UR5E, qi) for qi in q])
    dp = np.linalg.norm(fk[:, :3, 3] - g.position, axis=1)
    dr = np.linalg.norm(rotation_error(g.rotation, fk[:, :3, :3]), axis=1)
    return dp.max(), dr.max()


@pytest.mark.parametrize("name", ["line", "arc"])
def test_ik_round_trip(name, request):
    jp = request.getfixturevalue(name)
    s = np.random.default_rng(0).uniform(0, 1, 3000)
    dp, dr = dh_pose_error(jp, np.concatenate((s, jp.grid)))
    assert dp < 1e-10 and dr < 1e-10


def test_the_bundled_urdf_is_in_dh_frames(arm):
    a, b, residual = dh_frames(arm, UR5E)
    assert residual < 1e-12
    assert np.allclose(a, np.eye(4), atol=1e-12) and np.allclose(b, np.eye(4), atol=1e-12)


@pytest.mark.parametrize("name", ["line", "arc"])
def test_derivatives_match_finite_differences(name, request):
    jp = request.getfixturevalue(name)
    s = np.linspace(0.02, 0.98, 25)
    h = 1e-5
    x = jp.evaluate(s)
    qp, qm = jp.q(s + h), jp.q(s - h)
    fd1 = (qp - qm) / (2 * h)
    fd2 = (qp - 2 * x.q + qm) / h**2
    fd2_from_d1 = (jp.dq_ds(s + h) - jp.dq_ds(s - h)) / (2 * h)
    scale1 = np.abs(x.dq).max()
    scale2 = np.abs(x.ddq).max()
    assert np.abs(fd1 - x.dq).max() < 1e-7 * scale1
    assert np.abs(fd2_from_d1 - x.ddq).max() < 1e-7 * scale2
    assert np.abs(fd2 - x.ddq).max() < 1e-3 * scale2


def test_long_path_stays_on_its_branch(arm):
    pts = [[0.45, -0.35, 0.15], [0.50, 0.30, 0.15], [0.30, 0.40, 0.35], [0.25, -0.30, 0.40],
           [0.45, -0.35, 0.15]]
    rpys = [[math.pi, 0, 0], [math.pi - 0.3, 0.2, 0.4], [math.pi, 0.3, -0.3],
            [math.pi + 0.2, 0, 0.8], [math.pi, 0, 0]]
    path = Path3D.from_waypoints(pts, blend_radius=0.05, orientation=Orientation.per_waypoint(rpys))
    jp = UrdfArmPath(arm, path, LUN)
    q = jp.evaluate(jp.grid).q
    assert {branch_of(UR5E, qi) for qi in q} == {("left", "up", "noflip")}
    # q continuous: every grid step within what θ′ allows
    steps = np.abs(np.diff(q, axis=0)).max(axis=1)
    rates = np.abs(jp.joint_rate_bounds()).max()
    assert np.all(steps <= rates * np.diff(jp.grid) * (1 + 1e-9))
    # θ′ continuous away from the corners
    smooth = np.setdiff1d(np.linspace(0.001, 0.999, 400), jp.corners)
    d_left = jp.dq_ds(smooth - 1e-9)
    d_right = jp.dq_ds(smooth + 1e-9)
    assert np.abs(d_left - d_right).max() < 1e-5


@pytest.mark.parametrize("flags", [(sh, el, wr) for sh in ("left", "right")
                                   for el in ("up", "down") for wr in ("noflip", "flip")])
def test_branch_flags_pick_the_start(flags):
    base = {"xyz": [0.1, -0.2, 0.05], "rpy": [0.0, 0.0, 0.7]}
    arm = load_model("ur5e", base=base)
    start_local = np.array([0.40, 0.15, 0.25])
    bt = arm.base
    start = bt[:3, :3] @ start_local + bt[:3, 3]
    path = Path3D.from_waypoints([start, start + np.array([0.0, 0.0, 0.05])],
                                 orientation=Orientation.fixed([math.pi, 0.0, 0.0]))
    jp = UrdfArmPath(arm, path, dict(zip(("shoulder", "elbow", "wrist"), flags, strict=True)),
                     singularity_tolerance=1e-3, check_limits=False)
    q0 = jp.q(0.0)
    assert branch_of(UR5E, q0) == flags
    a, b, residual = dh_frames(arm, UR5E)  # the DH base frame is the arm's base
    assert residual < 1e-12 and np.allclose(a, bt, atol=1e-12) and np.allclose(b, np.eye(4))
    # the closed form in the base frame has this solution on this branch
    local = np.linalg.solve(bt, np.block([[path.evaluate(0.0).rotation, start[:, None]],
                                          [np.zeros((1, 3)), np.ones((1, 1))]]))
    expect = ur_ik(UR5E, local)[flags]
    assert np.abs(np.angle(np.exp(1j * (q0 - expect)))).max() < 1e-9


def test_start_configuration_converges_to_the_nearby_solution(arm):
    q_true = np.array([0.2, -1.3, 1.5, -1.8, -1.6, 0.3])
    pose = arm.tcp_pose(q_true)
    path = Path3D.from_waypoints([pose.position, pose.position + np.array([0.05, 0.0, 0.0])],
                                 orientation=Orientation.fixed(rotation_to_rpy(pose.rotation)))
    guess = q_true + np.random.default_rng(4).normal(0, 0.05, 6)
    jp = UrdfArmPath(arm, path, guess)
    assert np.abs(jp.q(0.0) - q_true).max() < 1e-9


def test_unreachable_start(arm):
    path = Path3D.from_waypoints([[1.45, -0.3, 0.2], [1.2, -0.3, 0.2]], orientation=DOWN)
    with pytest.raises(PoseUnreachableError) as info:
        UrdfArmPath(arm, path, np.zeros(6))
    err = info.value
    assert isinstance(err, UnreachableError) and err.robot == "ur5e" and err.s == 0.0
    assert err.point == pytest.approx((1.45, -0.3, 0.2))


def test_unreachable_branch_at_the_start(arm):
    path = Path3D.from_waypoints([[1.45, -0.3, 0.2], [1.2, -0.3, 0.2]], orientation=DOWN)
    with pytest.raises(PoseUnreachableError) as info:
        UrdfArmPath(arm, path, LUN)
    assert info.value.s == 0.0


def test_unreachable_along_the_path(arm):
    path = Path3D.from_waypoints([[0.45, -0.30, 0.20], [1.2, -0.3, 0.2]], orientation=DOWN)
    with pytest.raises(PoseUnreachableError) as info:
        UrdfArmPath(arm, path, LUN)
    s = info.value.s
    assert 0 < s < 1
    g = path.evaluate(np.array([s, s - 1 / 2048]))

    def pose(k):
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = g.rotation[k], g.position[k]
        return t

    assert ur_ik(UR5E, pose(0)) == {}  # the closed form agrees: out of reach there
    assert ur_ik(UR5E, pose(1))  # and reachable one grid step before


def _wrist_path(arm, q5_from, q5_to):
    """The TCP path of moving joint 5 alone: an arc about its axis, slerp about it."""
    q = np.array([0.3, -1.2, 1.4, -0.5, 0.0, 0.7])

    def pose(q5):
        qq = q.copy()
        qq[4] = q5
        return arm.tcp_pose(qq)

    a, m, b = pose(q5_from), pose(0.5 * (q5_from + q5_to)), pose(q5_to)
    rpys = [rotation_to_rpy(a.rotation), rotation_to_rpy(b.rotation)]
    path = Path3D.from_moves(a.position, [("arc", m.position, b.position)],
                             Orientation.per_waypoint(rpys))
    return path, q


def test_path_through_the_wrist_singularity(arm):
    path, q = _wrist_path(arm, 0.4, -0.4)
    q[4] = 0.4
    with pytest.raises(JacobianSingularityError) as info:
        UrdfArmPath(arm, path, q)
    err = info.value
    assert isinstance(err, SingularityError) and err.robot == "ur5e"
    assert err.s == pytest.approx(0.5, abs=1e-6) and err.margin < 1e-8
    assert err.tolerance == 1e-2


def test_singularity_margin_and_tolerance(arm):
    path, q = _wrist_path(arm, 0.4, 0.05)
    q[4] = 0.4
    jp = UrdfArmPath(arm, path, q, singularity_tolerance=1e-3)
    # the joint motion is known: only q5 moves, linearly in s; pinocchio's SVD along it
    q5 = np.linspace(0.4, 0.05, 20001)
    qs = np.tile(q, (len(q5), 1))
    qs[:, 4] = q5
    sig = np.linalg.svd(arm.tcp_jacobian(qs), compute_uv=False)[:, -1]
    margin, s_at = jp.singularity_margin
    assert margin == pytest.approx(sig.min(), rel=1e-6)
    assert abs(np.interp(s_at, np.linspace(0, 1, len(q5)), q5) - q5[np.argmin(sig)]) < 1e-3
    assert np.abs(jp.q(np.linspace(0, 1, 11))[:, 4] - np.linspace(0.4, 0.05, 11)).max() < 1e-9
    with pytest.raises(JacobianSingularityError) as info:
        UrdfArmPath(arm, path, q, singularity_tolerance=1.1 * margin)
    assert info.value.margin == pytest.approx(margin, rel=1e-9)


def test_joint_limit_crossed():
    arm = load_model("ur5e", joint_limits=[[-math.pi, math.pi]] + [[-2 * math.pi, 2 * math.pi]] * 5)
    path = Path3D.from_waypoints([[0.45, -0.30, 0.20], [0.45, 0.35, 0.20]], orientation=DOWN)
    with pytest.raises(JointLimitError) as info:
        UrdfArmPath(arm, path, LUN)
    err = info.value
    assert err.robot == "ur5e" and err.joint == 0 and err.upper == pytest.approx(math.pi)
    free = UrdfArmPath(arm, path, LUN, check_limits=False)
    assert free.q(err.s_start)[0] == pytest.approx(math.pi, abs=1e-9)
    assert err.s_end == 1.0


class _FlipPath:
    """A line with a fast spin of the tool about its axis at s = 1/2 (tanh of width 1e-5)."""

    length = 0.2
    breakpoints = np.array([0.0, 1.0])
    corners = np.array([])
    width = 1e-5
    turn = 0.9 * math.pi

    def __init__(self, centre):
        self.centre = centre

    def evaluate(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        from coordspace.paths.path3d import PoseSample

        start, end = np.array([0.45, -0.1, 0.2]), np.array([0.45, 0.1, 0.2])
        th = np.tanh((s - self.centre) / self.width)
        phi = 0.5 * self.turn * (1 + th)
        dphi = 0.5 * self.turn * (1 - th**2) / self.width
        ddphi = -self.turn * th * (1 - th**2) / self.width**2
        r0 = np.diag([1.0, -1.0, -1.0])  # tool pointing down
        c, sn = np.cos(phi), np.sin(phi)
        rz = np.zeros((len(s), 3, 3))
        rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, -sn, sn, c, 1.0
        axis = r0[:, 2]
        n = len(s)
        return PoseSample(position=start + s[:, None] * (end - start),
                          first=np.tile(end - start, (n, 1)), second=np.zeros((n, 3)),
                          rotation=r0 @ rz, omega=dphi[:, None] * axis,
                          omega_dot=ddphi[:, None] * axis)


@pytest.mark.parametrize("centre", [0.5, 0.5 + 0.3 / 2048])  # on a grid point, between two
def test_branch_lost_on_a_jump(arm, centre):
    with pytest.raises(BranchLostError) as info:
        UrdfArmPath(arm, _FlipPath(centre), LUN)
    err = info.value
    assert isinstance(err, PathError) and err.robot == "ur5e"
    assert abs(err.s - centre) <= 1 / 2048
    assert abs(err.step - err.expected) > 0.25 * max(err.step, err.expected)


def test_point_speed_bound_holds(line):
    s = np.linspace(0, 1, 4001)
    h = 1e-6
    pts_p = line.points(np.clip(s + h, 0, 1))
    pts_m = line.points(np.clip(s - h, 0, 1))
    span = np.clip(s + h, 0, 1) - np.clip(s - h, 0, 1)
    speed = np.linalg.norm(pts_p - pts_m, axis=-1) / span[:, None, None]
    bound = line.point_speed_bound()
    assert speed.max() <= bound
    assert bound >= line.path.length
    assert bound < 20 * speed.max()  # and not vacuous


def test_evaluate_shapes_and_domain(line):
    x = line.evaluate(0.3)
    assert x.q.shape == x.dq.shape == x.ddq.shape == (6,)
    assert line.evaluate(np.array([0.1, 0.2])).q.shape == (2, 6)
    with pytest.raises(PathError):
        line.evaluate(1.5)


def test_bad_start(arm, line):
    with pytest.raises(PathError):
        UrdfArmPath(arm, line.path, [0.0, 1.0])


def test_branch_flags_need_a_ur_arm():
    scara = load_model("scara")
    path = Path3D.from_waypoints([[0.3, 0.1, 0.0], [0.3, 0.2, 0.0]])
    with pytest.raises(PathError, match="6-axis"):
        UrdfArmPath(scara, path, LUN)


def test_joints_continuous_at_corners_where_their_rates_jump(arm):
    path = Path3D.from_waypoints([[0.45, -0.30, 0.20], [0.45, 0.10, 0.20], [0.30, 0.25, 0.30]],
                                 orientation=DOWN)
    jp = UrdfArmPath(arm, path, LUN)
    (c,) = jp.corners
    before, after = jp.evaluate(np.array([c - 1e-9, c + 1e-9])).q
    assert np.abs(before - after).max() < 1e-6
    d_before, d_after = jp.evaluate(np.array([np.nextafter(c, 0), c])).dq
    g = path.evaluate(np.array([np.nextafter(c, 0), c]))
    jac = arm.tcp_jacobian(jp.q(c))
    assert np.allclose(jac @ d_before, np.r_[g.first[0], g.omega[0]], atol=1e-9)
    assert np.allclose(jac @ d_after, np.r_[g.first[1], g.omega[1]], atol=1e-9)
    assert np.abs(d_before - d_after).max() > 0.1
