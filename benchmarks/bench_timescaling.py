"""Time-scaling benchmark: our TOPP-RA against toppra 0.6.10, same run, same discretisation.

The demo scenario along s2 = s1**2 with N = 100, 1000, 5000 gridpoints. toppra is used as its
documentation shows (JointTorqueConstraint with an inverse-dynamics callback, the seidel
solver), on a geometric path that returns our exact q(σ), q'(σ), q''(σ), so both solve the same
discretised problem. Prints durations and their difference, the time of coefficients + solve
for both and the ratio, the integration method's error against a Richardson-extrapolated
reference and its run time, and the worst continuous-time torque violation of toppra's
default (spline) output and of ours.

Run: python benchmarks/bench_timescaling.py
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
import toppra
import toppra.algorithm as algo
import toppra.algorithm.reachabilitybased.reachability_algorithm as _reach_module
import toppra.constraint as constraint
from toppra.interpolator import AbstractGeometricPath

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.timing import CoordinationCurve, CoupledSystem, linear_constraints, time_scale
from coordspace.timing.reachability import solve_reachability

toppra.setup_logging("WARNING")


class ExactPath(AbstractGeometricPath):
    """toppra's view of our coupled path: q(σ) and its exact derivatives."""

    def __init__(self, system):
        self.system = system

    def __call__(self, path_positions, order=0):
        ss = np.atleast_1d(np.asarray(path_positions, dtype=float))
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


def toppra_problem(system, sigma):
    arms, n1 = system.arms, system.n_joints[0]

    def inv_dyn(q, v, a):
        return np.concatenate([arms[0].inverse_dynamics(q[:n1], v[:n1], a[:n1]),
                               arms[1].inverse_dynamics(q[n1:], v[n1:], a[n1:])])

    lim = system.limits
    tau = np.stack((lim.torque_lower, lim.torque_upper), axis=1)
    vel = np.stack((lim.velocity_lower, lim.velocity_upper), axis=1)
    scheme = constraint.DiscretizationType.Interpolation
    torque = constraint.JointTorqueConstraint(inv_dyn, tau, np.zeros(len(tau)),
                                              discretization_scheme=scheme)
    velocity = constraint.JointVelocityConstraint(vel)
    return algo.TOPPRA([velocity, torque], ExactPath(system), gridpoints=sigma,
                       solver_wrapper="seidel")


def duration(sigma, sd):
    return float(np.sum(2 * np.diff(sigma) / (sd[:-1] + sd[1:])))


def best_of(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times), out


def torque_violation(system, q, dq, ddq):
    arms, n1 = system.arms, system.n_joints[0]
    tau = np.concatenate([arms[0].inverse_dynamics(q[:, :n1], dq[:, :n1], ddq[:, :n1]),
                          arms[1].inverse_dynamics(q[:, n1:], dq[:, n1:], ddq[:, n1:])], axis=1)
    lim = system.limits
    ratio = np.where(tau > 0, tau / lim.torque_upper, tau / lim.torque_lower)
    return float(ratio.max())


def main() -> int:
    scenario = load_scenario(demo_scenario_path())
    curve = CoordinationCurve.from_expression("s1**2")
    system = CoupledSystem(scenario, curve)
    ok = ok_exact = True
    print("coordspace time-scaling benchmark: demo along s2 = s1**2 (robot data: reconstruction)")
    print("(toppra shrinks each forward step by min(1e-8, 1e-4 x) (its TINY); '|dT| no shrink'"
          " sets TINY = 1e-13 to show both solve the same discretised problem)")
    print(f"{'N':>5} {'T ours [s]':>14} {'T toppra [s]':>14} {'|dT| [s]':>9} "
          f"{'|dT| no shrink':>15} {'ours [ms]':>10} {'toppra [ms]':>12} {'speed-up':>9}")
    for n in (100, 1000, 5000):
        sigma = np.linspace(0.0, 1.0, n)

        def ours(sigma=sigma):
            cons = linear_constraints(system.evaluate(sigma), system.limits)
            return solve_reachability(cons)

        t_ours, _, sol = best_of(ours, 7)

        def theirs(sigma=sigma):
            inst = toppra_problem(system, sigma)
            inst.compute_parameterization(0.0, 0.0)
            return inst, inst.problem_data.sd_vec

        t_top, _, (inst, sd) = best_of(theirs, 3 if n < 5000 else 1)
        dt = abs(sol.duration - duration(sigma, sd))
        shrink = _reach_module.TINY
        _reach_module.TINY = 1e-13
        try:
            _, _, (_, sd_exact) = best_of(theirs, 1)
        finally:
            _reach_module.TINY = shrink
        dt_exact = abs(sol.duration - duration(sigma, sd_exact))
        ok &= dt <= 1e-7
        ok_exact &= dt_exact <= 1e-7
        print(f"{n:>5} {sol.duration:>14.10f} {duration(sigma, sd):>14.10f} {dt:>9.1e} "
              f"{dt_exact:>15.1e} {t_ours * 1e3:>10.2f} {t_top * 1e3:>12.1f} "
              f"{t_top / t_ours:>8.0f}x")
        if n == 1000:
            speedup, t_top_1000 = t_top / t_ours, t_top
            traj = inst.compute_trajectory()  # toppra's default output: a spline in time
            ts = np.linspace(0, traj.duration, 20001)
            top_violation = torque_violation(system, traj(ts), traj(ts, 1), traj(ts, 2))
    print(f"target: equal durations to 1e-7 s: stock toppra {'ok' if ok else 'MISSED'}, "
          f"without its shrink {'ok' if ok_exact else 'MISSED'}; >= 30x faster at "
          f"N = 1000 (coefficients + solve): {speedup:.0f}x "
          f"({'ok' if speedup >= 30 else 'MISSED'})")

    # continuous-time torque violation: toppra's spline output against our motions
    ours_traj = time_scale(scenario, curve, method="reachability", gridpoints=1000)
    ours_ratio = ours_traj.audit(per_stage=32).max_torque_ratio
    print(f"worst continuous-time torque ratio at N = 1000 (32 instants per stage): toppra's "
          f"spline output "
          f"{top_violation:.4f} ({(top_violation - 1) * 100:+.2f}%), our reachability "
          f"{ours_ratio:.12f}")

    # the default (auto: the exact integration) against two references, and its run time
    from coordspace.timing.integration import solve_integration

    # reachability on grids doubling to N = 16000, Richardson-extrapolated with the
    # convergence order estimated from the last three (it is not a clean 1)
    grids = (2000, 4000, 8000, 16000)
    durs = [solve_reachability(linear_constraints(system.evaluate(np.linspace(0, 1, n)),
                                                  system.limits)).duration for n in grids]
    d1, d2 = np.diff(durs)[-2], np.diff(durs)[-1]
    order = float(np.log2(d1 / d2)) if d1 * d2 > 0 else 2.0
    richardson = durs[-1] + d2 / (2**order - 1)
    tight = solve_integration(system, knot_tolerance=1e-8, grid_points=1024).duration
    t_auto, t_auto_med, default = best_of(lambda: time_scale(scenario, curve), 5)
    t_int, t_med, sol = best_of(lambda: solve_integration(CoupledSystem(scenario, curve)), 5)
    err_r = abs(default.duration - richardson) / richardson
    err_t = abs(default.duration - tight) / tight
    ok_err = max(err_r, err_t) <= 1e-6
    print(f"default (auto -> {default.method}): T = {default.duration:.10f} s; references: "
          f"Richardson {richardson:.10f} s (order {order:.2f}), tight integration "
          f"{tight:.10f} s; relative error {err_r:.1e} / {err_t:.1e} (target 1e-6: "
          f"{'ok' if ok_err else 'MISSED'}); audit "
          f"{'passed' if default.audit().passed else 'FAILED'}, time stretch "
          f"{default.solution.info.time_stretch - 1:.1e}, worst torque ratio at 32 "
          f"instants per stage {default.audit(per_stage=32).max_torque_ratio:.12f}")
    print(f"  run time: solve {t_int * 1e3:.1f} ms best ({t_med * 1e3:.1f} median; target 5 ms: "
          f"{'ok' if t_int <= 5e-3 else 'MISSED'}), whole time_scale with the continuous "
          f"audit {t_auto * 1e3:.1f} ms best ({t_auto_med * 1e3:.1f} median); toppra's default "
          f"at N = 1000 (parameterisation) {t_top_1000 * 1e3:.0f} ms: {t_top_1000 / t_auto:.0f}x "
          f"(target >= 30x: {'ok' if t_top_1000 / t_auto >= 30 else 'MISSED'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
