"""Geometry kernels: segment and capsule distances (2-D, 3-D), grids, intersection indices.

Chains of links (planar arms) and sets of capsules (arms from URDF: :mod:`.capsule_sets`).

The bottom layer: it imports nothing else from coordspace but the exceptions.
"""

from coordspace.geometry.capsule_sets import (
    capsule_set_distance_grid,
    capsule_set_distance_pairs,
)
from coordspace.geometry.grid import GridDistance, capsule_distance_grid, capsule_distance_grid_3d
from coordspace.geometry.intersection import (
    IntersectionIndices,
    intersection_indices,
    segments_intersect,
)
from coordspace.geometry.segments import (
    SegmentClosest,
    capsule_distance_2d,
    capsule_distance_3d,
    point_segment_distance,
    segment_closest_2d,
    segment_closest_3d,
    segment_distance_2d,
    segment_distance_3d,
)

__all__ = [
    "GridDistance",
    "IntersectionIndices",
    "SegmentClosest",
    "capsule_distance_2d",
    "capsule_distance_3d",
    "capsule_distance_grid",
    "capsule_distance_grid_3d",
    "capsule_set_distance_grid",
    "capsule_set_distance_pairs",
    "intersection_indices",
    "point_segment_distance",
    "segment_closest_2d",
    "segment_closest_3d",
    "segment_distance_2d",
    "segment_distance_3d",
    "segments_intersect",
]
