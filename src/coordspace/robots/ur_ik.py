r"""Closed-form inverse kinematics of the Universal Robots family (UR3e, UR5e, UR10e, ...).

The arm is described by its standard Denavit–Hartenberg table (:class:`URDH`): joint i's frame
follows from joint (i−1)'s by

.. math::

    T_i = R_z(\theta_i)\,T_z(d_i)\,T_x(a_i)\,R_x(\alpha_i),
    \qquad \alpha = (\pi/2, 0, 0, \pi/2, -\pi/2, 0),\quad a_1 = a_4 = a_5 = a_6 = 0,
    \quad d_2 = d_3 = 0,

and :func:`ur_fk` is the product :math:`T_1 \cdots T_6` (DH base frame 0 to the flange frame
6). :func:`ur_ik` inverts it in closed form (Hawkins, *Analytic inverse kinematics for the
Universal Robots UR-5/UR-10 arms*, 2013; the ROS ``ur_kinematics`` package): up to 8 solutions,
one per choice of three signs.

Branch flags, exactly (w is the wrist centre, the origin of frame 5 = the flange moved by
−d6 along its z axis, in base-frame coordinates; ρ = |(w_x, w_y)|):

* ``shoulder``: θ1 = atan2(w_y, w_x) + π/2 + σ1·acos(d4/ρ), σ1 = +1 for ``"left"``, −1 for
  ``"right"``. Equivalently, with x1 = (cos θ1, sin θ1, 0), ``"left"`` ⇔ x1·w < 0: the wrist
  centre lies on the side into which the links of negative a2, a3 stretch at θ2 = θ3 = 0.
* ``elbow``: θ3 = σ1·σ3·acos(c3), σ3 = +1 for ``"up"``, −1 for ``"down"``: ``"up"`` ⇔
  σ1·sin θ3 > 0. For an upright base, whenever joint 4's axis lies on the same side of the
  base axis as the wrist centre (along x1; the usual case), this puts the elbow (joint 3's
  axis) above the line from joint 2's axis to joint 4's axis.
* ``wrist``: θ5 = −σ1·σ5·acos(c5), σ5 = +1 for ``"noflip"``, −1 for ``"flip"``:
  ``"noflip"`` ⇔ σ1·sin θ5 < 0 (the UR's usual pose, e.g. q = (0, −π/2, π/2, −π/2, −π/2, 0),
  is left, up, noflip).

Solution angles are wrapped to (−π, π].
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError, PoseUnreachableError

__all__ = [
    "UR5E",
    "URDH",
    "Branch",
    "PoseUnreachableError",
    "branch_of",
    "select_branch",
    "ur_fk",
    "ur_ik",
]

#: A branch: (shoulder, elbow, wrist), e.g. ("left", "up", "noflip").
Branch = tuple[str, str, str]

_SHOULDER = {"left": 1.0, "right": -1.0}
_ELBOW = {"up": 1.0, "down": -1.0}
_WRIST = {"noflip": 1.0, "flip": -1.0}
_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
#: Slack [-] allowed on |cos| > 1 from rounding before a pose counts as out of reach.
_COS_SLACK = 1e-12


@dataclass(frozen=True)
class URDH:
    """The DH lengths of a UR arm [m] (standard DH; α is fixed by the family).

    Attributes:
        d1: Base to shoulder height.
        a2: Upper-arm length (negative in UR's convention).
        a3: Forearm length (negative in UR's convention).
        d4: Shoulder offset (wrist 1 from the arm plane).
        d5: Wrist 1 to wrist 2.
        d6: Wrist 2 to the flange.
    """

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float

    def __post_init__(self) -> None:
        for name in ("d1", "a2", "a3", "d4", "d5", "d6"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise ModelError(name, value, "must be a finite length [m]")
        if self.a2 == 0 or self.a3 == 0 or self.d6 == 0:
            raise ModelError("a2, a3, d6", (self.a2, self.a3, self.d6), "must be non-zero")

    @property
    def d(self) -> np.ndarray:
        """d_i of the six joints [m], shape (6,)."""
        return np.array([self.d1, 0.0, 0.0, self.d4, self.d5, self.d6])

    @property
    def a(self) -> np.ndarray:
        """a_i of the six joints [m], shape (6,)."""
        return np.array([0.0, self.a2, self.a3, 0.0, 0.0, 0.0])

    @property
    def alpha(self) -> np.ndarray:
        """α_i of the six joints [rad], shape (6,)."""
        return np.array(_ALPHA)


#: UR5e, from Universal Robots' published DH parameters.
UR5E = URDH(d1=0.1625, a2=-0.425, a3=-0.3922, d4=0.1333, d5=0.0997, d6=0.0996)


def _dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """One DH transform Rz(θ) Tz(d) Tx(a) Rx(α), shape (4, 4)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def ur_fk(dh: URDH, q: np.ndarray, upto: int = 6) -> np.ndarray:
    """Forward kinematics: base frame 0 to DH frame ``upto`` (6: the flange), shape (4, 4).

    Args:
        dh: The arm's DH lengths.
        q: Joint angles [rad], shape (6,).
        upto: Number of joint transforms in the product, 0 to 6.
    """
    t = np.eye(4)
    for i in range(upto):
        t = t @ _dh(float(q[i]), dh.d[i], dh.a[i], _ALPHA[i])
    return t


def _wrap(x: float) -> float:
    """Angle wrapped to (−π, π]."""
    y = math.remainder(x, 2 * math.pi)
    return math.pi if y == -math.pi else y


def _acos(c: float) -> float | None:
    """acos of c, with rounding slack; None when |c| > 1 beyond it (out of reach)."""
    if abs(c) > 1 + _COS_SLACK:
        return None
    return math.acos(max(-1.0, min(1.0, c)))


def ur_ik(dh: URDH, pose: np.ndarray) -> dict[Branch, np.ndarray]:
    """All closed-form solutions q with ``ur_fk(dh, q) == pose``, by branch.

    Args:
        dh: The arm's DH lengths.
        pose: Base frame 0 to the flange frame 6, shape (4, 4).

    Returns:
        ``{(shoulder, elbow, wrist): q}`` with q [rad] of shape (6,), each angle in (−π, π];
        only the branches that reach the pose (empty when none does). At a wrist singularity
        (sin θ5 = 0) θ6 is not determined and is set to 0.
    """
    t = np.asarray(pose, dtype=float)
    r, p = t[:3, :3], t[:3, 3]
    w = p - dh.d6 * r[:, 2]
    rho = math.hypot(w[0], w[1])
    out: dict[Branch, np.ndarray] = {}
    if rho == 0.0:
        return out
    psi = _acos(dh.d4 / rho)
    if psi is None:
        return out
    for (sh, s1), (wr, s5), (el, s3) in itertools.product(
            _SHOULDER.items(), _WRIST.items(), _ELBOW.items()):
        q = _solve_branch(dh, r, p, w, psi, s1, s5, s3)
        if q is not None:
            out[(sh, el, wr)] = q
    return out


def _solve_branch(dh: URDH, r: np.ndarray, p: np.ndarray, w: np.ndarray, psi: float,
                  s1: float, s5: float, s3: float) -> np.ndarray | None:
    """The solution of one sign choice (σ1, σ5, σ3), or None if it does not reach."""
    q1 = math.atan2(w[1], w[0]) + math.pi / 2 + s1 * psi
    c1, sn1 = math.cos(q1), math.sin(q1)
    acos5 = _acos((p[0] * sn1 - p[1] * c1 - dh.d4) / dh.d6)
    if acos5 is None:
        return None
    q5 = -s1 * s5 * acos5
    sn5 = math.sin(q5)
    # θ6 from the base's x and y axes seen in the flange frame (rows of R)
    if abs(sn5) < 1e-14:
        q6 = 0.0
    else:
        q6 = math.atan2((-r[0, 1] * sn1 + r[1, 1] * c1) / sn5,
                        (r[0, 0] * sn1 - r[1, 0] * c1) / sn5)
    t01 = _dh(q1, dh.d1, 0.0, _ALPHA[0])
    t45 = _dh(q5, dh.d5, 0.0, _ALPHA[4])
    t56 = _dh(q6, dh.d6, 0.0, _ALPHA[5])
    t06 = np.eye(4)
    t06[:3, :3], t06[:3, 3] = r, p
    t14 = np.linalg.solve(t01, t06) @ np.linalg.inv(t45 @ t56)
    # joints 2 and 3 move in frame 1's x-y plane: a planar 2-link arm (a2, a3) to (x, y)
    x, y = t14[0, 3], t14[1, 3]
    acos3 = _acos((x * x + y * y - dh.a2**2 - dh.a3**2) / (2 * dh.a2 * dh.a3))
    if acos3 is None:
        return None
    q3 = s1 * s3 * acos3
    q2 = math.atan2(y, x) - math.atan2(dh.a3 * math.sin(q3), dh.a2 + dh.a3 * math.cos(q3))
    t13 = _dh(q2, 0.0, dh.a2, 0.0) @ _dh(q3, 0.0, dh.a3, 0.0)
    t34 = np.linalg.solve(t13, t14)
    q4 = math.atan2(t34[1, 0], t34[0, 0])
    return np.array([_wrap(v) for v in (q1, q2, q3, q4, q5, q6)])


def branch_of(dh: URDH, q: np.ndarray) -> Branch:
    """The branch flags (shoulder, elbow, wrist) of configuration ``q`` (see module docs).

    Args:
        dh: The arm's DH lengths.
        q: Joint angles [rad], shape (6,).
    """
    q = np.asarray(q, dtype=float)
    w = ur_fk(dh, q, upto=5)[:3, 3]
    left = math.cos(q[0]) * w[0] + math.sin(q[0]) * w[1] < 0
    s1 = 1.0 if left else -1.0
    return ("left" if left else "right",
            "up" if s1 * math.sin(q[2]) > 0 else "down",
            "noflip" if s1 * math.sin(q[4]) < 0 else "flip")


def select_branch(dh: URDH, pose: np.ndarray, branch: Mapping[str, str] | Branch,
                  robot: str = "robot") -> np.ndarray:
    """The closed-form solution of one branch.

    Args:
        dh: The arm's DH lengths.
        pose: Base frame 0 to the flange frame 6, shape (4, 4).
        branch: ``{"shoulder": "left"|"right", "elbow": "up"|"down",
            "wrist": "noflip"|"flip"}`` or the tuple (shoulder, elbow, wrist).
        robot: Name used in messages.

    Returns:
        q [rad], shape (6,).

    Raises:
        ModelError: A flag is missing or has an invalid value.
        PoseUnreachableError: The branch does not reach the pose (the reaching branches are
            named in its reason).
    """
    key = _branch_key(branch, robot)
    solutions = ur_ik(dh, pose)
    if key not in solutions:
        names = ", ".join("/".join(b) for b in sorted(solutions)) or "none"
        p = np.asarray(pose, dtype=float)[:3, 3]
        raise PoseUnreachableError(
            robot, p, float(np.linalg.norm(p)),
            f"branch {'/'.join(key)} has no solution (branches that reach it: {names})")
    return solutions[key]


def _branch_key(branch: Mapping[str, str] | Branch, robot: str) -> Branch:
    """(shoulder, elbow, wrist) from a mapping or a tuple, validated."""
    if isinstance(branch, Mapping):
        extra = set(branch) - {"shoulder", "elbow", "wrist"}
        if extra:
            raise ModelError(f"{robot}.configuration", dict(branch),
                             f"unknown keys {sorted(extra)}: valid are shoulder, elbow, wrist")
        try:
            values = (branch["shoulder"], branch["elbow"], branch["wrist"])
        except KeyError as exc:
            raise ModelError(f"{robot}.configuration", dict(branch),
                             f"needs shoulder, elbow and wrist (missing {exc.args[0]})") from None
    else:
        values = tuple(branch)
    for name, value, valid in zip(("shoulder", "elbow", "wrist"), values,
                                  (_SHOULDER, _ELBOW, _WRIST), strict=True):
        if value not in valid:
            raise ModelError(f"{robot}.configuration.{name}", value,
                             f"must be one of {sorted(valid)}")
    return values  # type: ignore[return-value]
