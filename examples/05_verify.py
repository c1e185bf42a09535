"""05 — Write a plan folder and verify it independently (simulation, limits, clearance).

Run: python examples/05_verify.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import coordspace as cs
from coordspace.workflow import write_plan_folder

source = cs.demo_scenario_path()
out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output") / "plan"
outcome = cs.plan_scenario(cs.load_scenario(source))  # the scenario's curve, s2 = s1**2
write_plan_folder(outcome, out, scenario_text=source.read_text(encoding="utf-8"))
report = cs.verify_plan(out, require_manifest=True)  # the files of one run, re-checked alone
print("\n".join(report.lines()))
