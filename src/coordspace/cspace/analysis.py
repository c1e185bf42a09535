"""One call that maps a scenario's coordination space and analyses it."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from coordspace.cspace.certify import COLLIDING, FREE, UNCERTAIN, CellCertificate, certify_cells
from coordspace.cspace.regions import (
    CollisionComponent,
    MonotonePath,
    collision_components,
    monotone_path,
)
from coordspace.cspace.space import CoordinationSpace, DistanceMap
from coordspace.scenario import Scenario

__all__ = ["CoordinationMap", "map_coordination_space"]


@dataclass(frozen=True)
class CoordinationMap:
    """A mapped and analysed coordination space.

    Attributes:
        space: The distance queries.
        distance_map: d on the grid.
        certificate: Status of every cell (free, colliding, uncertain).
        components: Components of the cells not certified free, largest first.
        monotone: Whether a monotone certified-free curve joins (0, 0) to (1, 1), and one.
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
        i, j = np.unravel_index(int(np.argmin(dmap.distance)), dmap.distance.shape)
        l1, l2 = dmap.link_pair(i, j)
        n = cert.status.size
        lines = [
            f"grid {len(dmap.s1)} × {len(dmap.s2)}, safety margin d0 = "
            f"{dmap.safety_margin * 1000:g} mm; map {self.seconds[0] * 1000:.1f} ms, "
            f"certification {self.seconds[1] * 1000:.1f} ms",
            f"collision region d ≤ d0: {dmap.collision_fraction * 100:.2f}% of CS (sampled)",
            f"cells certified free {cert.count(FREE) / n * 100:.2f}%, colliding "
            f"{cert.count(COLLIDING) / n * 100:.2f}%, uncertain "
            f"{cert.count(UNCERTAIN) / n * 100:.3f}% (refined to {cert.tolerance:g})",
            f"minimum distance {dmap.min_distance * 1000:.2f} mm at s1 = {dmap.s1[i]:.4f}, "
            f"s2 = {dmap.s2[j]:.4f} (link {l1 + 1} of robot 1 ({names[0]}), link {l2 + 1} of "
            f"robot 2 ({names[1]}))",
            f"{len(self.components)} component(s) of cells not certified free",
        ]
        lines += [c.describe(names) for c in self.components]
        lines.append("a monotone collision-free curve from (0, 0) to (1, 1): "
                     + ("exists (certified)" if self.monotone.exists else "none"))
        return lines


def map_coordination_space(
    scenario: Scenario, resolution: int = 400, tolerance: float = 1e-3, progress=None
) -> CoordinationMap:
    """Map d(s1, s2) on a grid, certify its cells and analyse the collision region.

    Args:
        scenario: The scenario.
        resolution: Grid points per axis.
        tolerance: Smallest cell size in s that certification refines to.
        progress: Called with (fraction done, message), if given.
    """
    report = progress or (lambda fraction, message: None)
    report(0.0, "distance map")
    space = CoordinationSpace(scenario)
    t0 = time.perf_counter()
    dmap = space.distance_map(resolution)
    t1 = time.perf_counter()
    report(0.5, "certifying cells")
    cert = certify_cells(space, dmap, tolerance=tolerance)
    t2 = time.perf_counter()
    report(0.9, "components")
    comps = tuple(collision_components(dmap, cert))
    report(1.0, "done")
    return CoordinationMap(space, dmap, cert, comps, monotone_path(dmap, cert), (t1 - t0, t2 - t1))
