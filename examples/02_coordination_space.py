"""02 — The coordination space of the demo: collision region, certificates, GL1.

Run: python examples/02_coordination_space.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import coordspace as cs
from coordspace.cspace import clearance_along, compare_methods, map_coordination_space
from coordspace.viz.cspace import plot_cspace

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")
out.mkdir(parents=True, exist_ok=True)
scenario = cs.load_scenario(cs.demo_scenario_path())

cmap = map_coordination_space(scenario, resolution=300)  # 300 × 300 grid of (s1, s2)
print(f"collision region: {cmap.distance_map.collision_fraction:.1%} of CS")
print("monotone free curve exists:", cmap.monotone.exists)

for label, curve in {"s2 = s1": lambda x: (x, x), "s2 = s1²": lambda x: (x, x**2)}.items():
    c = clearance_along(cmap.space, curve)  # guaranteed between samples
    print(f"{label}: certified clearance ≥ {c.lower_bound * 1000:.1f} mm")

print(compare_methods(scenario, resolution=300, repeats=1).table())  # the paper's GL1

fig, ax = plt.subplots()
plot_cspace(cmap.distance_map, ax=ax, curves={"s2 = s1²": lambda x: (x, x**2)})
fig.savefig(out / "cspace.png", dpi=100, bbox_inches="tight")
print("wrote", out / "cspace.png")
