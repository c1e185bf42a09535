"""TOPP-RA reachability time scaling, against toppra 0.6.10 and an LP solver (HiGHS)."""

from __future__ import annotations

import dataclasses
from unittest import mock

import numpy as np
import pytest
import toppra.algorithm.reachabilitybased.reachability_algorithm as toppra_ra
from scipy import sparse
from scipy.optimize import linprog
from toppra.algorithm import TOPPRA
from toppra.constraint import JointTorqueConstraint, LinearConstraint
from toppra.interpolator import AbstractGeometricPath

from coordspace.curves import CoordinationCurve
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.timing.constraints import LinearConstraints, linear_constraints
from coordspace.timing.reachability import solve_reachability
from coordspace.timing.solution import InfeasibleError, stage_times
from coordspace.timing.system import CoupledSystem

SCHEMES = ("interpolation", "collocation")
TOPPRA_SCHEME = {"interpolation": 1, "collocation": 0}


# ------------------------------------------------------------------ problems
@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


def variant(scenario, torque_scale=(1.0, 1.0), gravity=0.0, rng=None):
    """The scenario without viscous friction, torque limits scaled (randomly with rng)."""
    robots = []
    for task in scenario.robots:
        arm = task.arm
        limits = []
        for lower, upper in zip(arm.torque_lower, arm.torque_upper, strict=True):
            lo_f, hi_f = torque_scale if rng is None else rng.uniform(0.4, 2.5, 2)
            limits.append((lower * lo_f, upper * hi_f))
        arm = dataclasses.replace(arm, viscous_friction=None, torque_limits=tuple(limits),
                                  gravity=gravity)
        robots.append(dataclasses.replace(task, arm=arm))
    return dataclasses.replace(scenario, robots=tuple(robots), gravity=gravity)


def random_curve(rng):
    if rng.uniform() < 0.5:
        power = rng.choice([1.0, rng.uniform(2.0, 3.5)])  # f'' finite on [0, 1]
        return CoordinationCurve.from_expression(f"s1**{power:.4f}")
    inner = np.sort(rng.uniform(0.05, 0.95, (rng.integers(1, 4), 2)), axis=0)
    return CoordinationCurve.from_spline(np.vstack(([0.0, 0.0], inner, [1.0, 1.0])))


def random_grid(rng, n):
    if rng.uniform() < 0.5:
        return np.linspace(0.0, 1.0, n)
    steps = rng.uniform(0.3, 1.0, n - 1)
    sigma = np.concatenate(([0.0], np.cumsum(steps) / steps.sum()))
    sigma[-1] = 1.0
    return sigma


def problem(scenario, curve, sigma):
    system = CoupledSystem(scenario, curve)
    sample = system.evaluate(sigma)
    return system, sample, linear_constraints(sample, system.limits)


# ------------------------------------------------------------------ toppra oracle
class _SystemPath(AbstractGeometricPath):
    """q(σ) of both robots, then L_r s_r(σ) for the path-speed limits as two more 'joints'."""

    def __init__(self, system):
        self.system = system
        self.length = system.limits.path_length

    def __call__(self, ss, order=0):
        smp = self.system.evaluate(np.atleast_1d(np.asarray(ss, dtype=float)))
        q, s = ((smp.q, smp.s), (smp.dq, smp.ds), (smp.ddq, smp.dds))[order]
        out = np.hstack((q, s * self.length))
        return out[0] if np.ndim(ss) == 0 else out

    @property
    def dof(self):
        return sum(self.system.n_joints) + 2

    @property
    def path_interval(self):
        return np.array([0.0, 1.0])


class _VelocityLimits(LinearConstraint):
    """toppra's JointVelocityConstraint in float64.

    toppra 0.6.10 computes that one's bound in single precision (``cdef float sdmax`` in
    ``_CythonUtils.pyx``, relative errors up to 1e-7) and caps σ̇ at 100.
    """

    def __init__(self, vlim):
        super().__init__()
        self.vlim = np.asarray(vlim, dtype=float)
        self.dof = len(self.vlim)

    def compute_constraint_params(self, path, gridpoints):
        dq = path(gridpoints, 1)
        with np.errstate(divide="ignore"):
            ratio = np.where(dq > 0, self.vlim[:, 1] / dq,
                             np.where(dq < 0, self.vlim[:, 0] / dq, np.inf))
        xbound = np.column_stack((np.zeros(len(gridpoints)), ratio.min(axis=1) ** 2))
        return None, None, None, None, None, None, xbound


def toppra_solve(system, sigma, scheme, sd_start=0.0, sd_end=0.0):
    """toppra's x = σ̇² (as shipped, and with its forward-pass shrink made negligible) and K."""
    arms, (n1, n2) = system.arms, system.n_joints
    lim = system.limits

    def inv_dyn(q, v, a):
        return np.concatenate((arms[0].inverse_dynamics(q[:n1], v[:n1], a[:n1]),
                               arms[1].inverse_dynamics(q[n1:n1 + n2], v[n1:n1 + n2],
                                                        a[n1:n1 + n2]), [0.0, 0.0]))

    tau = np.vstack((np.column_stack((lim.torque_lower, lim.torque_upper)), [[-1e9, 1e9]] * 2))
    vel = np.vstack((np.column_stack((lim.velocity_lower, lim.velocity_upper)),
                     np.column_stack((-lim.path_speed, lim.path_speed))))
    constraints = [JointTorqueConstraint(inv_dyn, tau, np.zeros(len(tau)),
                                         discretization_scheme=TOPPRA_SCHEME[scheme]),
                   _VelocityLimits(vel)]
    instance = TOPPRA(constraints, _SystemPath(system), gridpoints=sigma, solver_wrapper="seidel")
    _, sd, _, K = instance.compute_parameterization(sd_start, sd_end, return_data=True)
    # toppra lowers each x_{i+1} by min(1e-8, 1e-4 x) against solver round-off
    # (reachability_algorithm.py, constant TINY): the same run with 1e-13 instead
    with mock.patch.object(toppra_ra, "TINY", 1e-13):
        _, sd_exact, _, _ = instance.compute_parameterization(sd_start, sd_end, return_data=True)
    return sd**2, sd_exact**2, K


def duration(sigma, x):
    return float(stage_times(sigma, x)[-1])


AGREEMENT = {}  # measured, printed at the end of the module with -s


def check_against_toppra(system, lc, sigma, scheme, x_start=0.0, x_end=0.0):
    x_stock, x_exact, K = toppra_solve(system, sigma, scheme, np.sqrt(x_start), np.sqrt(x_end))
    assert np.all(np.isfinite(x_stock)) and np.all(np.isfinite(x_exact))
    sol = solve_reachability(lc, x_start=x_start, x_end=x_end, scheme=scheme)
    scale = max(1.0, float(np.max(sol.x)))
    np.testing.assert_allclose(sol.controllable, K, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(sol.x, x_exact, rtol=0, atol=1e-9 * scale)
    assert abs(sol.duration - duration(sigma, x_exact)) <= 1e-10
    d_stock = abs(sol.duration - duration(sigma, x_stock))
    assert d_stock <= 1e-7
    assert np.max(np.abs(sol.x - x_stock)) <= 1e-5 * scale
    for key, value in (("dT stock", d_stock), ("dx stock", np.max(np.abs(sol.x - x_stock))),
                       ("dT", abs(sol.duration - duration(sigma, x_exact))),
                       ("dx", np.max(np.abs(sol.x - x_exact)))):
        AGREEMENT[key] = max(AGREEMENT.get(key, 0.0), float(value))
    return sol


@pytest.mark.parametrize("scheme", SCHEMES)
def test_matches_toppra_on_demo(demo, scheme):
    sigma = np.linspace(0.0, 1.0, 1000)
    system, _, lc = problem(variant(demo), CoordinationCurve.from_expression("s1**2"), sigma)
    sol = check_against_toppra(system, lc, sigma, scheme)
    assert sol.method == "reachability" and sol.info.scheme == scheme
    assert 0.4 < sol.duration < 0.6


@pytest.mark.parametrize("seed", range(5))
def test_matches_toppra_on_random_problems(demo, seed):
    rng = np.random.default_rng(seed)
    scenario = variant(demo, rng=rng, gravity=float(rng.choice([0.0, rng.uniform(0.0, 6.0)])))
    sigma = random_grid(rng, int(rng.integers(150, 400)))
    system, _, lc = problem(scenario, random_curve(rng), sigma)
    for scheme in SCHEMES:
        rest = solve_reachability(lc, scheme=scheme)
        # moving starts and ends: a fraction of what is controllable there
        x_start = rng.choice([0.0, rng.uniform(0.1, 0.9) * rest.controllable[0, 1]])
        x_end = rng.choice([0.0, rng.uniform(0.1, 0.9) * rest.max_velocity[-1]])
        check_against_toppra(system, lc, sigma, scheme, x_start, x_end)


def test_zz_report_toppra_agreement():
    print("\nagreement with toppra 0.6.10:", {k: f"{v:.3g}" for k, v in AGREEMENT.items()})


# ------------------------------------------------------------------ LP oracle
def lp_profile(lc, scheme, x_start=0.0, x_end=0.0):
    """max Σ x_i over the discretised problem's polytope in (x, u), by HiGHS."""
    sigma, n = lc.sigma, len(lc.sigma)
    delta = np.diff(sigma)
    eq = sparse.lil_matrix((n + 1, 2 * n - 1))
    for i in range(n - 1):
        eq[i, i + 1], eq[i, i], eq[i, n + i] = 1.0, -1.0, -2.0 * delta[i]
    eq[n - 1, 0] = eq[n, n - 1] = 1.0
    b_eq = np.zeros(n + 1)
    b_eq[n - 1], b_eq[n] = x_start, x_end
    rows, rhs = [], []
    for i in range(n - 1):
        for knot in (i, i + 1) if scheme == "interpolation" else (i,):
            for k in range(lc.A.shape[1]):
                for sign, bound in ((1.0, lc.upper[knot, k]), (-1.0, lc.lower[knot, k])):
                    if np.isfinite(bound):
                        row = np.zeros(2 * n - 1)
                        row[n + i], row[knot] = sign * lc.A[knot, k], sign * lc.B[knot, k]
                        rows.append(row)
                        rhs.append(sign * (bound - lc.C[knot, k]))
    bounds = [(0.0, xm if np.isfinite(xm) else None) for xm in lc.x_max] + [(None, None)] * (n - 1)
    cost = np.concatenate((-np.ones(n), np.zeros(n - 1)))
    res = linprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=eq.tocsr(), b_eq=b_eq,
                  bounds=bounds, method="highs")
    assert res.status == 0, res.message
    return res.x[:n]


@pytest.mark.parametrize("seed", range(4))
def test_profile_is_the_pointwise_maximum(demo, seed):
    # TOPP-RA's greedy profile dominates every feasible profile of the discretised problem
    # (Pham & Pham 2018), so it is the maximiser of Σ x_i over that polytope
    rng = np.random.default_rng(100 + seed)
    scenario = variant(demo, rng=rng, gravity=float(rng.uniform(0.0, 6.0)))
    sigma = random_grid(rng, 90)
    _, _, lc = problem(scenario, random_curve(rng), sigma)
    for scheme in SCHEMES:
        sol = solve_reachability(lc, scheme=scheme)
        np.testing.assert_allclose(sol.x, lp_profile(lc, scheme), rtol=0,
                                   atol=1e-7 * max(1.0, sol.x.max()))


# ------------------------------------------------------------------ properties
def assert_rows_hold(lc, sol, scheme, rtol=1e-9):
    stage_knots = [(slice(0, -1), sol.x[:-1])]
    if scheme == "interpolation":
        stage_knots.append((slice(1, None), sol.x[1:]))
    for knots, x in stage_knots:
        value = lc.A[knots] * sol.u[:, None] + lc.B[knots] * x[:, None] + lc.C[knots]
        scale = (np.abs(lc.A[knots] * sol.u[:, None]) + np.abs(lc.B[knots] * x[:, None])
                 + np.abs(lc.C[knots]))
        for bound, excess in ((lc.upper[knots], value - lc.upper[knots]),
                              (lc.lower[knots], lc.lower[knots] - value)):
            finite = np.isfinite(bound)
            tol = rtol * (np.abs(bound) + scale)
            assert np.all(excess[finite] <= tol[finite]), float(np.max(excess[finite]))
    assert np.all(sol.x >= 0)
    assert np.all(sol.x <= lc.x_max * (1 + rtol))
    np.testing.assert_allclose(np.diff(sol.x), 2 * np.diff(lc.sigma) * sol.u, rtol=1e-12,
                               atol=1e-12 * sol.x.max())


@pytest.mark.parametrize("seed", range(6))
def test_every_constraint_holds_at_the_knots(demo, seed):
    rng = np.random.default_rng(200 + seed)
    scenario = variant(demo, rng=rng, gravity=float(rng.choice([0.0, rng.uniform(0.0, 8.0)])))
    sigma = random_grid(rng, int(rng.integers(50, 2000)))
    _, _, lc = problem(scenario, random_curve(rng), sigma)
    for scheme in SCHEMES:
        sol = solve_reachability(lc, scheme=scheme)
        assert_rows_hold(lc, sol, scheme)


@pytest.mark.parametrize("scheme", SCHEMES)
def test_duration_decreases_as_torque_limits_grow(demo, scheme):
    sigma = np.linspace(0.0, 1.0, 400)
    curve = CoordinationCurve.from_expression("s1**2")
    previous = None
    for factor in (0.3, 0.5, 0.8, 1.0, 1.5, 3.0, 10.0):
        _, _, lc = problem(variant(demo, (factor, factor), gravity=2.0), curve, sigma)
        sol = solve_reachability(lc, scheme=scheme)
        if previous is not None:
            assert sol.duration <= previous.duration * (1 + 1e-12)
            assert np.all(sol.x >= previous.x * (1 - 1e-12) - 1e-12)  # pointwise, too
        previous = sol


@pytest.mark.parametrize("scheme", SCHEMES)
def test_solution_stays_in_the_controllable_sets(demo, scheme):
    sigma = np.linspace(0.0, 1.0, 500)
    _, _, lc = problem(variant(demo, (0.7, 1.3)), CoordinationCurve.from_expression("s1**2"),
                       sigma)
    sol = solve_reachability(lc, scheme=scheme)
    lo, hi = sol.controllable.T
    assert np.all(lo <= hi)
    assert np.all(sol.x >= lo) and np.all(sol.x <= hi)
    assert sol.x[0] == 0.0 and sol.x[-1] == 0.0  # rest to rest
    assert np.all(sol.x[1:-1] > 0)
    assert np.all(hi[:-1] <= sol.max_velocity[:-1] * (1 + 1e-12))  # K_i inside the MVC
    assert np.all(sol.max_velocity <= lc.x_max)
    assert sol.duration == pytest.approx(sol.t[-1])


def test_start_and_end_speeds_are_kept(demo):
    sigma = np.linspace(0.0, 1.0, 300)
    _, _, lc = problem(variant(demo), CoordinationCurve.diagonal(), sigma)
    rest = solve_reachability(lc)
    x_start, x_end = 0.5 * rest.controllable[0, 1], 0.3 * rest.max_velocity[-1]
    sol = solve_reachability(lc, x_start=x_start, x_end=x_end)
    assert sol.x[0] == x_start and sol.x[-1] == pytest.approx(x_end, rel=1e-12)
    assert sol.duration < rest.duration
    assert_rows_hold(lc, sol, "interpolation")


def test_zero_inertia_knot_bounds_x_alone(demo):
    # on s2 = s1**2, ds2/dσ = 0 at σ = 0: robot 2's rows there have A = 0 exactly
    sigma = np.linspace(0.0, 1.0, 200)
    _, _, lc = problem(variant(demo), CoordinationCurve.from_expression("s1**2"), sigma)
    assert np.all(lc.A[0, 2:4] == 0.0) and np.all(lc.B[0, 2:4] != 0.0)
    sol = solve_reachability(lc)
    b, c = lc.B[0, 2:4], lc.C[0, 2:4]
    x_alone = np.min(np.where(b > 0, (lc.upper[0, 2:4] - c) / b, (lc.lower[0, 2:4] - c) / b))
    assert sol.max_velocity[0] <= x_alone * (1 + 1e-12)
    assert_rows_hold(lc, sol, "interpolation")


def test_stop_inside_the_curve_and_unbounded_rows(demo):
    sigma = np.linspace(0.0, 1.0, 301)
    _, _, lc = problem(variant(demo), CoordinationCurve.from_expression("s1**2"), sigma)
    base = solve_reachability(lc)
    # a stop at σ = 0.5 (x_max = 0, as at a corner) splits the motion in two rest-to-rest ones
    x_max = lc.x_max.copy()
    x_max[150] = 0.0
    stopped = solve_reachability(dataclasses.replace(lc, x_max=x_max))
    assert stopped.x[150] == 0.0 and stopped.duration > base.duration
    first = solve_reachability(_restrict(lc, slice(0, 151)))
    second = solve_reachability(_restrict(lc, slice(150, None)))
    assert stopped.duration == pytest.approx(first.duration + second.duration, rel=1e-12)
    # a row with both bounds infinite (whatever its coefficients) and x_max = inf change nothing
    rng = np.random.default_rng(7)
    extra = [np.hstack((getattr(lc, k), rng.normal(size=(len(sigma), 1)))) for k in "ABC"]
    wide = dataclasses.replace(
        lc, A=extra[0], B=extra[1], C=extra[2],
        lower=np.hstack((lc.lower, np.full((len(sigma), 1), -np.inf))),
        upper=np.hstack((lc.upper, np.full((len(sigma), 1), np.inf))), names=(*lc.names, "none"))
    np.testing.assert_array_equal(solve_reachability(wide).x, base.x)
    free = solve_reachability(dataclasses.replace(lc, x_max=np.full(len(sigma), np.inf)))
    assert free.duration <= base.duration
    assert_rows_hold(lc, free, "interpolation")


def _restrict(lc, part):
    return LinearConstraints(lc.sigma[part], lc.A[part], lc.B[part], lc.C[part], lc.lower[part],
                             lc.upper[part], lc.x_max[part], lc.names, lc.nonlinear)


# ------------------------------------------------------------------ failures
def test_start_speed_too_high_is_infeasible(demo):
    sigma = np.linspace(0.0, 1.0, 200)
    _, sample, lc = problem(variant(demo), CoordinationCurve.from_expression("s1**2"), sigma)
    top = solve_reachability(lc).controllable[0, 1]
    solve_reachability(lc, x_start=top)  # the largest controllable start is fine
    with pytest.raises(InfeasibleError) as info:
        solve_reachability(lc, x_start=1.01 * top + 1.0, s=sample.s)
    err = info.value
    assert err.sigma == 0.0 and err.s1 == 0.0 and err.s2 == 0.0
    assert "x_start" in str(err)
    assert err.constraint in (*lc.names, "velocity limit", "controllable set", "σ̇² ≥ 0")


def test_gravity_beyond_the_torque_limits_is_infeasible(demo):
    # a vertical-plane arm that cannot hold itself up: gravity torques over the limits
    sigma = np.linspace(0.0, 1.0, 200)
    scenario = variant(demo, (0.02, 0.02), gravity=9.81)
    _, sample, lc = problem(scenario, CoordinationCurve.from_expression("s1**2"), sigma)
    assert np.any(np.abs(lc.C) > lc.upper)
    with pytest.raises(InfeasibleError) as info:
        solve_reachability(lc, s=sample.s)
    err = info.value
    assert err.constraint in lc.names and err.constraint.startswith("torque of joint")
    k = int(np.searchsorted(sigma, err.sigma))
    assert sigma[k] == err.sigma
    assert (err.s1, err.s2) == tuple(sample.s[k])
    assert err.constraint in str(err)
    with pytest.raises(InfeasibleError) as without_s:
        solve_reachability(lc)
    assert np.isnan(without_s.value.s1) and without_s.value.sigma == err.sigma


def test_crossed_bounds_name_their_row(demo):
    sigma = np.linspace(0.0, 1.0, 100)
    _, _, lc = problem(variant(demo), CoordinationCurve.from_expression("s1**2"), sigma)
    lower, upper = lc.lower.copy(), lc.upper.copy()
    lower[60, 1], upper[60, 1] = 1.0, -1.0
    for scheme in SCHEMES:
        with pytest.raises(InfeasibleError) as info:
            solve_reachability(dataclasses.replace(lc, lower=lower, upper=upper), scheme=scheme)
        assert info.value.constraint == lc.names[1]
        assert info.value.sigma in (sigma[59], sigma[60])


def test_bad_arguments(demo):
    sigma = np.linspace(0.0, 1.0, 50)
    _, _, lc = problem(variant(demo), CoordinationCurve.diagonal(), sigma)
    with pytest.raises(ModelError, match="scheme"):
        solve_reachability(lc, scheme="trapezoid")
    with pytest.raises(ModelError, match="x_start"):
        solve_reachability(lc, x_start=-1.0)
    with pytest.raises(ModelError, match="viscous"):
        solve_reachability(dataclasses.replace(lc, nonlinear="viscous friction"))
    with pytest.raises(ModelError, match="increasing"):
        solve_reachability(dataclasses.replace(lc, sigma=lc.sigma[::-1].copy()))
    with pytest.raises(InfeasibleError, match="x_end"):
        solve_reachability(lc, x_end=2 * lc.x_max[-1])


def test_stage_at_rest_at_both_ends_is_infeasible(demo):
    # constant σ̈ cannot cross a stage with σ̇ = 0 at both ends (toppra returns T = inf)
    _, sample, lc = problem(variant(demo), CoordinationCurve.diagonal(), np.array([0.0, 1.0]))
    with pytest.raises(InfeasibleError, match="both ends") as info:
        solve_reachability(lc, s=sample.s)
    assert info.value.sigma == 0.0
    assert solve_reachability(lc, x_end=0.5 * lc.x_max[-1]).duration > 0
    sigma = np.linspace(0.0, 1.0, 20)
    _, _, lc = problem(variant(demo), CoordinationCurve.diagonal(), sigma)
    x_max = lc.x_max.copy()
    x_max[[5, 6]] = 0.0
    with pytest.raises(InfeasibleError, match="both ends") as info:
        solve_reachability(dataclasses.replace(lc, x_max=x_max))
    assert info.value.sigma == sigma[5]
