"""The coordination space: distance map, collision region, certification, the paper's GL1."""

from coordspace.cspace.analysis import (
    CoordinationMap,
    check_map_budget,
    largest_map_resolution,
    map_coordination_space,
    map_memory_estimate,
    map_output_estimate,
)
from coordspace.cspace.certify import (
    COLLIDING,
    FREE,
    UNCERTAIN,
    CellCertificate,
    CurveClearance,
    certify_cells,
    clearance_along,
    decided_clearance,
)
from coordspace.cspace.end_links import (
    RegionGridError,
    RegionMask,
    end_link_intersection_region,
)
from coordspace.cspace.gl1 import (
    AnalyticMethodError,
    GL1Model,
    GL1Region,
    SubSquare,
    gl1_model,
    gl1_region,
    gl1_sampled_region,
)
from coordspace.cspace.gl1_compare import GL1Comparison, MethodComparison, compare_methods
from coordspace.cspace.gl1_curves import BoundaryCurve
from coordspace.cspace.regions import (
    CollisionComponent,
    MonotonePath,
    collision_components,
    largest_feasible_margin,
    monotone_path,
    require_monotone_path,
)
from coordspace.cspace.space import ClosestPoint, CoordinationSpace, DistanceMap, PointDistance

__all__ = [
    "COLLIDING",
    "FREE",
    "UNCERTAIN",
    "AnalyticMethodError",
    "BoundaryCurve",
    "CellCertificate",
    "ClosestPoint",
    "CollisionComponent",
    "CoordinationMap",
    "CoordinationSpace",
    "CurveClearance",
    "DistanceMap",
    "GL1Comparison",
    "GL1Model",
    "GL1Region",
    "MethodComparison",
    "MonotonePath",
    "PointDistance",
    "RegionGridError",
    "RegionMask",
    "SubSquare",
    "certify_cells",
    "check_map_budget",
    "clearance_along",
    "collision_components",
    "compare_methods",
    "decided_clearance",
    "end_link_intersection_region",
    "gl1_model",
    "gl1_region",
    "gl1_sampled_region",
    "largest_feasible_margin",
    "largest_map_resolution",
    "map_coordination_space",
    "map_memory_estimate",
    "map_output_estimate",
    "monotone_path",
    "require_monotone_path",
]
