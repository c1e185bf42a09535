r"""A safe bound on how fast any point of an arm's capsules moves between two samples.

The clearance certificate (:mod:`coordspace.verify.clearance`) needs, on every step, a bound
V of the speed of every capsule point of each robot: the distance between the two robots'
capsule sets then changes at most at :math:`V_1 + V_2` (a point of a capsule's segment is a
fixed convex combination of its two ends, so it is never faster than the faster end, and a
segment's distance to another moves at most by the larger motion of its ends; the radii are
constant).

**The chain.** Joint i (0-based) turns body i about an axis through the point o_i (its joint
frame's origin); body i carries o_i and o_{i+1} (the next joint's origin) and the capsules of
its link. Its angular velocity is :math:`\omega_i = \sum_{m \le i} \dot q_m \hat a_m`, and a
point x fixed in body k moves at

.. math::

    \dot x = \sum_{i < k} \omega_i \times (o_{i+1} - o_i) + \omega_k \times (x - o_k),

the vectors :math:`r = o_{i+1} - o_i` and :math:`x - o_k` fixed in their bodies, so of constant
length. Consecutive joints with parallel axes (a planar arm's, a SCARA's, a UR arm's joints
2–4) stay parallel at every configuration (both axes are fixed in the body between them), and
such a run turns about one axis :math:`\hat a_g` at the signed rate :math:`u_g = \sum s_m
\dot q_m`. So

.. math::

    |\dot x| \le \sum_{i \le k} \sum_g \bar u_{i,g}\,\lambda_{i,g},

over the runs g of joints ≤ i, with :math:`\lambda = |\hat a_g \times r|` (the distance from
the axis) for the run of joint i itself (its axis is fixed in body i) and :math:`\lambda = |r|`
for the earlier runs, whose axes turn relative to body i. For a planar arm this is the
2-D bound :math:`\sum_j l_j |\dot\varphi_j|`, φ the links' absolute angles.

**Rates between samples.** :math:`\bar u` bounds :math:`|u(t)|` on the step as the 2-D
certificate does: :math:`\tfrac12(|u(t_k)| + |u(t_{k+1})| + A h)`, with A the largest of
:math:`|\ddot u|` at both samples, of the mean acceleration :math:`|\Delta\dot u|/h` and of
the cubic Hermite interpolant's accelerations at both ends; so it holds for both of the
verifier's models of the motion between samples (:mod:`coordspace.verify.interpolation`).

The lengths come from the arm's model: a planar arm's link lengths; for an arm from URDF the
joint placements, joint axes and capsule frames of its pinocchio model (the robot interface
has no chain geometry, so this module asks which kind an arm is).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.robots.arm import PlanarArm

__all__ = ["SpeedTerms", "capsule_speed_bound", "speed_terms"]

#: Consecutive joint axes whose unit vectors' cross product is below this are parallel.
_PARALLEL = 1e-12


@dataclass(frozen=True)
class SpeedTerms:
    """An arm's capsule end speeds as weighted rates: |ẋ_e| ≤ Σ_t ū_t W[t, e].

    Attributes:
        combos: Each term's signed joint combination u_t = combos[t] · q̇, shape (T, n).
        weights: Each term's lever arm [m] for every capsule end, shape (T, 2 C)
            (capsule c's ends at columns 2c, 2c + 1; zero where the term does not move it).
    """

    combos: np.ndarray
    weights: np.ndarray


def _runs(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Run index and sign per joint from the joint axes at one configuration, (n, 3)."""
    n = len(axes)
    run, sign = np.zeros(n, dtype=int), np.ones(n)
    for m in range(1, n):
        if np.linalg.norm(np.cross(axes[m - 1], axes[m])) < _PARALLEL:
            run[m] = run[m - 1]
            sign[m] = sign[m - 1] * np.sign(axes[m - 1] @ axes[m])
        else:
            run[m] = run[m - 1] + 1
    return run, sign


def _terms(run: np.ndarray, sign: np.ndarray, hop: np.ndarray, hop_perp: np.ndarray,
           body: np.ndarray, reach: np.ndarray, reach_perp: np.ndarray) -> SpeedTerms:
    """The terms of the module notes.

    Args:
        run: Index of each joint's run of parallel axes, (n,).
        sign: Each joint's axis sign within its run, ±1, (n,).
        hop: |o_{i+1} − o_i| [m], (n,) (the last joint's unused).
        hop_perp: Its distance from joint i's axis [m], (n,).
        body: Body (joint index) carrying each capsule, −1 for the base, (C,).
        reach: Each capsule end's |x − o_k| [m], (C, 2).
        reach_perp: Its distance from joint k's axis [m], (C, 2).
    """
    n = len(run)
    combos, weights = [], []
    ends_body = np.repeat(body, 2)
    reach, reach_perp = reach.ravel(), reach_perp.ravel()
    for i in range(n):
        for g in np.unique(run[: i + 1]):
            members = (run == g) & (np.arange(n) <= i)
            own = g == run[i]
            w = np.where(ends_body > i, hop_perp[i] if own else hop[i], 0.0)
            w = np.where(ends_body == i, reach_perp if own else reach, w)
            combos.append(np.where(members, sign, 0.0))
            weights.append(w)
    return SpeedTerms(np.array(combos), np.array(weights))


def _planar_terms(arm: PlanarArm) -> SpeedTerms:
    lengths = np.asarray(arm.lengths, dtype=float)
    n = len(lengths)
    reach = np.stack((np.zeros(n), lengths), axis=1)  # link j from joint point j to j + 1
    return _terms(np.zeros(n, dtype=int), np.ones(n), lengths, lengths, np.arange(n),
                  reach, reach)


def _urdf_terms(arm) -> SpeedTerms:
    import pinocchio as pin

    model = arm.model
    data = model.createData()
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    pin.forwardKinematics(model, data, q0)
    n = model.njoints - 1
    world = np.array(data.J[3:, :n]).T  # angular part: each joint's axis (base frame), (n, 3)
    world /= np.linalg.norm(world, axis=1, keepdims=True)
    local = np.array([data.oMi[j + 1].rotation.T @ world[j] for j in range(n)])  # in frame j

    def perp(axis: np.ndarray, r: np.ndarray) -> float:
        return float(np.linalg.norm(np.cross(axis, r)))

    hop, hop_perp = np.zeros(n), np.zeros(n)
    for i in range(n - 1):
        r = np.asarray(model.jointPlacements[i + 2].translation, dtype=float)  # in frame i
        hop[i], hop_perp[i] = np.linalg.norm(r), perp(local[i], r)
    count = len(arm.capsules)
    body = np.full(count, -1)
    reach, reach_perp = np.zeros((count, 2)), np.zeros((count, 2))
    for c, cap in enumerate(arm.capsules):
        frame = model.frames[model.getFrameId(cap.frame)]
        body[c] = frame.parentJoint - 1
        if body[c] < 0:
            continue
        for e, end in enumerate((cap.a, cap.b)):
            x = np.asarray(frame.placement.act(np.asarray(end, dtype=float)), dtype=float)
            reach[c, e], reach_perp[c, e] = np.linalg.norm(x), perp(local[body[c]], x)
    run, sign = _runs(world)
    return _terms(run, sign, hop, hop_perp, body, reach, reach_perp)


def speed_terms(arm) -> SpeedTerms:
    """The speed terms of a planar arm or an arm from URDF (see the module notes)."""
    return _planar_terms(arm) if isinstance(arm, PlanarArm) else _urdf_terms(arm)


def _rate_bound(u: np.ndarray, du: np.ndarray, ddu: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Bound of |u̇(t)| on each step, from u, u̇, ü at the samples (N, T); (N − 1, T)."""
    h = h[:, None]
    slope = (u[1:] - u[:-1]) / h
    # the Hermite cubic's accelerations at the interval's ends
    hermite0 = (6 * slope - 4 * du[:-1] - 2 * du[1:]) / h
    hermite1 = (-6 * slope + 2 * du[:-1] + 4 * du[1:]) / h
    accel = np.max(np.abs(np.stack((ddu[:-1], ddu[1:], (du[1:] - du[:-1]) / h,
                                    hermite0, hermite1))), axis=0)
    return (np.abs(du[:-1]) + np.abs(du[1:]) + accel * h) / 2


def capsule_speed_bound(terms: SpeedTerms, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                        h: np.ndarray) -> np.ndarray:
    """Largest speed of any capsule point of the arm on each step [m/s], shape (N − 1,).

    Args:
        terms: The arm's :func:`speed_terms`.
        q: Joint angles at the samples [rad], (N, n).
        dq: Joint velocities [rad/s], (N, n).
        ddq: Joint accelerations [rad/s²], (N, n).
        h: Step lengths [s], shape (N − 1,).
    """
    if terms.weights.size == 0:
        return np.zeros(len(h))
    c = terms.combos.T
    rates = _rate_bound(q @ c, dq @ c, ddq @ c, h)  # (N − 1, T)
    return (rates @ terms.weights).max(axis=1)
