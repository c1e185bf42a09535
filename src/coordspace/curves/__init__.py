"""Coordination curves σ ↦ (s1(σ), s2(σ)): the :class:`Curve` protocol and its kinds.

A layer below time scaling: it knows paths (for polylines) and the exceptions, nothing of
timing, planning, the coordination space, io or drawing.

- :class:`CoordinationCurve`: expressions s2 = f(s1), polylines through waypoints (with
  optional blends), monotone splines;
- :class:`SoloCurve`: one robot moves, the other stays;
- :class:`MotionCurve`: both robots on their solo optima, with start times;
- :class:`WaitCurve`: both robots on their solo optima, waiting at their rest points;
- :class:`StepCurve`: both robots at constant acceleration over equal time steps;
- :class:`FunctionCurve`: any function σ ↦ (s1, s2), derivatives by finite differences;
- :func:`as_curve`: expression text, (K, 2) points or a function as a :class:`Curve`.
"""

from coordspace.curves.convert import FunctionCurve, as_curve
from coordspace.curves.coordination import CoordinationCurve
from coordspace.curves.expression import Expression, parse_expression
from coordspace.curves.motion import MotionCurve
from coordspace.curves.protocol import Curve, CurveSample
from coordspace.curves.schedule import WaitCurve
from coordspace.curves.solo import SoloCurve
from coordspace.curves.steps import StepCurve

__all__ = [
    "CoordinationCurve",
    "Curve",
    "CurveSample",
    "Expression",
    "FunctionCurve",
    "MotionCurve",
    "SoloCurve",
    "StepCurve",
    "WaitCurve",
    "as_curve",
    "parse_expression",
]
