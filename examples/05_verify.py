"""05 — Export a plan and verify it independently (simulation, limits, clearance).

Run: python examples/05_verify.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

from coordspace.cli import main as coordspace
from coordspace.io import demo_scenario_path
from coordspace.verify import verify_plan

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output") / "plan"
coordspace(["plan", str(demo_scenario_path()), "-o", str(out)])  # as `coordspace plan`
report = verify_plan(out)  # re-checks the CSV against the scenario alone
print("\n".join(report.lines()))
