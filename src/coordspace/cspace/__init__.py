"""The coordination space: distance map, collision region, certification, the paper's GL1."""

from coordspace.cspace.analysis import CoordinationMap, map_coordination_space
from coordspace.cspace.certify import (
    COLLIDING,
    FREE,
    UNCERTAIN,
    CellCertificate,
    CurveClearance,
    certify_cells,
    clearance_along,
)
from coordspace.cspace.regions import (
    CollisionComponent,
    MonotonePath,
    collision_components,
    largest_feasible_margin,
    monotone_path,
    require_monotone_path,
)
from coordspace.cspace.space import CoordinationSpace, DistanceMap, PointDistance

__all__ = [
    "COLLIDING",
    "FREE",
    "UNCERTAIN",
    "CellCertificate",
    "CollisionComponent",
    "CoordinationMap",
    "CoordinationSpace",
    "CurveClearance",
    "DistanceMap",
    "MonotonePath",
    "PointDistance",
    "certify_cells",
    "clearance_along",
    "collision_components",
    "largest_feasible_margin",
    "map_coordination_space",
    "monotone_path",
    "require_monotone_path",
]
