"""Joint paths: θ(s), θ'(s), θ''(s) of an arm following a Cartesian path or joint waypoints."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from coordspace.exceptions import (
    JointLimitError,
    ModelError,
    PathError,
    SingularityError,
    UnreachableError,
)
from coordspace.paths import Arc, CartesianPath, JointPath, JointSpacePath
from coordspace.robots import Link, PlanarArm, scara

H = 1e-6


def plain_arm(lengths=(0.5, 0.4), base=(0.0, 0.0), base_angle=0.0, elbow="positive",
              joint_limits=None, name="arm"):
    return PlanarArm(
        links=tuple(Link(length=float(x), mass=1.0) for x in lengths),
        torque_limits=tuple(10.0 for _ in lengths),
        base=base,
        base_angle=base_angle,
        elbow=elbow,
        joint_limits=joint_limits,
        name=name,
    )


def mixed_path(offset=(0.0, 0.0)):
    """Lines and arcs well inside the 0.1–0.9 m annulus of a 0.5 + 0.4 m arm at ``offset``."""
    o = np.asarray(offset, dtype=float)

    def at(x, y):
        return tuple(o + np.array([x, y]))

    moves = [
        ("line", at(0.4, 0.5)),
        ("arc", at(0.0, 0.62), at(-0.4, 0.45)),
        ("line", at(-0.5, 0.0)),
        ("arc", at(-0.3, -0.35), at(0.2, -0.4)),
    ]
    return CartesianPath.from_moves(at(0.6, 0.1), moves)


def interior_samples(path, rng, count=200, gap=1e-4):
    s = rng.uniform(0.0, 1.0, 20 * count)
    bp = path.breakpoints
    keep = np.min(np.abs(s[:, None] - bp[None, :]), axis=1) > gap
    return s[keep][:count]


def dense(path, n=200_001):
    return np.unique(np.concatenate((np.linspace(0.0, 1.0, n), path.breakpoints)))


def bisect(f, a, b, iterations=200):
    fa = f(a)
    for _ in range(iterations):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
        if b - a < 1e-16:
            break
    return 0.5 * (a + b)


# ------------------------------------------------------------------- derivatives, FK
ARMS = [
    plain_arm(),
    plain_arm(elbow="negative"),
    plain_arm(base=(1.0, -0.5), base_angle=2.0),
    plain_arm(base=(1.0, -0.5), base_angle=-1.0, elbow="negative"),
]


@pytest.mark.parametrize("arm", ARMS, ids=["pos", "neg", "moved-pos", "moved-neg"])
def test_joint_path_derivatives_and_forward_kinematics(arm):
    rng = np.random.default_rng(1)
    path = mixed_path(arm.base)
    jp = JointPath(arm, path)
    assert [type(p).__name__ for p in path.pieces] == ["Line", "Arc", "Line", "Arc"]
    s = interior_samples(path, rng)
    smp = jp.evaluate(s)
    assert smp.q.shape == smp.dq.shape == smp.ddq.shape == (len(s), 2)
    fd1 = (jp.q(s + H) - jp.q(s - H)) / (2 * H)
    scale1 = 1 + np.abs(smp.dq).max()
    np.testing.assert_allclose(smp.dq, fd1, rtol=0, atol=1e-6 * scale1)
    fd2 = (jp.dq_ds(s + H) - jp.dq_ds(s - H)) / (2 * H)
    scale2 = 1 + np.abs(smp.ddq).max()
    np.testing.assert_allclose(smp.ddq, fd2, rtol=0, atol=1e-6 * scale2)
    np.testing.assert_array_equal(jp.d2q_ds2(s), smp.ddq)
    # elbow branch
    sign = 1 if arm.elbow == "positive" else -1
    assert np.all(np.sign(smp.q[:, 1]) == sign)
    # the end effector is on the path, including at breakpoints and ends
    s_all = np.concatenate((np.linspace(0, 1, 1001), path.breakpoints))
    np.testing.assert_allclose(arm.end_effector(jp.q(s_all)), path.position(s_all), rtol=0,
                               atol=1e-12)
    pts = jp.points(s_all)
    assert pts.shape == (len(s_all), 3, 2)
    np.testing.assert_allclose(pts[:, -1], path.position(s_all), rtol=0, atol=1e-12)
    # J θ' = G' (chain rule), also at breakpoints where θ' is the following piece's
    g = path.evaluate(s_all)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", arm.jacobian(jp.q(s_all)),
                                         jp.dq_ds(s_all)), g.first, rtol=0, atol=1e-12)
    assert jp.breakpoints.tolist() == path.breakpoints.tolist()
    np.testing.assert_array_equal(jp.corners, path.corners)


def test_joint_path_scalar_evaluation():
    arm = scara()  # θ1 sweeps past its 2.6 rad limit on this path
    jp = JointPath(arm, mixed_path(), check_limits=False)
    vec = jp.evaluate(np.array([0.3, 0.7]))
    one = jp.evaluate(0.7)
    assert one.q.shape == one.dq.shape == one.ddq.shape == (2,)
    np.testing.assert_allclose(one.q, vec.q[1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(one.dq, vec.dq[1], rtol=0, atol=1e-13)
    with pytest.raises(PathError):
        jp.evaluate(1.5)


def test_circle_about_the_base_has_constant_theta2():
    # on a circle about the base, r is constant: θ2 constant, θ2' = θ2'' = 0
    arm = plain_arm()
    arc = Arc(center=(0.0, 0.0), radius=0.6, start_angle=0.2, sweep=1.5)
    jp = JointPath(arm, CartesianPath((arc,)))
    s = np.linspace(0, 1, 101)
    smp = jp.evaluate(s)
    np.testing.assert_allclose(smp.q[:, 1], smp.q[0, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(smp.dq[:, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(smp.dq[:, 0], 1.5, rtol=1e-12)
    np.testing.assert_allclose(smp.ddq, 0.0, atol=1e-10)


# ------------------------------------------------------------------- θ1 across ±π
def test_theta1_continuous_across_pi():
    arm = plain_arm()
    pts = [r * np.array([math.cos(a), math.sin(a)]) for r, a in
           ((0.6, 2.5), (0.65, 3.5), (0.55, 4.6))]
    path = CartesianPath.from_moves(tuple(pts[0]), [("arc", tuple(pts[1]), tuple(pts[2])),
                                                    ("line", (0.1, -0.45))])
    jp = JointPath(arm, path)
    s = dense(path, 20_001)
    q1 = jp.q(s)[:, 0]
    raw = arm.inverse_kinematics(path.position(s))[:, 0]
    assert np.abs(np.diff(raw)).max() > math.pi  # the wrapped IK jumps ...
    assert q1.min() < math.pi < q1.max()  # ... the path crosses π ...
    step = np.abs(np.diff(q1))
    bound = np.abs(jp.dq_ds(s)).max() * np.diff(s).max()
    assert step.max() <= 1.01 * bound + 1e-12  # ... continuously
    # still the same angle modulo 2π
    np.testing.assert_allclose(np.cos(q1), np.cos(raw), atol=1e-12)
    np.testing.assert_allclose(np.sin(q1), np.sin(raw), atol=1e-12)
    # derivatives near the crossing
    i = int(np.argmin(np.abs(q1 - math.pi)))
    s0 = float(s[i])
    fd = (jp.q(s0 + H) - jp.q(s0 - H)) / (2 * H)
    np.testing.assert_allclose(jp.dq_ds(s0), fd, rtol=0, atol=1e-6 * (1 + np.abs(fd).max()))
    # the joint range reports the unwrapped interval
    ranges = jp.joint_ranges()
    assert ranges[0, 1] > math.pi
    assert ranges[0, 1] - ranges[0, 0] < 2 * math.pi


# ------------------------------------------------------------------- margins and ranges
PATHS = {
    "mixed": mixed_path(),
    "near-base": CartesianPath.from_waypoints([[0.15, -0.3], [0.15, 0.3], [0.6, 0.4]]),
    "outer": CartesianPath.from_moves((0.3, 0.7), [("arc", (0.8, 0.3), (0.6, -0.55))]),
}


@pytest.mark.parametrize("name", list(PATHS))
@pytest.mark.parametrize("elbow", ["positive", "negative"])
def test_singularity_and_reach_margins_against_dense_sampling(name, elbow):
    arm = plain_arm(elbow=elbow)
    path = PATHS[name]
    jp = JointPath(arm, path)
    s = dense(path)
    q = jp.q(s)
    sin2 = np.abs(np.sin(q[:, 1]))
    margin, s_at = jp.singularity_margin
    assert margin <= sin2.min() + 1e-12
    assert sin2.min() - margin < 1e-6
    assert abs(math.sin(jp.q(s_at)[1])) == pytest.approx(margin, abs=1e-9)
    r = np.linalg.norm(path.position(s) - arm.base, axis=1)
    inner, outer = arm.reach
    sampled = min(outer - r.max(), r.min() - inner)
    assert jp.reach_margin <= sampled + 1e-12
    assert sampled - jp.reach_margin < 1e-6


@pytest.mark.parametrize("name", list(PATHS))
def test_joint_ranges_against_dense_sampling(name):
    arm = plain_arm(base=(0.0, 0.0))
    path = PATHS[name]
    jp = JointPath(arm, path)
    q = jp.q(dense(path))
    ranges = jp.joint_ranges()
    assert ranges.shape == (2, 2)
    lo, hi = q.min(axis=0), q.max(axis=0)
    assert np.all(ranges[:, 0] <= lo + 1e-12)
    assert np.all(ranges[:, 1] >= hi - 1e-12)
    np.testing.assert_allclose(ranges[:, 0], lo, rtol=0, atol=1e-6)
    np.testing.assert_allclose(ranges[:, 1], hi, rtol=0, atol=1e-6)


def test_near_base_line_has_interior_theta2_extremum():
    # closest approach to the base at the middle of the first segment: |θ2| is largest there
    arm = plain_arm()
    path = PATHS["near-base"]
    jp = JointPath(arm, path)
    margin, s_at = jp.singularity_margin
    s_mid = path.breakpoints[1] / 2
    assert s_at == pytest.approx(s_mid, abs=1e-12)
    c = (0.15**2 - 0.25 - 0.16) / 0.4
    assert margin == pytest.approx(math.sqrt(1 - c * c), rel=1e-12)
    assert jp.joint_ranges()[1, 1] == pytest.approx(math.acos(c), abs=1e-12)
    assert jp.reach_margin == pytest.approx(0.05, abs=1e-12)


# ------------------------------------------------------------------- joint limits
def _violations_by_sampling(jp, j, lower, upper):
    """Intervals where θ_j is outside [lower, upper], crossing points refined by bisection."""
    s = dense(jp.path, 50_001)
    q = jp.q(s)[:, j]
    out = (q < lower) | (q > upper)
    intervals = []
    i = 0
    while i < len(s):
        if not out[i]:
            i += 1
            continue
        k = i
        while k + 1 < len(s) and out[k + 1]:
            k += 1
        bound = upper if q[i] > upper else lower

        def f(x, bound=bound):
            return float(jp.q(x)[j]) - bound

        a = 0.0 if i == 0 else bisect(f, s[i - 1], s[i])
        b = 1.0 if k == len(s) - 1 else bisect(f, s[k], s[k + 1])
        seg = q[i:k + 1]
        intervals.append((a, b, bound, seg.max() if bound == upper else seg.min()))
        i = k + 1
    return intervals


def test_joint_limit_violations_of_cartesian_path():
    free = plain_arm()
    path = mixed_path()
    ranges = JointPath(free, path).joint_ranges()
    (a0, b0), (a1, b1) = ranges
    limits = ((a0 - 0.1, a0 + 0.6 * (b0 - a0)),  # θ1 leaves through the upper bound
              (a1 + 0.3 * (b1 - a1), b1 - 0.2 * (b1 - a1)))  # θ2 leaves through both
    arm = dataclasses.replace(free, joint_limits=limits, name="tight")
    jp = JointPath(arm, path, check_limits=False)
    violations = jp.joint_limit_violations()
    assert violations
    for j in range(2):
        lower, upper = limits[j]
        expected = _violations_by_sampling(jp, j, lower, upper)
        got = [v for v in violations if v.joint == j]
        assert len(got) == len(expected) > 0
        for v, (sa, sb, bound, worst) in zip(got, expected, strict=True):
            assert (v.lower, v.upper) == (lower, upper)
            assert v.s_start == pytest.approx(sa, abs=1e-9)
            assert v.s_end == pytest.approx(sb, abs=1e-9)
            if 0.0 < v.s_start:
                assert float(jp.q(v.s_start)[j]) == pytest.approx(bound, abs=1e-9)
            if v.s_end < 1.0:
                assert float(jp.q(v.s_end)[j]) == pytest.approx(bound, abs=1e-9)
            assert v.value == pytest.approx(worst, abs=1e-5)
            assert v.value > upper or v.value < lower
            mid = 0.5 * (v.s_start + v.s_end)
            qm = float(jp.q(mid)[j])
            assert qm > upper or qm < lower
    with pytest.raises(JointLimitError) as info:
        JointPath(arm, path)
    err, first = info.value, violations[0]
    assert err.robot == "tight"
    assert (err.joint, err.s_start, err.s_end, err.value, err.lower, err.upper) == (
        first.joint, first.s_start, first.s_end, first.value, first.lower, first.upper)
    assert "joint 1" in str(err) or "joint 2" in str(err)


def test_joint_limit_violation_between_samples_is_detected():
    # a zigzag passing 0.12 m from the base 40 times: θ2 peaks (exactly) at the closest
    # approach, acos((0.12² − l1² − l2²) / (2 l1 l2)), in the middle of every segment
    wps = [[0.12, -0.45] if k % 2 == 0 else [0.12, 0.6123] for k in range(41)]
    path = CartesianPath.from_waypoints(wps)
    peak = math.acos((0.12**2 - 0.25 - 0.16) / 0.4)
    upper = peak - 1e-5
    arm = plain_arm(joint_limits=((-10.0, 10.0), (-3.0, upper)), name="zigzag")
    jp = JointPath(arm, path, singularity_tolerance=0.01, check_limits=False)
    assert jp.joint_ranges()[1, 1] == pytest.approx(peak, abs=1e-12)
    assert len(jp.joint_limit_violations()) == 40
    with pytest.raises(JointLimitError):
        JointPath(arm, path, singularity_tolerance=0.01)


def test_no_violations_without_or_within_limits():
    path = mixed_path()
    assert JointPath(plain_arm(), path).joint_limit_violations() == []
    wide = plain_arm(joint_limits=((-1.0, 5.0), (-3.2, 3.2)))
    jp = JointPath(wide, path)
    assert jp.joint_limit_violations() == []
    jp.check_joint_limits()


# ------------------------------------------------------------------- constructor errors
def test_singularity_error_names_s_and_margin():
    arm = plain_arm(name="lefty")
    path = CartesianPath.from_waypoints([[0.1005, -0.3], [0.1005, 0.3]])
    with pytest.raises(SingularityError) as info:
        JointPath(arm, path)
    err = info.value
    c = (0.1005**2 - 0.41) / 0.4
    assert err.robot == "lefty"
    assert err.s == pytest.approx(0.5, abs=1e-12)
    assert err.margin == pytest.approx(math.sqrt(1 - c * c), rel=1e-9)
    assert err.tolerance == 0.05
    assert "lefty" in str(err)
    # a looser tolerance accepts the same path
    jp = JointPath(arm, path, singularity_tolerance=0.01)
    assert jp.singularity_margin[0] == pytest.approx(err.margin, rel=1e-12)
    # near the outer edge, at the end of the path
    with pytest.raises(SingularityError) as info:
        JointPath(arm, CartesianPath.from_waypoints([[0.5, 0.0], [0.8999, 0.0]]))
    assert info.value.s == 1.0


@pytest.mark.parametrize(
    ("waypoints", "s", "point"),
    [
        ([[0.5, 0.0], [1.0, 0.0]], 1.0, (1.0, 0.0)),
        ([[0.05, -0.3], [0.05, 0.3]], 0.5, (0.05, 0.0)),
        ([[0.3, 0.95], [0.3, 0.3], [-0.3, 0.3]], 0.0, (0.3, 0.95)),
    ],
)
def test_unreachable_error_names_s(waypoints, s, point):
    arm = plain_arm(name="righty")
    with pytest.raises(UnreachableError) as info:
        JointPath(arm, CartesianPath.from_waypoints(waypoints))
    err = info.value
    assert err.robot == "righty"
    assert err.s == pytest.approx(s, abs=1e-12)
    assert err.point == pytest.approx(point, abs=1e-12)
    assert err.distance == pytest.approx(math.hypot(*point), rel=1e-12)
    assert (err.inner, err.outer) == pytest.approx((0.1, 0.9))
    assert f"at s = {err.s:.6g}" in str(err)


def test_joint_path_needs_two_links():
    arm = plain_arm(lengths=(0.5, 0.4, 0.2))
    with pytest.raises(ModelError, match="2 links"):
        JointPath(arm, mixed_path())


# ------------------------------------------------------------------- JointSpacePath
def three_link(joint_limits=None):
    return plain_arm(lengths=(0.5, 0.4, 0.2), joint_limits=joint_limits, name="three")


def test_joint_space_path_linear_interpolation():
    rng = np.random.default_rng(5)
    arm = three_link()
    wps = rng.uniform(-2.0, 2.0, (5, 3))
    jsp = JointSpacePath(arm, wps)
    steps = np.linalg.norm(np.diff(wps, axis=0), axis=1)
    bp = np.concatenate(([0.0], np.cumsum(steps))) / steps.sum()
    np.testing.assert_allclose(jsp.breakpoints, bp, rtol=0, atol=1e-15)
    np.testing.assert_allclose(jsp.q(bp), wps, rtol=0, atol=1e-12)
    s = interior_samples(jsp, rng)
    smp = jsp.evaluate(s)
    assert smp.q.shape == (len(s), 3)
    k = np.searchsorted(bp, s) - 1
    t = (s - bp[k]) / (bp[k + 1] - bp[k])
    np.testing.assert_allclose(smp.q, wps[k] + t[:, None] * (wps[k + 1] - wps[k]), rtol=0,
                               atol=1e-12)
    np.testing.assert_allclose(smp.dq, (wps[k + 1] - wps[k]) / (bp[k + 1] - bp[k])[:, None],
                               rtol=1e-12)
    fd = (jsp.q(s + H) - jsp.q(s - H)) / (2 * H)
    np.testing.assert_allclose(smp.dq, fd, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(smp.ddq, 0.0)
    # s is the normalised joint-space arc length: |θ'| is the total length
    np.testing.assert_allclose(np.linalg.norm(smp.dq, axis=1), steps.sum(), rtol=1e-12)
    pts = jsp.points(s)
    assert pts.shape == (len(s), 4, 2)
    np.testing.assert_allclose(pts, arm.forward_kinematics(smp.q), rtol=0, atol=0)
    ranges = jsp.joint_ranges()
    np.testing.assert_allclose(ranges, np.stack((wps.min(axis=0), wps.max(axis=0)), axis=1),
                               rtol=0, atol=1e-12)
    one = jsp.evaluate(0.25)
    assert one.q.shape == (3,)


def test_joint_space_path_corners():
    arm = three_link()
    wps = np.array([[0, 0, 0], [1, 1, 0], [2, 2, 0], [2, 2, 1], [0, 0, 0]], dtype=float)
    jsp = JointSpacePath(arm, wps)
    # [1, 1, 0] lies on the straight line from [0, 0, 0] to [2, 2, 0]: not a corner
    np.testing.assert_array_equal(jsp.corners, jsp.breakpoints[[2, 3]])


def test_joint_space_path_limit_crossings():
    limits = ((-1.0, 1.0), (-0.5, 2.0), (-3.0, 3.0))
    arm = three_link(joint_limits=limits)
    wps = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, 0.0], [0.0, -1.0, 0.5]])
    jsp = JointSpacePath(arm, wps, check_limits=False)
    bp = jsp.breakpoints
    vs = jsp.joint_limit_violations()
    assert [(v.joint, v.upper if v.value > v.upper else v.lower) for v in vs] == [
        (0, 1.0), (1, -0.5)]
    # θ1 = 2t on the first piece, 2 − 2t on the second: above 1 for t in (1/2, 1) and (0, 1/2)
    v = vs[0]
    assert v.s_start == pytest.approx(bp[1] / 2, abs=1e-9)
    assert v.s_end == pytest.approx(bp[1] + (bp[2] - bp[1]) / 2, abs=1e-9)
    assert v.value == pytest.approx(2.0, abs=1e-12)
    # θ2 = 1 − 2t on the second piece: below −0.5 for t > 3/4, up to the end
    v = vs[1]
    assert v.s_start == pytest.approx(bp[1] + 0.75 * (bp[2] - bp[1]), abs=1e-9)
    assert v.s_end == 1.0
    assert v.value == pytest.approx(-1.0, abs=1e-12)
    with pytest.raises(JointLimitError) as info:
        JointSpacePath(arm, wps)
    assert info.value.joint == 0
    assert info.value.robot == "three"


def test_joint_space_path_errors():
    arm = three_link()
    with pytest.raises(PathError, match="waypoints 1 and 2 are equal"):
        JointSpacePath(arm, [[0, 0, 0], [1, 0, 0], [1, 0, 0]])
    with pytest.raises(PathError, match=r"shape \(K ≥ 2, 3\)"):
        JointSpacePath(arm, [[0, 0, 0]])
    with pytest.raises(PathError, match="shape"):
        JointSpacePath(arm, [[0, 0], [1, 1]])
    with pytest.raises(PathError, match="finite"):
        JointSpacePath(arm, [[0, 0, 0], [np.inf, 0, 0]])
    jsp = JointSpacePath(arm, [[0, 0, 0], [1, 0, 0]])
    for bad in (-0.1, 1.1, np.nan):
        with pytest.raises(PathError, match=r"\[0, 1\]"):
            jsp.evaluate(bad)
