"""3-D planning benchmark: two UR5e arms from URDF (examples/two_ur5e.yaml), issue 14.

Times, on this machine and in this run:

1. the library: ``load_scenario`` (URDF, IK continuation of both paths) and
   ``coordspace.planning.plan`` on it (wall and CPU time of this process, the best of
   ``--repeats`` fresh loads);
2. the whole command ``coordspace plan examples/two_ur5e.yaml -o DIR`` in a subprocess
   (interpreter start, imports, planning, exports and figures: wall, user and system time of
   the child, the best of ``--repeats``);
3. the kinematics and dynamics kernels of :class:`~coordspace.robots.urdf.UrdfArm` against
   pinocchio called once per configuration (the peer the arm used before): capsule end
   points, TCP Jacobian, J̇q̇ and the path torque coefficients (RNEA) on N random
   configurations, each checked against pinocchio to 1e-12 (relative to its scale).

and prints the target, ``coordspace plan`` under 10 s wall, with PASS or FAIL, and checks that
the plan is the one of the example (makespan 1.085047 s, robot 1 starting 0.329976 s later).
A first, untimed command run loads (or, on a cold numba cache, compiles) the kernels. The
machine may be shared: the load average is printed, and the user time is the steadier figure.

Run: python benchmarks/bench_plan3d.py [--repeats 3] [--configs 20000] (~1.5 minutes with
warm numba caches). On the shared two-core machine of December 2026: the command 8.0–9.2 s
wall, 7.6 s user (before the compiled kernels of issue 14: 46 s wall, 39 s user); the
library's plan 3.0 s (was 30–35 s), load_scenario 0.4–0.7 s (was 3–3.7 s).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "examples" / "two_ur5e.yaml"
TARGET_S = 10.0
MAKESPAN = "1.085047"
DELAY = "robot 1 starts 0.329976 s later"


def library(repeats: int) -> tuple[float, float, float, float, float]:
    """Best (load wall, load CPU, plan wall, plan CPU) [s] and the makespan [s]."""
    from coordspace.io.scenario_file import load_scenario
    from coordspace.planning import plan

    best = [np.inf] * 4
    makespan = np.nan
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        scenario = load_scenario(SCENARIO)
        t1, c1 = time.perf_counter(), time.process_time()
        result = plan(scenario)
        t2, c2 = time.perf_counter(), time.process_time()
        best = [min(b, v) for b, v in zip(best, (t1 - t0, c1 - c0, t2 - t1, c2 - c1),
                                          strict=True)]
        makespan = result.best.makespan
    return (*best, makespan)


def command(out: Path) -> tuple[float, float, float, str]:
    """One ``coordspace plan`` run: wall, user, system time [s] and its output."""
    shutil.rmtree(out, ignore_errors=True)
    exe = shutil.which("coordspace")
    cmd = [exe] if exe else [sys.executable, "-m", "coordspace.cli"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([*cmd, "plan", str(SCENARIO), "-o", str(out)], capture_output=True,
                          text=True, check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"coordspace plan failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return (wall, after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime,
            proc.stdout)


def _best_of(fn, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def kernels(count: int, repeats: int) -> list[tuple[str, float, float, float]]:
    """(name, ours [µs/config], pinocchio [µs/config], largest relative difference)."""
    from coordspace.robots.models import load_model

    arm = load_model("ur5e", gravity=9.81, base={"xyz": [0.3, -0.2, 0.75],
                                                 "rpy": [0.2, -0.4, 1.1]})
    model, data = arm.model, arm.model.createData()
    model0 = model.copy()
    model0.gravity = pin.Motion.Zero()
    data0 = model0.createData()
    rng = np.random.default_rng(0)
    q, dq, ddq = (rng.uniform(-3.0, 3.0, (count, 6)) for _ in range(3))
    world = pin.SE3(np.asarray(arm.base[:3, :3]), np.asarray(arm.base[:3, 3]))
    rot, zero = np.asarray(arm.base[:3, :3]), np.zeros(6)
    carried = []  # (joint, ends in its frame) per capsule, as UrdfArm did with pinocchio
    for cap in arm.capsules:
        frame = model.frames[model.getFrameId(cap.frame)]
        carried.append((frame.parentJoint, [frame.placement.act(np.asarray(p, dtype=float))
                                            for p in (cap.a, cap.b)]))

    def pin_capsules():
        out = np.empty((count, len(carried), 2, 3))
        for i in range(count):
            pin.forwardKinematics(model, data, q[i])
            for c, (joint, ends) in enumerate(carried):
                placement = world * data.oMi[joint]
                out[i, c] = [placement.act(ends[0]), placement.act(ends[1])]
        return out

    def pin_jacobian():
        out = np.empty((count, 6, 6))
        for i in range(count):
            j = pin.computeFrameJacobian(model, data, q[i], arm._tcp_id, pin.LOCAL_WORLD_ALIGNED)
            out[i] = np.vstack((rot @ j[:3], rot @ j[3:]))
        return out

    def pin_bias():
        out = np.empty((count, 6))
        for i in range(count):
            pin.forwardKinematics(model0, data0, q[i], dq[i], zero)
            a = pin.getFrameClassicalAcceleration(model0, data0, arm._tcp_id,
                                                  pin.LOCAL_WORLD_ALIGNED).vector
            out[i] = np.concatenate((rot @ a[:3], rot @ a[3:]))
        return out

    def pin_coefficients():
        out = np.empty((3, count, 6))
        for i in range(count):
            out[0, i] = pin.rnea(model0, data0, q[i], zero, dq[i])
            out[1, i] = pin.rnea(model0, data0, q[i], dq[i], ddq[i])
            out[2, i] = pin.computeGeneralizedGravity(model, data, q[i])
        return out

    cases = [("capsule points", lambda: arm.capsule_points(q), pin_capsules),
             ("TCP Jacobian", lambda: arm.tcp_jacobian(q), pin_jacobian),
             ("TCP J̇q̇", lambda: arm.tcp_jdot_qdot(q, dq), pin_bias),
             ("path coefficients", lambda: np.stack(arm.coefficients(q, dq, ddq)),
              pin_coefficients)]
    rows = []
    for name, ours, peer in cases:
        ours()  # load the kernels
        diff = np.abs(ours() - peer()).max() / max(1.0, float(np.abs(peer()).max()))
        t_ours = _best_of(ours, repeats) / count * 1e6
        t_peer = _best_of(peer, 1) / count * 1e6
        rows.append((name, t_ours, t_peer, float(diff)))
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each (best)")
    parser.add_argument("--configs", type=int, default=20000, help="configurations, kernels")
    args = parser.parse_args()
    print(f"coordspace 3-D planning benchmark: {SCENARIO.relative_to(ROOT)} (cpu_count "
          f"{os.cpu_count()}, load average {os.getloadavg()[0]:.2f}: other processes skew the "
          "times)")
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "plan"
        command(out)  # warm-up: loads (on a cold cache compiles) the numba kernels
        runs = [command(out) for _ in range(args.repeats)]
    wall, user, system, text = min(runs, key=lambda r: r[0])
    planned = MAKESPAN in text and DELAY in text
    ok &= planned
    load_w, load_c, plan_w, plan_c, makespan = library(args.repeats)
    print(f"library   load_scenario {load_w:6.2f} s wall {load_c:6.2f} s CPU;  plan "
          f"{plan_w:6.2f} s wall {plan_c:6.2f} s CPU;  makespan {makespan:.6f} s")
    print(f"command   coordspace plan -o DIR: {wall:6.2f} s wall, {user:6.2f} s user, "
          f"{system:5.2f} s system (best of {args.repeats}; all walls "
          + ", ".join(f"{r[0]:.2f}" for r in runs) + " s)")
    print(f"plan      makespan {MAKESPAN} s and '{DELAY}' in the printed plan: "
          + ("ok" if planned else "FAILED"))
    print(f"{'kernel':<18} {'ours µs/config':>14} {'pinocchio µs/config':>20} {'x':>6} "
          f"{'rel. diff':>9}")
    for name, t_ours, t_peer, diff in kernels(args.configs, args.repeats):
        print(f"{name:<18} {t_ours:>14.3f} {t_peer:>20.3f} {t_peer / t_ours:>6.1f} {diff:>9.1e}")
        ok &= diff <= 1e-12
    passed = wall < TARGET_S
    print(f"target: coordspace plan {SCENARIO.name} < {TARGET_S:g} s wall: {wall:.2f} s "
          + ("PASS" if passed else "FAIL"))
    return 0 if ok and passed else 1


if __name__ == "__main__":
    sys.exit(main())
