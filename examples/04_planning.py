"""04 — The planner: the fastest certified coordination, against the baselines.

Run: python examples/04_planning.py
"""

import coordspace as cs
from coordspace.planning import plan

scenario = cs.load_scenario(cs.demo_scenario_path())
result = plan(scenario)  # map, lower bound, baselines, refined candidates
print(result.table())
print(f"planner: {result.best.makespan:.4f} s, {result.gap:.1%} above the lower bound")
print(result.best.trajectory.audit())
