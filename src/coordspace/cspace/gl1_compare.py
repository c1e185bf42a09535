"""How good is GL1? The comparison the paper promises, against the exact end links.

The reference, :func:`~coordspace.cspace.end_links.end_link_intersection_region`, samples
the *exact* model: the exact inverse-kinematics elbow at every cell centre, the end links as
zero-radius segments. GL1 approximates it by moving the elbow
linearly along each (sub-)piece; :func:`compare_methods` reports, per method, the region's
area, the symmetric difference against the reference (both as fractions of the unit square)
and the wall time:

* ``analytic`` with K = 1: the paper's method;
* ``sampled`` with K = 1: the same linear-elbow model evaluated at every cell (graphical);
* ``analytic`` for every K of ``refinements``: K exact elbow points per piece.

The error falls roughly as 1/K² (the elbow's chord error is quadratic in the sub-piece
length). Like GL1 itself this concerns end-link intersection only (d0 = 0, zero radius); the
exact distance map covers every link pair, the capsule radii and any margin.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from coordspace.cspace.end_links import RegionMask, end_link_intersection_region, grid_centres
from coordspace.cspace.gl1 import gl1_region, gl1_sampled_region
from coordspace.exceptions import ModelError
from coordspace.scenario import Scenario

__all__ = ["GL1Comparison", "MethodComparison", "compare_methods"]


@dataclass(frozen=True)
class MethodComparison:
    """One method's region against the exact end-link intersection region.

    Attributes:
        method: ``"analytic"`` (scanline GL1) or ``"sampled"`` (linear-elbow model per cell).
        refinement: Sub-pieces K per path piece.
        area: Area of its region, fraction of the unit square.
        symmetric_difference: Area in exactly one of it and the reference, fraction of the
            unit square.
        elapsed: Wall time of the method [s].
    """

    method: str
    refinement: int
    area: float
    symmetric_difference: float
    elapsed: float

    def relative_error(self, reference_area: float) -> float:
        """Symmetric difference as a fraction of ``reference_area`` (inf if that is 0)."""
        return self.symmetric_difference / reference_area if reference_area else float("inf")


@dataclass(frozen=True)
class GL1Comparison:
    """GL1 against the exact end links, on one grid.

    Attributes:
        resolution: (R1, R2) cells.
        reference: The exact end-link intersection region.
        methods: One entry per method, analytic K = 1 and sampled K = 1 first.
    """

    resolution: tuple[int, int]
    reference: RegionMask
    methods: tuple[MethodComparison, ...]

    def analytic(self, refinement: int) -> MethodComparison:
        """The analytic entry of refinement K.

        Raises:
            ModelError: No such refinement was compared.
        """
        for m in self.methods:
            if m.method == "analytic" and m.refinement == refinement:
                return m
        done = sorted({m.refinement for m in self.methods if m.method == "analytic"})
        raise ModelError("refinement", refinement, f"must be one of the compared K {done}")

    def table(self) -> str:
        """A plain-text table of the comparison (areas and errors in % of the unit square)."""
        ref = self.reference
        lines = [f"{'method':<10}{'K':>4}{'area %':>10}{'sym.diff %':>12}{'rel. err %':>12}"
                 f"{'time ms':>10}",
                 f"{'exact':<10}{'-':>4}{100 * ref.area:>10.3f}{0:>12.3f}{0:>12.2f}"
                 f"{1000 * ref.elapsed:>10.1f}"]
        for m in self.methods:
            lines.append(f"{m.method:<10}{m.refinement:>4}{100 * m.area:>10.3f}"
                         f"{100 * m.symmetric_difference:>12.3f}"
                         f"{100 * m.relative_error(ref.area):>12.2f}{1000 * m.elapsed:>10.1f}")
        return "\n".join(lines)


def compare_methods(scenario: Scenario, resolution: int | tuple[int, int] = 400,
                    refinements: Sequence[int] = (1, 2, 4, 8, 16, 32),
                    repeats: int = 3) -> GL1Comparison:
    """Compare GL1 (analytic K = 1, sampled K = 1, analytic per K) with the exact end links.

    Every method runs once on a 4×4 grid first (building the cached joint paths), then
    ``repeats`` times; the time reported is the fastest run.

    Args:
        scenario: Two 2-link arms on paths of straight pieces.
        resolution: R1 (or (R1, R2)) cells.
        refinements: The K of the analytic method to compare.
        repeats: Runs per method, ≥ 1.

    Raises:
        AnalyticMethodError: An arm has not 2 links, or a path has a non-straight piece.
    """
    s1, s2 = grid_centres(resolution)
    if not isinstance(repeats, int) or repeats < 1:
        raise ModelError("repeats", repeats, "must be an integer ≥ 1")
    for warm_up in (end_link_intersection_region, gl1_region, gl1_sampled_region):
        warm_up(scenario, 4)  # builds the joint paths and warms the code outside the timings

    def fastest(method, *args) -> RegionMask:
        runs = [method(scenario, resolution, *args) for _ in range(repeats)]
        return min(runs, key=lambda region: region.elapsed)

    reference = fastest(end_link_intersection_region)

    def entry(name: str, method, k: int) -> MethodComparison:
        region = fastest(method, k)
        return MethodComparison(name, k, region.area, region.symmetric_difference(reference),
                                region.elapsed)

    methods = [entry("analytic", gl1_region, 1), entry("sampled", gl1_sampled_region, 1)]
    methods += [entry("analytic", gl1_region, k) for k in refinements if k != 1]
    return GL1Comparison((len(s1), len(s2)), reference, tuple(methods))
