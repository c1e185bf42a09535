"""One call that maps a scenario's coordination space and analyses it."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.cspace.certify import COLLIDING, FREE, UNCERTAIN, CellCertificate, certify_cells
from coordspace.cspace.regions import (
    CollisionComponent,
    MonotonePath,
    collision_components,
    monotone_path,
)
from coordspace.cspace.space import CoordinationSpace, DistanceMap, check_resolution
from coordspace.defaults import MAP_RESOLUTION
from coordspace.scenario import Scenario

__all__ = [
    "MAP_BYTES_PER_CELL",
    "NPZ_BYTES_PER_CELL",
    "CoordinationMap",
    "check_map_budget",
    "largest_map_resolution",
    "map_coordination_space",
    "map_memory_estimate",
    "map_output_estimate",
]

#: Working memory of :func:`map_coordination_space` per grid point [bytes]: the arrays of
#: R × R kept in the result (distance 8, closest pair 4, cell status 1, lower and upper
#: bounds 8 + 8, reachable cells 1: 30 bytes) and the temporaries of the certification (the
#: peak: corner minimum 8 and masks). Measured peak 41–44 bytes per grid point (tracemalloc
#: and the resident set, R = 1000 to 3000, the demo and a deadlock), plus 25% for the
#: allocator and the refinement.
MAP_BYTES_PER_CELL = 56

#: Working memory that grows like R (grids, joint points, the refinement of the uncertain
#: cells along the region's boundary) [bytes per grid point of one axis], and a constant.
MAP_BYTES_PER_ROW = 40_000
MAP_BYTES_BASE = 16e6

#: Bytes per grid point of a ``map.npz`` export (distance 8, closest pair 4, cell status 1,
#: cell lower bound 8), taken uncompressed: an upper bound of the compressed file, which
#: deflate never grows by more than a few parts per thousand (covered by the constant).
NPZ_BYTES_PER_CELL = 21
NPZ_BYTES_BASE = 1e6


def map_memory_estimate(resolution: int, extra_bytes_per_cell: float = 0.0) -> float:
    """Estimated peak working memory [bytes] of :func:`map_coordination_space`.

    Args:
        resolution: Grid points per axis.
        extra_bytes_per_cell: Memory per grid point [bytes] that the caller adds while the
            map is alive (figures of it, say).
    """
    r = float(resolution)
    return ((MAP_BYTES_PER_CELL + extra_bytes_per_cell) * r * r + MAP_BYTES_PER_ROW * r
            + MAP_BYTES_BASE)


def map_output_estimate(resolution: int) -> float:
    """Upper bound of the size [bytes] of a ``map.npz`` export of a map at ``resolution``."""
    r = float(resolution)
    return NPZ_BYTES_PER_CELL * r * r * 1.01 + NPZ_BYTES_BASE


def _largest(per_cell: float, per_row: float, base: float, limit: float) -> int:
    """Largest R with per_cell R² + per_row R + base ≤ limit (0 when there is none)."""
    room = limit - base
    if room <= 0:
        return 0
    r = int((-per_row + math.sqrt(per_row * per_row + 4 * per_cell * room)) / (2 * per_cell))
    while r > 0 and per_cell * r * r + per_row * r + base > limit:
        r -= 1  # rounding
    return r


def largest_map_resolution(budget: Budget = DEFAULT_BUDGET, check_npz: bool = False,
                           extra_bytes_per_cell: float = 0.0) -> int:
    """The largest resolution whose map fits the budget (ignoring ``force``); < 2: none.

    Args:
        budget: The budget.
        check_npz: Also fit its ``map.npz`` export in the output budget.
        extra_bytes_per_cell: Memory per grid point [bytes] the caller adds while the map is
            alive.
    """
    fits = _largest(MAP_BYTES_PER_CELL + extra_bytes_per_cell, MAP_BYTES_PER_ROW,
                    MAP_BYTES_BASE, budget.memory_bytes)
    if check_npz:
        fits = min(fits, _largest(NPZ_BYTES_PER_CELL * 1.01, 0.0, NPZ_BYTES_BASE,
                                  budget.output_bytes))
    return fits


def check_map_budget(resolution: int, budget: Budget = DEFAULT_BUDGET,
                     check_npz: bool = False, extra_bytes_per_cell: float = 0.0) -> None:
    """Refuse a map at ``resolution`` that would exceed the budget, before any work.

    Args:
        resolution: Grid points per axis.
        budget: The budget.
        check_npz: Also check the size of its ``map.npz`` export against the output budget.
        extra_bytes_per_cell: Memory per grid point [bytes] that the caller adds while the
            map is alive (figures of it, say), counted in the memory estimate.

    Raises:
        ModelError: The resolution is not an integer ≥ 2.
        ResourceLimitError: The estimate exceeds the budget.
    """
    r = check_resolution(resolution)
    if budget.force:
        return
    memory = map_memory_estimate(r, extra_bytes_per_cell)
    output = map_output_estimate(r)
    if memory <= budget.memory_bytes and (not check_npz or output <= budget.output_bytes):
        return
    fits = largest_map_resolution(budget, check_npz, extra_bytes_per_cell)
    hint = f"use --resolution {fits} or less" if fits >= 2 else "no resolution fits the budget"
    what = f"the coordination-space map at resolution {r}"
    budget.check_memory(what, memory, hint=hint)
    budget.check_output(f"the map.npz of {what}", output, hint=hint)


@dataclass(frozen=True)
class CoordinationMap:
    """A mapped and analysed coordination space.

    Attributes:
        space: The distance queries.
        distance_map: d on the grid.
        certificate: Status of every cell (free, colliding, uncertain).
        components: Components of the cells not certified free, largest first.
        monotone: Whether a monotone collision-free curve joins (0, 0) to (1, 1): exists
            (and one), none, or undecided at this resolution (``monotone.status``).
        seconds: Wall time of the distance map and of the certification [s].
    """

    space: CoordinationSpace
    distance_map: DistanceMap
    certificate: CellCertificate
    components: tuple[CollisionComponent, ...]
    monotone: MonotonePath
    seconds: tuple[float, float]

    def summary(self) -> list[str]:
        """Lines describing the map: grid, region, certified cells, minimum, components."""
        dmap, cert = self.distance_map, self.certificate
        names = self.space.names
        low = dmap.closest()  # the same source as the components' deepest samples
        n = cert.status.size
        lines = [
            f"grid {len(dmap.s1)} × {len(dmap.s2)}, safety margin d0 = "
            f"{dmap.safety_margin * 1000:g} mm; map {self.seconds[0] * 1000:.1f} ms, "
            f"certification {self.seconds[1] * 1000:.1f} ms",
            f"collision region d ≤ d0: {dmap.collision_fraction * 100:.2f}% of CS (sampled)",
            f"cells certified free {cert.count(FREE) / n * 100:.2f}%, colliding "
            f"{cert.count(COLLIDING) / n * 100:.2f}%, uncertain "
            f"{cert.count(UNCERTAIN) / n * 100:.3f}% (refined to {cert.tolerance:g})",
            f"minimum distance {low.distance * 1000:.2f} mm at s1 = {low.s1:.4f}, "
            f"s2 = {low.s2:.4f} ({low.links(names, self.space.labels)})",
            f"{len(self.components)} component(s) of cells not certified free",
        ]
        lines += [c.describe(names, self.space.labels) for c in self.components]
        lines.append("a monotone collision-free curve from (0, 0) to (1, 1): "
                     + self.monotone.describe(len(dmap.s1),
                                              largest_map_resolution(DEFAULT_BUDGET, True)))
        return lines


def map_coordination_space(
    scenario: Scenario,
    resolution: int = MAP_RESOLUTION,
    tolerance: float = 1e-3,
    progress=None,
    budget: Budget = DEFAULT_BUDGET,
    check_npz: bool = False,
    extra_bytes_per_cell: float = 0.0,
) -> CoordinationMap:
    """Map d(s1, s2) on a grid, certify its cells and analyse the collision region.

    Args:
        scenario: The scenario.
        resolution: Grid points per axis.
        tolerance: Smallest cell size in s that certification refines to.
        progress: Called with (fraction done, message), if given.
        budget: Memory (and output) budget, checked before any work.
        check_npz: Also check the output budget for a ``map.npz`` export of the map.
        extra_bytes_per_cell: Memory per grid point [bytes] the caller adds while the map is
            alive (the CLI's figures), counted in the memory estimate.

    Raises:
        ModelError: The resolution is not an integer ≥ 2.
        ResourceLimitError: The map would exceed the budget (estimated before any work).
    """
    check_map_budget(resolution, budget, check_npz, extra_bytes_per_cell)
    report = progress or (lambda fraction, message: None)
    report(0.0, "distance map")
    space = CoordinationSpace(scenario)
    t0 = time.perf_counter()
    dmap = space.distance_map(resolution, budget=budget)
    t1 = time.perf_counter()
    report(0.5, "certifying cells")
    cert = certify_cells(space, dmap, tolerance=tolerance)
    t2 = time.perf_counter()
    report(0.9, "components")
    comps = tuple(collision_components(dmap, cert))
    report(1.0, "done")
    return CoordinationMap(space, dmap, cert, comps, monotone_path(dmap, cert), (t1 - t0, t2 - t1))
