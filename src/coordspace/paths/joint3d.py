r"""Joint paths of 6-axis arms along 3-D tool paths: inverse kinematics by continuation.

:class:`UrdfArmPath` makes an arm from URDF (:class:`~coordspace.robots.urdf.UrdfArm`)
follow a 3-D tool path (:class:`~coordspace.paths.path3d.Path3D`): position p(s) and rotation
R(s) of the TCP in the world frame, s ∈ [0, 1].

**Start.** Either a configuration q0 [rad], from which a damped Newton iteration
(Levenberg–Marquardt) reaches the pose at s = 0, or UR branch flags
(``{"shoulder": ..., "elbow": ..., "wrist": ...}``, see :mod:`coordspace.robots.ur_ik`): the
closed form gives that branch's configuration at the start pose. The arm's frames need not
be the DH frames: the constant transforms A, B with ``tcp_pose(q) = A · ur_fk(q) · B`` (the
arm's base and the URDF's frame conventions) are identified from the arm itself and checked
at random configurations (:func:`dh_frames`).

**Continuation.** On a grid of s (2048 intervals plus the path's breakpoints) each q(s_k)
is found by Newton's method on the 6-D pose error

.. math::

    e(q) = \bigl(p(s) - p(q),\ \log(R(s)\,R(q)^T)\bigr), \qquad
    \Delta q = J(q)^{-1} e(q),

(the rotation error is the rotation vector of R(s) R(q)ᵀ, in the world frame, so that the
world-aligned Jacobian J = [J_p; J_ω] is its derivative) from the predictor
q(s_{k−1}) + θ′ Δs, to 1e-12 m and 1e-12 rad. A step with
‖q_k − q_{k−1}‖∞ > 4 max(‖θ′_{k−1}‖∞, ‖θ′_k‖∞) Δs + 1e-9, or one that the trapezoid rule
½ (θ′_{k−1} + θ′_k) Δs misses by more than a quarter, is a **branch lost**.

**Exact derivatives.** :meth:`UrdfArmPath.evaluate` interpolates q from the grid, refines it
by Newton to full precision and then, with no finite differences,

.. math::

    \theta' = J^{-1} \begin{bmatrix} p' \\ \omega \end{bmatrix}, \qquad
    \theta'' = J^{-1}\Bigl(\begin{bmatrix} p'' \\ \omega' \end{bmatrix}
               - \dot J(\theta, \theta')\,\theta'\Bigr),

ω = (dR/ds) Rᵀ the tool's angular velocity per unit s (world frame) and J̇θ′ the arm's
acceleration bias ``tcp_jdot_qdot(θ, θ′)`` (pinocchio's classical acceleration at θ″ = 0).

**Speed.** For arms from URDF the Newton iterations, θ′ and θ″ of all query points, and the
continuation's steps, run in compiled kernels (:mod:`coordspace.robots.urdf_kinematics`);
each value of s is solved once and looked up after (:class:`~coordspace.paths.memo.PointMemo`).

**Errors**, each naming the robot and s: :class:`~coordspace.robots.ur_ik.PoseUnreachableError`
(an :class:`~coordspace.exceptions.UnreachableError`): Newton finds no configuration for a
pose; :class:`BranchLostError` (a :class:`~coordspace.exceptions.PathError`): the
continuation jumps; :class:`JacobianSingularityError` (a
:class:`~coordspace.exceptions.SingularityError`): the smallest singular value σ_min of J
falls below ``singularity_tolerance`` (the margin, as the planar |sin θ2|);
:class:`~coordspace.exceptions.JointLimitError`: a joint leaves its limits.

**Fewer than six joints.** An arm of 2 joints (a SCARA) follows the tool's x and y, one of 3
its position (:class:`~coordspace.paths.ik3d.TaskArm`): those rows of the pose error and of
J, square; the path's orientation is not followed.

σ_min mixes units (J's linear rows are in m/rad, its angular rows in 1/1), so the tolerance
is a length [m] of TCP motion per radian; for the UR5e it behaves like the wrist's |sin θ5|
times about 0.1 m, or the elbow's |sin θ3| times about 0.4 m.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.optimize import minimize_scalar

from coordspace.exceptions import (
    BranchLostError,
    JacobianSingularityError,
    PathError,
    PoseUnreachableError,
)
from coordspace.paths.ik3d import (
    TASK_ROWS,
    Pose,
    TaskArm,
    compiled_chain,
    dh_frames,
    levenberg_marquardt,
    newton_ik,
    sigma_min,
    tolerances,
)
from coordspace.paths.joint import ArmPath, JointPathSample
from coordspace.paths.joint_limits import bisect
from coordspace.paths.memo import PointMemo
from coordspace.robots.ur_ik import UR5E, URDH, select_branch
from coordspace.robots.urdf_kinematics import continue_poses, evaluate_poses

__all__ = [
    "SINGULARITY_TOLERANCE_3D",
    "BranchLostError",
    "JacobianSingularityError",
    "UrdfArmPath",
    "dh_frames",
    "newton_ik",
]

#: Default smallest admissible σ_min(J) along a path [m].
SINGULARITY_TOLERANCE_3D = 1e-2
#: Intervals of the continuation's grid (the path's breakpoints are added).
_SAMPLES = 2048
_JUMP_FACTOR = 4.0
_JUMP_SLACK = 1e-9
#: UR arms whose DH lengths are known (an arm is matched by its kinematics).
_UR_MODELS = {"ur5e": UR5E}


class UrdfArmPath(ArmPath):
    """A 6-axis arm whose TCP follows a 3-D tool path, by IK continuation.

    Args:
        arm: The arm (a :class:`~coordspace.robots.urdf.UrdfArm`: ``tcp_pose``,
            ``tcp_jacobian``, ``tcp_jdot_qdot``, ``joint_limits``, ``name``).
        path: The tool path (a :class:`~coordspace.paths.path3d.Path3D`: ``evaluate``,
            ``length``, ``breakpoints``, ``corners``), in the world frame.
        start: Initial joint angles q0 [rad], shape (n,), from which Newton reaches the start
            pose; or UR branch flags ``{"shoulder": "left"|"right", "elbow": "up"|"down",
            "wrist": "noflip"|"flip"}`` (the closed form of :mod:`coordspace.robots.ur_ik`).
        singularity_tolerance: Smallest admissible σ_min(J) along the path [m].
        check_limits: Raise :class:`~coordspace.exceptions.JointLimitError` if a joint leaves
            its limits.
        samples: Number of grid intervals of the continuation (the breakpoints are added).
        dh: The DH lengths for branch flags; default the known UR table (``ur5e``) that the arm's
            kinematics match.

    Raises:
        PoseUnreachableError: No configuration reaches the pose at some s (names s).
        BranchLostError: The continuation jumps (names s).
        JacobianSingularityError: σ_min(J) falls below the tolerance (names s and σ_min).
        JointLimitError: ``check_limits`` and a joint leaves its limits (names the s interval).
        PathError: A malformed start, or branch flags for an arm not of the UR form.

    A path keeps the points it has solved (:class:`~coordspace.paths.memo.PointMemo`): do not
    query one path from several threads at once (processes are fine: a pickled path carries
    no memo).
    """

    def __init__(self, arm, path, start: object,
                 singularity_tolerance: float = SINGULARITY_TOLERANCE_3D,
                 check_limits: bool = True, samples: int = _SAMPLES, dh: URDH | None = None):
        self.arm = arm
        n = arm.n_joints
        if n != 6 and n not in TASK_ROWS:
            raise PathError(f"{getattr(arm, 'name', 'robot')}: a tool path needs 6 joints "
                            f"(or 2: x, y; or 3: x, y, z), this arm has {n}")
        self._kin = arm if n == 6 else TaskArm(arm, TASK_ROWS[n])
        self._memo_q, self._memo_eval = PointMemo(n), PointMemo(3 * n)
        self.path = path
        self.singularity_tolerance = float(singularity_tolerance)
        self._samples = int(samples)
        grid = np.unique(np.concatenate((np.linspace(0.0, 1.0, self._samples + 1),
                                         np.asarray(path.breakpoints, dtype=float))))
        self._grid = grid
        q0 = self._start(start, dh)
        self._q, self._dq = self._continue(q0)
        margin, s_at = self.singularity_margin
        if margin < self.singularity_tolerance:
            raise JacobianSingularityError(self._name, s_at, margin, self.singularity_tolerance)
        if check_limits:
            self.check_joint_limits()

    # ------------------------------------------------------------ construction
    @property
    def _name(self) -> str:
        return getattr(self.arm, "name", "robot")

    def _task(self, v6: np.ndarray) -> np.ndarray:
        """The task rows of (N, 6) pose rates (all six for a 6-joint arm)."""
        rows = getattr(self._kin, "task_rows", None)
        return v6 if rows is None else v6[:, rows]

    def _target(self, s: np.ndarray) -> Pose:
        return self.path.evaluate(np.atleast_1d(np.asarray(s, dtype=float)))

    def _unreachable(self, s: float, err: np.ndarray, how: str) -> PoseUnreachableError:
        p = self._target(s).position[0]
        base = np.asarray(getattr(self.arm, "base", np.eye(4)))[:3, 3]
        return PoseUnreachableError(
            self._name, p, float(np.linalg.norm(p - base)),
            f"{how} (residual {np.linalg.norm(err[:3]):.3g} m, {np.linalg.norm(err[3:]):.3g} "
            "rad)", s=s)

    def _start(self, start: object, dh: URDH | None) -> np.ndarray:
        """q at s = 0, from q0 by damped Newton or from branch flags by the closed form."""
        target = self._target(0.0)
        pos, rot = target.position[0], target.rotation[0]
        n = self.arm.n_joints
        if isinstance(start, Mapping) or (isinstance(start, tuple) and start
                                          and all(isinstance(v, str) for v in start)):
            guess = self._branch_start(start, pos, rot, dh)
            how = f"the closed-form solution of branch {_flags(start)} does not converge"
        else:
            try:
                guess = np.asarray(start, dtype=float)
            except (TypeError, ValueError):
                guess = None
            if guess is None or guess.shape != (n,) or not np.all(np.isfinite(guess)):
                raise PathError(f"{self._name}: start must be {n} finite joint angles [rad] or "
                                f"branch flags {{shoulder, elbow, wrist}}, got {start!r}")
            how = "Newton's method from the start configuration finds no configuration"
        q, ok, err = levenberg_marquardt(self._kin, guess, pos, rot)
        if not ok:
            raise self._unreachable(0.0, err, how)
        return q

    def _branch_start(self, flags: object, pos: np.ndarray, rot: np.ndarray,
                      dh: URDH | None) -> np.ndarray:
        if self.arm.n_joints != 6:
            raise PathError(f"{self._name}: branch flags need a 6-axis UR-type arm, this one has "
                            f"{self.arm.n_joints} joints: give start joint angles instead")
        tables = [dh] if dh is not None else list(_UR_MODELS.values())
        for table in tables:  # the arm's kinematics identify its DH table, not its file name
            a, b, residual = dh_frames(self.arm, table)
            if residual <= 1e-9:
                dh = table
                break
        else:
            known = "the given DH lengths" if dh is not None else f"{sorted(_UR_MODELS)}"
            raise PathError(f"{self._name}: branch flags need an arm of the UR DH form "
                            f"({known}); its kinematics differ from it by {residual:.3g}: "
                            "give start joint angles instead (or dh=URDH(...))")
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rot, pos
        try:
            return select_branch(dh, np.linalg.solve(a, pose) @ np.linalg.inv(b), flags,
                                 robot=self._name)
        except PoseUnreachableError as exc:
            base = np.asarray(getattr(self.arm, "base", np.eye(4)))[:3, 3]
            raise PoseUnreachableError(self._name, pos, float(np.linalg.norm(pos - base)),
                                       exc.reason, s=0.0) from None

    def _continue(self, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """q and θ′ on the grid, by Newton from the predictor at each step."""
        arm, grid = self._kin, self._grid
        target = self._target(grid)
        twist = np.concatenate((target.first, target.omega), axis=1)
        before = self._target(np.maximum(np.nextafter(grid, -np.inf), 0.0))
        twist_left = np.concatenate((before.first, before.omega), axis=1)  # left-hand limits
        qs = np.empty((len(grid), arm.n_joints))
        qs[0] = q0
        dq_prev = self._rates(q0[None], twist[:1], grid[:1])[0]
        compiled = compiled_chain(arm)
        k = 1
        while k < len(grid):
            if compiled is not None:  # compiled steps up to the first one that needs Python
                k = continue_poses(*compiled, k, qs, dq_prev,
                                   (target.position, target.rotation, twist, twist_left), grid,
                                   tolerances(), (_JUMP_FACTOR, _JUMP_SLACK))
                if k < 0:
                    break
            dq_prev = self._step(k, qs, dq_prev, target, twist[k], twist_left[k])
            k += 1
        return qs, self._rates(qs, twist, grid)

    def _step(self, k: int, qs: np.ndarray, dq_prev: np.ndarray, target: Pose,
              twist: np.ndarray, twist_left: np.ndarray) -> np.ndarray:
        """One continuation step (damped Newton where Newton fails); qs[k] set, θ′_k returned."""
        arm, grid = self._kin, self._grid
        ds = grid[k] - grid[k - 1]
        pos, rot = target.position[k:k + 1], target.rotation[k:k + 1]
        q, ok, _ = newton_ik(arm, (qs[k - 1] + dq_prev * ds)[None], pos, rot)
        if not ok[0]:
            q_lm, ok_lm, err = levenberg_marquardt(arm, qs[k - 1], pos[0], rot[0])
            if not ok_lm:
                sig = float(sigma_min(self._kin, qs[k - 1:k])[0])
                raise self._unreachable(
                    float(grid[k]), err, "the continuation finds no configuration (at "
                    f"s = {grid[k - 1]:.6g} the smallest singular value of the Jacobian "
                    f"was {sig:.3g})")
            q = q_lm[None]
        both = self._rates(np.vstack((q, q)), np.vstack((twist, twist_left)),
                           grid[k:k + 1].repeat(2))
        self._check_step(k, qs[k - 1], q[0], dq_prev, both[1])
        qs[k] = q[0]
        return both[0]

    def _check_step(self, k: int, q_prev: np.ndarray, q: np.ndarray, d_prev: np.ndarray,
                    d_left: np.ndarray) -> None:
        """Raise :class:`BranchLostError` if the step from s_{k−1} to s_k is not the path's.

        Two tests, with θ′ at both ends of the step (from within the step's piece): the step
        may not exceed 4 max(‖θ′_{k−1}‖∞, ‖θ′_k‖∞) Δs, and it must agree with the
        trapezoid rule ½ (θ′_{k−1} + θ′_k) Δs to a quarter of its size (its error is
        O(Δs³) where the grid resolves θ; a jump onto another branch, or a turn of the path
        faster than the grid, fails it). Both with a slack of 1e-9 rad.
        """
        ds = self._grid[k] - self._grid[k - 1]
        step = q - q_prev
        size = float(np.abs(step).max())
        bound = _JUMP_FACTOR * max(np.abs(d_prev).max(), np.abs(d_left).max()) * ds \
            + _JUMP_SLACK
        trapezoid = 0.5 * (d_prev + d_left) * ds
        mismatch = float(np.abs(step - trapezoid).max())
        if size > bound or mismatch > 0.25 * max(size, np.abs(trapezoid).max()) + _JUMP_SLACK:
            self._raise_if_singular(np.vstack((q_prev, q)), self._grid[k - 1:k + 1])
            raise BranchLostError(self._name, float(self._grid[k]), size,
                                  float(np.abs(trapezoid).max()))

    def _rates(self, q: np.ndarray, twist: np.ndarray, s: np.ndarray) -> np.ndarray:
        """θ′ = J⁻¹ [p′; ω] at configurations (N, n); a singular J raises the singularity."""
        try:
            jac = self._kin.tcp_jacobian(q)
            return np.linalg.solve(jac, self._task(twist)[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            self._raise_if_singular(q, s)
            raise

    def _raise_if_singular(self, q: np.ndarray, s: np.ndarray) -> None:
        sig = sigma_min(self._kin, q)
        k = int(np.argmin(sig))
        if sig[k] < self.singularity_tolerance:
            raise JacobianSingularityError(self._name, float(s[k]), float(sig[k]),
                                           self.singularity_tolerance)

    # ------------------------------------------------------------ ArmPath
    @property
    def breakpoints(self) -> np.ndarray:
        """s at the junctions of the path's pieces (and orientation knots)."""
        return np.asarray(self.path.breakpoints, dtype=float)

    @property
    def corners(self) -> np.ndarray:
        """s at the path's corners (where θ′ jumps)."""
        return np.asarray(self.path.corners, dtype=float)

    @property
    def grid(self) -> np.ndarray:
        """The continuation's grid of s, (M,)."""
        return self._grid.copy()

    @property
    def singularity_margins(self) -> np.ndarray:
        """σ_min(J) [m] at each point of :attr:`grid`, (M,)."""
        cached = getattr(self, "_sigma_cache", None)
        if cached is None:
            cached = self._sigma_cache = sigma_min(self._kin, self._q)
        return cached.copy()

    @property
    def singularity_margin(self) -> tuple[float, float]:
        """The smallest σ_min(J) [m] along the path and the s where it occurs.

        The grid's least value, refined by a bounded scalar minimisation over its two
        neighbouring grid intervals.
        """
        cached = getattr(self, "_margin_cache", None)
        if cached is None:
            sig = self.singularity_margins
            k = int(np.argmin(sig))
            lo, hi = self._grid[max(k - 1, 0)], self._grid[min(k + 1, len(self._grid) - 1)]
            best = (float(sig[k]), float(self._grid[k]))
            if hi > lo:
                res = minimize_scalar(lambda s: float(sigma_min(self._kin, self._refine(
                    np.array([s]))[None, 0])[0]), bounds=(lo, hi), method="bounded",
                    options={"xatol": 1e-10})
                if res.success and res.fun < best[0]:
                    best = (float(res.fun), float(res.x))
            cached = self._margin_cache = best
        return cached

    def _guess(self, s1: np.ndarray) -> np.ndarray:
        """q(s) interpolated linearly from the continuation's grid, (N, n)."""
        return np.stack([np.interp(s1, self._grid, self._q[:, j])
                         for j in range(self._q.shape[1])], axis=1)

    def _refine(self, s1: np.ndarray, target: Pose | None = None) -> np.ndarray:
        """q(s) to full precision: interpolated from the grid, then Newton (N, n)."""
        target = self._target(s1) if target is None else target
        q, ok, err = newton_ik(self._kin, self._guess(s1), target.position, target.rotation)
        if not np.all(ok):
            self._raise_unconverged(s1, ok, err)
        return q

    def _raise_unconverged(self, s1: np.ndarray, ok: np.ndarray, err: np.ndarray) -> None:
        i = int(np.flatnonzero(~ok)[0])
        raise self._unreachable(float(s1[i]), err[i], "Newton's method from the "
                                "continuation's grid does not converge")

    @staticmethod
    def _parameters(s: np.ndarray) -> tuple[np.ndarray, bool]:
        s_arr = np.asarray(s, dtype=float)
        s1 = np.atleast_1d(s_arr)
        bad = ~((s1 >= 0) & (s1 <= 1))
        if np.any(bad):
            raise PathError(f"s must lie in [0, 1], got {s1[bad][0]!r}")
        return s1, s_arr.ndim == 0

    def q(self, s: np.ndarray) -> np.ndarray:
        """θ(s) [rad], shape (N, n) or (n,): :meth:`evaluate`'s θ without θ′ and θ″.

        Each value of s is solved once; later calls look it up (:class:`PointMemo`).
        """
        s1, scalar = self._parameters(s)
        q = self._memo_q.get(s1, self._refine)
        return q[0] if scalar else q

    def evaluate(self, s: np.ndarray) -> JointPathSample:
        """θ(s), θ'(s), θ''(s) [rad], exact; shapes (N, n) or (n,) for scalar ``s``.

        θ to 1e-12 m and 1e-12 rad of the path's pose, θ′ and θ″ from the path's exact
        derivatives (see the module docstring). Each value of s is solved once; later calls
        look it up (:class:`PointMemo`).
        """
        s1, scalar = self._parameters(s)
        n = self.arm.n_joints
        rows = self._memo_eval.get(s1, self._solve)
        q, dq, ddq = rows[:, :n], rows[:, n:2 * n], rows[:, 2 * n:]
        if scalar:
            return JointPathSample(q[0], dq[0], ddq[0])
        return JointPathSample(q, dq, ddq)

    def _solve(self, s1: np.ndarray) -> np.ndarray:
        """Rows (θ, θ′, θ″) (N, 3n) at s1 (N,), and θ into the memo of :meth:`q`."""
        g = self._target(s1)
        first = np.concatenate((g.first, g.omega), axis=1)
        second = np.concatenate((g.second, g.omega_dot), axis=1)
        compiled = compiled_chain(self._kin)
        if compiled is not None:
            sol = evaluate_poses(*compiled, self._guess(s1), g.position, g.rotation, first,
                                 second, tolerances())
            if not np.all(sol.converged):
                self._raise_unconverged(s1, sol.converged, sol.error[:, compiled[2]])
            if not np.all(sol.regular):
                raise np.linalg.LinAlgError("Singular matrix")
            q, dq, ddq = sol.q, sol.dq, sol.ddq
        else:
            q = self._refine(s1, g)
            jac = self._kin.tcp_jacobian(q)
            dq = np.linalg.solve(jac, self._task(first)[:, :, None])[:, :, 0]
            rhs = self._task(second) - self._kin.tcp_jdot_qdot(q, dq)
            ddq = np.linalg.solve(jac, rhs[:, :, None])[:, :, 0]
        self._memo_q.put(s1, q)
        return np.hstack((q, dq, ddq))

    def points(self, s: np.ndarray) -> np.ndarray:
        """World end points of the arm's capsules along the path [m], (N, C, 2, 3).

        Each distinct s of the call is computed once (grids of cells repeat their corners).
        """
        s1, scalar = self._parameters(s)
        distinct, inverse = np.unique(s1, return_inverse=True)
        if len(distinct) == len(s1):
            out = self.arm.capsule_points(self.q(s1))
        else:
            out = self.arm.capsule_points(self.q(distinct))[inverse.ravel()]
        return out[0] if scalar else out

    def joint_rate_bounds(self) -> np.ndarray:
        """max over s of |θ′_j(s)| [rad], per joint, (n,).

        The largest |θ′_j| lies at a grid point, at the left-hand limit before a grid point
        (θ′ may jump at a breakpoint) or at an interior root of θ″_j; those roots are located
        by bisection on every sign change of θ″_j between grid points, as
        :func:`coordspace.paths.joint_limits.extremum_grid` locates those of θ′_j (as far as
        the grid resolves sign changes).
        """
        cached = getattr(self, "_rate_cache", None)
        if cached is not None:
            return cached.copy()
        grid = self._grid
        right = self.evaluate(grid)
        left = self.evaluate(np.maximum(np.nextafter(grid[1:], -np.inf), 0.0))
        best = np.maximum(np.abs(right.dq).max(axis=0), np.abs(left.dq).max(axis=0))
        d2, d2_left = right.ddq[:-1], left.ddq
        noise = 1e-9 * np.maximum(np.abs(right.ddq).max(axis=0), 1e-300)
        sign = np.where(np.abs(d2) <= noise, 0.0, np.sign(d2))
        sign_left = np.where(np.abs(d2_left) <= noise, 0.0, np.sign(d2_left))
        interval, joint = np.nonzero(sign * sign_left < 0)
        if len(interval):

            def curvature(x: np.ndarray, k: np.ndarray) -> np.ndarray:
                return self.evaluate(x).ddq[np.arange(len(k)), joint[k]]

            roots = bisect(curvature, grid[interval], grid[interval + 1],
                           d2[interval, joint], d2_left[interval, joint], xtol=1e-12)
            at = np.abs(self.evaluate(roots).dq[np.arange(len(roots)), joint])
            np.maximum.at(best, joint, at)
        self._rate_cache = best
        return best.copy()

    def point_speed_bound(self) -> float:
        r"""A safe upper bound L of the speed of any capsule point (and the TCP) per unit s [m].

        A point x of a capsule fixed to joint k's body moves at
        :math:`\sum_{j \le k} \theta_j'\,\hat z_j \times (x - o_j)`, so
        :math:`|x'| \le \sum_{j \le k} |\theta_j'|_{\max}\, |x - o_j|`, o_j a point on joint
        j's axis (its frame origin). Configuration-free, by the triangle inequality along the
        chain, :math:`|x - o_j| \le \sum_{i=j+1}^{k} \ell_i + \rho`, ℓ_i the (fixed) distance
        from joint i−1's origin to joint i's and ρ the largest distance of the capsule's
        surface from joint k's origin (its farther segment end plus its radius).
        |θ′_j|max is :meth:`joint_rate_bounds`. The TCP moves at exactly the path length.
        """
        model = self.arm.model
        rates = self.joint_rate_bounds()
        hops = np.array([np.linalg.norm(model.jointPlacements[i].translation)
                         for i in range(1, model.njoints)])  # ℓ_i: joint i-1 → i, i = 1..n
        best = float(self.path.length)
        for cap in self.arm.capsules:
            frame = model.frames[model.getFrameId(cap.frame)]
            k = frame.parentJoint  # 1-based; 0: fixed to the base
            if k == 0:
                continue
            ends = [frame.placement.act(np.asarray(p, dtype=float)) for p in (cap.a, cap.b)]
            rho = max(float(np.linalg.norm(e)) for e in ends) + cap.radius
            # |x - o_j| ≤ ℓ_{j+1} + ... + ℓ_k + ρ, joints j = 1..k (hops[i-1] = ℓ_i)
            reach = np.array([hops[j:k].sum() for j in range(1, k + 1)]) + rho
            best = max(best, float(rates[:k] @ reach))
        return best


def _flags(start: object) -> str:
    if isinstance(start, Mapping):
        return "/".join(str(start.get(k)) for k in ("shoulder", "elbow", "wrist"))
    return "/".join(str(v) for v in start)
