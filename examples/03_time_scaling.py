"""03 — The minimum-time motion along s2 = s1², audited in continuous time, exported.

Run: python examples/03_time_scaling.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import coordspace as cs
from coordspace.io.exports import write_csv
from coordspace.timing import CoordinationCurve, time_scale

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")
out.mkdir(parents=True, exist_ok=True)
scenario = cs.load_scenario(cs.demo_scenario_path())

curve = CoordinationCurve.from_expression("s1**2")  # parsed safely, never eval'd
trajectory = time_scale(scenario, curve)  # TOPP-RA, limits held between knots too
print(f"duration: {trajectory.duration:.4f} s")
print(trajectory.audit())  # every limit on a dense resampling
print(trajectory.saturation())  # how often a torque is saturated (the paper's claim)

sample = trajectory.sample(1000.0)  # 1 kHz, SI units
print("torques of robot 1 at t = 0 [N m]:", sample.robots[0].tau[0])
write_csv(out / "trajectory.csv", sample)
print("wrote", out / "trajectory.csv")
