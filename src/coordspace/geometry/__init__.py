"""Geometry kernels: segment and capsule distances (2-D, 3-D), grids, intersection indices.

The bottom layer: it imports nothing else from coordspace but the exceptions.
"""
