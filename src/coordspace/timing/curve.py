"""Deprecated home of the coordination curves: use :mod:`coordspace.curves`."""

from coordspace.curves import CoordinationCurve, CurveSample

__all__ = ["CoordinationCurve", "CurveSample"]
