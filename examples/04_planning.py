"""04 — The planner: the fastest certified coordination, against the baselines.

The scenario's settings decide: without a curve (``coordination: auto``) the planner
chooses. ``cs.plan_scenario`` is the one entry point the CLI, the report and the demo use.

Run: python examples/04_planning.py
"""

import dataclasses

import coordspace as cs

scenario = cs.load_scenario(cs.demo_scenario_path())
auto = dataclasses.replace(scenario, coordination=dataclasses.replace(
    scenario.coordination, curve=None))  # the demo file gives s2 = s1**2; let the planner choose
outcome = cs.plan_scenario(auto)  # map, lower bound, baselines, the chosen motion, audited
print(outcome.planned.table())
print(f"planner: {outcome.duration:.4f} s along {outcome.curve.label}, "
      f"{outcome.planned.gap:.1%} above the lower bound")
print(outcome.audit)
for row in outcome.comparison:  # typed rows: ComparisonRow
    print(f"  {row.method:<28} {row.makespan_s:.4f} s")
