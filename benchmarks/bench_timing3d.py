"""3-D time-scaling benchmark: our TOPP-RA against toppra 0.6.10 on two UR5e arms (12 joints).

The example ``examples/two_ur5e.yaml`` along the straight coordination curve s2 = s1 (both
robots move together; whether it collides does not matter for timing), N = 100, 1000, 5000
knots. Both methods solve the same discretised problem on the same knots (the interpolation
scheme, rest to rest):

* torques of the 12 joints within the URDF's effort limits (pinocchio RNEA, both arms);
* joint velocity limits (the URDF's);
* the tool's path-speed limit of each robot (``path_speed_limit``, 1 m/s): x ≤ (V_r / (L_r
  ds_r/dσ))², which our ``time_scale`` applies too; toppra has no such constraint, so it gets
  a user-defined ``LinearConstraint`` returning that ``xbound`` (toppra's documented way to
  add a constraint). On this curve it is the binding velocity bound at every knot.

The UR5e has no acceleration limits, friction or torque–speed lines, so there is nothing else
to give; the script checks that, and that ``time_scale(method="reachability",
continuous=False)`` finds exactly our duration (it applies no other constraint on this curve).

toppra is used as documented (``JointTorqueConstraint`` with an inverse-dynamics callback:
pinocchio RNEA per gridpoint, stacked for both arms; ``JointVelocityConstraint``; the default
solver, seidel), on a geometric path that returns our exact q(σ), q′(σ), q″(σ). The targets
are judged against toppra with a lean callback (``pin.rnea`` on each arm's model, what a
toppra user writes); toppra with ``UrdfArm.inverse_dynamics`` as its callback (input checks
and a friction term per call, as the 2-D benchmark's callback) is printed beside it.

What is timed. The joint paths' inverse kinematics (Newton refinement and the exact θ′, θ″ of
both UR5e at the knots) is the same input for both and not part of the time scaling: it is
evaluated once per grid before timing and reported on its own ("path IK"). Ours then times
``CoupledSystem.evaluate`` (curve, chain rule, ``UrdfArm.coefficients`` for a, b, c) +
``linear_constraints`` + ``solve_reachability``; toppra times building the ``TOPPRA``
instance + ``compute_parameterization`` (its coefficients through the callback, then its
passes). Each is repeated (the garbage collected before each call and off during it, as
``timeit``; ours and toppra's calls in turn) and the median reported; the ratio target
(≥ 30x) is at N = 1000.

toppra shrinks each forward step by min(1e-8, 1e-4 x) (its TINY); "|dT| no shrink" sets TINY =
1e-13 to show that both solve the same discretised problem.

Run: python benchmarks/bench_timing3d.py [--repeats R]
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import toppra
import toppra.algorithm as algo
import toppra.algorithm.reachabilitybased.reachability_algorithm as _reach_module
import toppra.constraint as constraint
from toppra.interpolator import AbstractGeometricPath

from coordspace.curves import as_curve
from coordspace.io import load_scenario
from coordspace.timing import CoupledSystem, linear_constraints, time_scale
from coordspace.timing.constraints import velocity_bound
from coordspace.timing.reachability import solve_reachability

toppra.setup_logging("WARNING")

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "two_ur5e.yaml"
CURVE = "s1"
GRIDS = (100, 1000, 5000)
TARGET_DT = 1e-7  # [s]
TARGET_SPEEDUP = 30.0  # at N = 1000


class CachedPath:
    """An arm's joint path whose evaluations are memoised by the exact s array.

    The IK at the knots is evaluated once before timing; timed calls with the same s are
    look-ups (``hits`` counts them), anything else is delegated.
    """

    def __init__(self, path):
        self._path, self._memo, self.hits = path, {}, 0

    def __getattr__(self, name):
        return getattr(self._path, name)

    def evaluate(self, s):
        key = np.asarray(s, dtype=float).tobytes()
        if key in self._memo:
            self.hits += 1
        else:
            self._memo[key] = self._path.evaluate(s)
        return self._memo[key]


class ExactPath(AbstractGeometricPath):
    """toppra's view of the coupled path: our exact q(σ), q′(σ), q″(σ) (12 joints).

    At the knots they are the shared, precomputed values; elsewhere the system's.
    """

    def __init__(self, system, sigma, sample):
        self.system, self.sigma = system, sigma
        self.cached = (sample.q, sample.dq, sample.ddq)

    def __call__(self, path_positions, order=0):
        ss = np.atleast_1d(np.asarray(path_positions, dtype=float))
        if ss.shape == self.sigma.shape and np.array_equal(ss, self.sigma):
            out = self.cached[order]
        else:
            smp = self.system.evaluate(np.clip(ss, 0.0, 1.0))
            out = (smp.q, smp.dq, smp.ddq)[order]
        return out if np.ndim(path_positions) else out[0]

    @property
    def dof(self):
        return sum(self.system.n_joints)

    @property
    def path_interval(self):
        return np.array([0.0, 1.0])

    @property
    def waypoints(self):
        return None


class PathSpeedConstraint(constraint.LinearConstraint):
    """The tools' path-speed limits L_r ṡ_r ≤ V_r as toppra's xbound (as our x_max)."""

    def __init__(self, system):
        super().__init__()
        self.system, self.dof = system, sum(system.n_joints)

    def compute_constraint_params(self, path, gridpoints):
        cs = self.system.curve.evaluate(np.asarray(gridpoints, dtype=float))
        ds = np.stack((cs.ds1, cs.ds2), axis=1)
        lim = self.system.limits
        with np.errstate(divide="ignore"):
            speed = np.where(ds > 0, lim.path_speed / (lim.path_length * ds), np.inf)
        x_max = np.minimum(speed.min(axis=1) ** 2, 1e12)  # toppra wants finite bounds
        xbound = np.stack((np.zeros_like(x_max), x_max), axis=1)
        return None, None, None, None, None, None, xbound


def inverse_dynamics(system, lean):
    """toppra's callback for the 12 joints: τ of both arms stacked.

    ``lean``: pinocchio's RNEA called directly on each arm's model (what a toppra user
    writes; the UR5e here has no friction, so it is the arm's inverse dynamics); otherwise
    :meth:`UrdfArm.inverse_dynamics` (the library's checked API, as the 2-D benchmark does).
    """
    arms, n1 = system.arms, system.n_joints[0]
    if not lean:
        return lambda q, v, a: np.concatenate([
            arms[0].inverse_dynamics(q[:n1], v[:n1], a[:n1]),
            arms[1].inverse_dynamics(q[n1:], v[n1:], a[n1:])])
    (m1, m2) = (arm.model for arm in arms)
    d1, d2 = m1.createData(), m2.createData()
    return lambda q, v, a: np.concatenate([pin.rnea(m1, d1, q[:n1], v[:n1], a[:n1]),
                                           pin.rnea(m2, d2, q[n1:], v[n1:], a[n1:])])


def toppra_problem(system, sigma, path, lean=True):
    """The TOPPRA instance: torque (interpolation), joint velocity and path speed."""
    lim = system.limits
    tau = np.stack((lim.torque_lower, lim.torque_upper), axis=1)
    vel = np.stack((lim.velocity_lower, lim.velocity_upper), axis=1)
    torque = constraint.JointTorqueConstraint(
        inverse_dynamics(system, lean), tau, np.zeros(len(tau)),
        discretization_scheme=constraint.DiscretizationType.Interpolation)
    cons = [constraint.JointVelocityConstraint(vel), torque]
    if np.any(np.isfinite(lim.path_speed)):
        cons.append(PathSpeedConstraint(system))
    return algo.TOPPRA(cons, path, gridpoints=sigma, solver_wrapper="seidel")


def duration(sigma, sd):
    """Duration [s] of σ̇ = sd at the knots with constant σ̈ between them."""
    return float(np.sum(2 * np.diff(sigma) / (sd[:-1] + sd[1:])))


def _call(fn):
    """Wall time [s] of one call and its result, as timeit: collected before, no GC during."""
    gc.collect()
    gc.disable()
    try:
        t0 = time.perf_counter()
        out = fn()
        return time.perf_counter() - t0, out
    finally:
        gc.enable()


def timed(fn, repeats):
    """Median and best wall time [s] of ``repeats`` calls, and the last result."""
    times, out = [], None
    for _ in range(repeats):
        t, out = _call(fn)
        times.append(t)
    return statistics.median(times), min(times), out


def interleaved(fns, repeats):
    """:func:`timed` for several functions, called in turn (so drifting load hits all)."""
    times, outs = [[] for _ in fns], [None] * len(fns)
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t, outs[k] = _call(fn)
            times[k].append(t)
    return [(statistics.median(t), min(t), o) for t, o in zip(times, outs, strict=True)]


def check_constraint_set(system):
    """Fail loudly if the example has limits this benchmark does not give toppra."""
    lim = system.limits
    extra = []
    if lim.has_acceleration:
        extra.append("joint acceleration limits")
    if lim.has_torque_speed:
        extra.append("torque-speed lines")
    for arm in system.arms:
        if np.any(np.asarray(arm.viscous_friction)) or np.any(np.asarray(arm.coulomb_friction)):
            extra.append(f"friction of {arm.name}")
    if len(system.stops) or np.any((system.breakpoints > 0) & (system.breakpoints < 1)):
        extra.append("stops or breakpoints inside the curve")
    if extra:
        raise SystemExit(f"this benchmark does not give toppra: {', '.join(extra)}")


def run_grid(scenario, n, repeats, path_speed=True):
    """Every figure at N = n knots (a fresh system, its joint paths memoised).

    ``path_speed=False``: the variant without the tools' path-speed limits, on both sides.
    """
    system = CoupledSystem(scenario, as_curve(CURVE))
    if not path_speed:
        system.limits = dataclasses.replace(system.limits, path_speed=np.full(2, np.inf))
    raw = system.paths
    system.paths = tuple(CachedPath(p) for p in raw)
    sigma = np.linspace(0.0, 1.0, n)
    cs = system.curve.evaluate(sigma)
    s = np.clip(np.stack((cs.s1, cs.s2), axis=1), 0.0, 1.0)
    t_ik, _, _ = timed(lambda: [p.evaluate(s[:, r]) for r, p in enumerate(raw)],
                       max(1, repeats // 2))
    sample = system.evaluate(sigma)  # primes the memo: from here the IK is a look-up
    lim = system.limits
    path = ExactPath(system, sigma, sample)
    lean, checked = inverse_dynamics(system, True), inverse_dynamics(system, False)
    for k in range(0, n, max(1, n // 7)):  # the lean callback is the arms' dynamics
        args = (sample.q[k], sample.dq[k], sample.ddq[k])
        assert np.allclose(lean(*args), checked(*args), rtol=0, atol=1e-9)

    def ours():
        return solve_reachability(linear_constraints(system.evaluate(sigma), lim))

    split = {True: [], False: []}

    def theirs(lean=True):
        t0 = time.perf_counter()
        inst = toppra_problem(system, sigma, path, lean)  # evaluates the constraints
        t1 = time.perf_counter()
        inst.compute_parameterization(0.0, 0.0)
        split[lean].append((t1 - t0, time.perf_counter() - t1))
        return inst.problem_data.sd_vec

    reps = repeats if n < 5000 else max(1, repeats // 2)
    (t_ours, b_ours, sol), (t_top, b_top, sd), (t_arm, _, _) = interleaved(
        (ours, theirs, lambda: theirs(False)), reps)
    if reps < repeats:
        t_ours, b_ours, sol = timed(ours, repeats)
    t_eval, _, smp = timed(lambda: system.evaluate(sigma), repeats)
    t_coef, _, _ = timed(lambda: [arm.coefficients(smp.q[:, sl], smp.dq[:, sl], smp.ddq[:, sl])
                                  for arm, sl in zip(system.arms, (slice(0, 6), slice(6, 12)),
                                                     strict=True)], repeats)
    t_lin, _, cons = timed(lambda: linear_constraints(smp, lim), repeats)
    t_solve, _, _ = timed(lambda: solve_reachability(cons), repeats)
    shrink = _reach_module.TINY
    _reach_module.TINY = 1e-13
    try:
        sd_exact = theirs()
    finally:
        _reach_module.TINY = shrink
    hits = sum(p.hits for p in system.paths)
    if hits < 2 * repeats:
        raise SystemExit(f"the joint paths' memo was missed ({hits} hits): timings invalid")
    ts = time_scale(scenario, system.curve, method="reachability", gridpoints=n,
                    continuous=False) if path_speed else None
    _, which = velocity_bound(smp, lim)
    top_setup, top_solve = (statistics.median(x) for x in zip(*split[True][:reps], strict=True))
    return dict(
        n=n, T=sol.duration, T_top=duration(sigma, sd), T_exact=duration(sigma, sd_exact),
        T_ts=ts.duration if ts else np.nan, ours=t_ours, ours_best=b_ours, top=t_top,
        top_best=b_top, top_arm=t_arm, top_setup=top_setup, top_solve=top_solve, ik=t_ik,
        eval=t_eval, coef=t_coef, lin=t_lin, solve=t_solve,
        binding=np.bincount(which + 1, minlength=len(lim.torque_upper) + 3))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed calls per figure")
    args = parser.parse_args()
    scenario = load_scenario(SCENARIO)
    system = CoupledSystem(scenario, as_curve(CURVE))
    check_constraint_set(system)
    lim = system.limits
    print(f"coordspace 3-D time-scaling benchmark: {scenario.name} along s2 = {CURVE}, "
          f"{sum(system.n_joints)} joints; medians of {args.repeats} runs (toppra at N = 5000: "
          f"{max(1, args.repeats // 2)})")
    print(f"constraints, both: torque (interpolation) |tau| <= {lim.torque_upper[:6]} N m "
          f"per arm, joint speed <= {lim.velocity_upper[0]:.4f} rad/s, tool path speed <= "
          f"{lim.path_speed} m/s (L = {lim.path_length} m); no acceleration limits, friction "
          "or torque-speed lines")
    print("toppra's callback: pinocchio RNEA per call (toppra [ms]); with UrdfArm."
          "inverse_dynamics as the callback (its input checks and friction term): 'toppra/arm'")
    print(f"{'N':>5} {'T ours [s]':>14} {'T toppra [s]':>14} {'|dT| [s]':>9} "
          f"{'|dT| no shrink':>15} {'ours [ms]':>10} {'toppra [ms]':>12} {'speed-up':>9} "
          f"{'toppra/arm [ms]':>16} {'speed-up':>9} {'path IK [ms]':>13}")
    rows = []
    for n in GRIDS:
        r = run_grid(scenario, n, args.repeats)
        rows.append(r)
        print(f"{n:>5} {r['T']:>14.10f} {r['T_top']:>14.10f} {abs(r['T'] - r['T_top']):>9.1e} "
              f"{abs(r['T'] - r['T_exact']):>15.1e} {r['ours'] * 1e3:>10.2f} "
              f"{r['top'] * 1e3:>12.1f} {r['top'] / r['ours']:>8.1f}x "
              f"{r['top_arm'] * 1e3:>16.1f} {r['top_arm'] / r['ours']:>8.1f}x "
              f"{r['ik'] * 1e3:>13.1f}")
    print("ours, where the time goes (medians, ms): "
          + "; ".join(f"N = {r['n']}: evaluate {r['eval'] * 1e3:.2f} (of which "
                      f"UrdfArm.coefficients x2 {r['coef'] * 1e3:.2f}), linear_constraints "
                      f"{r['lin'] * 1e3:.2f}, solve_reachability {r['solve'] * 1e3:.2f}"
                      for r in rows))
    print("toppra, where the time goes (medians, ms): "
          + "; ".join(f"N = {r['n']}: TOPPRA(...) (constraint coefficients) "
                      f"{r['top_setup'] * 1e3:.1f}, compute_parameterization "
                      f"{r['top_solve'] * 1e3:.1f}" for r in rows))
    for r in rows:
        b = r["binding"]
        names = ["none"] + [f"joint {k + 1}" for k in range(len(b) - 3)] + ["path 1", "path 2"]
        bind = ", ".join(f"{names[k]} at {c}" for k, c in enumerate(b) if c)
        print(f"N = {r['n']}: binding velocity bound at the knots: {bind}; "
              f"time_scale(reachability, continuous=False) T = {r['T_ts']:.10f} s "
              f"(|dT| to ours {abs(r['T_ts'] - r['T']):.1e})")
    r = next(r for r in rows if r["n"] == 1000)
    dt, dt_exact = abs(r["T"] - r["T_top"]), abs(r["T"] - r["T_exact"])
    speedup = r["top"] / r["ours"]
    end_to_end = (r["top"] + r["ik"]) / (r["ours"] + r["ik"])
    ok_t = dt <= TARGET_DT
    ok_s = speedup >= TARGET_SPEEDUP
    print(f"N = 1000: T ours {r['T']:.10f} s, toppra {r['T_top']:.10f} s, |dT| {dt:.1e} s "
          f"(stock toppra), {dt_exact:.1e} s (no shrink): target <= {TARGET_DT:.0e} s "
          f"{'PASS' if ok_t else 'FAIL'} (no shrink: "
          f"{'PASS' if dt_exact <= TARGET_DT else 'FAIL'})")
    print(f"N = 1000: coefficients + solve, median: ours {r['ours'] * 1e3:.2f} ms (best "
          f"{r['ours_best'] * 1e3:.2f}), toppra {r['top'] * 1e3:.1f} ms (best "
          f"{r['top_best'] * 1e3:.1f}): {speedup:.1f}x (best to best "
          f"{r['top_best'] / r['ours_best']:.1f}x), target >= {TARGET_SPEEDUP:.0f}x "
          f"{'PASS' if ok_s else 'FAIL'}; toppra with UrdfArm.inverse_dynamics as its "
          f"callback {r['top_arm'] * 1e3:.1f} ms: {r['top_arm'] / r['ours']:.1f}x "
          f"({'PASS' if r['top_arm'] / r['ours'] >= TARGET_SPEEDUP else 'FAIL'}); with the "
          f"shared path IK ({r['ik'] * 1e3:.0f} ms) added to both: {end_to_end:.1f}x")
    v = run_grid(scenario, 1000, args.repeats, path_speed=False)
    b = v["binding"]
    print(f"variant without the path-speed limits (both sides), N = 1000: joint speed is the "
          f"velocity bound at {b[1:-2].sum()} of {b.sum()} knots; T ours "
          f"{v['T']:.10f} s, toppra {v['T_top']:.10f} s, |dT| {abs(v['T'] - v['T_top']):.1e} s"
          f" ({abs(v['T'] - v['T_exact']):.1e} no shrink: "
          f"{'PASS' if abs(v['T'] - v['T_top']) <= TARGET_DT else 'FAIL'}); ours "
          f"{v['ours'] * 1e3:.2f} ms, toppra {v['top'] * 1e3:.1f} ms: "
          f"{v['top'] / v['ours']:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
