"""Every kind of coordination curve is a Curve, and its derivatives are those of its points."""

from __future__ import annotations

import numpy as np
import pytest

import coordspace
from coordspace.curves import (
    CoordinationCurve,
    Curve,
    CurveSample,
    FunctionCurve,
    MotionCurve,
    SoloCurve,
    as_curve,
)
from coordspace.exceptions import CurveError

H = 1e-6


@pytest.fixture(scope="module")
def motion_curves():
    from coordspace.planning import solo_motions

    scenario = coordspace.load_scenario(coordspace.demo_scenario_path())
    solos = solo_motions(scenario)
    return [MotionCurve(solos, (0.0, 0.0), "solo optima together"),
            MotionCurve(solos, (0.0, 0.1), "delay: robot 2 starts 0.100 s later")]


def _kinds(motion_curves):
    return [
        CoordinationCurve.from_expression("s1**2"),
        CoordinationCurve.from_expression("sin(pi*s1/2)"),
        CoordinationCurve.diagonal(),
        CoordinationCurve.from_waypoints([(0, 0), (0.5, 0.2), (1, 1)]),
        CoordinationCurve.from_waypoints([(0, 0), (0.5, 0.2), (1, 1)], blend_radius=0.1),
        CoordinationCurve.from_spline([(0, 0), (0.3, 0.5), (0.6, 0.6), (1, 1)]),
        SoloCurve(0),
        SoloCurve(1),
        FunctionCurve(lambda x: (x, x**3), "s2 = s1³"),
        as_curve(lambda x: (np.sqrt(x), x)),
        *motion_curves,
    ]


def _interior(curve: Curve) -> np.ndarray:
    """σ away from the curve's breakpoints (so that finite differences stay on one piece)."""
    sigma = np.linspace(0.013, 0.987, 37)
    near = np.min(np.abs(sigma[:, None] - np.asarray(curve.breakpoints)[None, :]), axis=1)
    return sigma[near > 10 * H]


def test_every_kind_is_a_curve_and_its_derivatives_match_finite_differences(motion_curves):
    for curve in _kinds(motion_curves):
        assert isinstance(curve, Curve), curve
        assert isinstance(curve.label, str) and curve.label
        assert str(curve) == curve.label
        bp = np.asarray(curve.breakpoints)
        assert bp[0] == 0.0 and bp[-1] == 1.0 and np.all(np.diff(bp) > 0)
        assert np.all((np.asarray(curve.corners) > 0) & (np.asarray(curve.corners) < 1))
        ends = curve.evaluate(np.array([0.0, 1.0]))
        assert isinstance(ends, CurveSample)
        goal = ([1, 0] if curve.robot == 0 else [0, 1]) if isinstance(curve, SoloCurve) else [1, 1]
        np.testing.assert_allclose([ends.s1, ends.s2], np.transpose([[0, 0], goal]), atol=1e-9)
        sigma = _interior(curve)
        here, lo, hi = (curve.evaluate(sigma + d) for d in (0.0, -H, H))
        for r in ("1", "2"):
            s_lo, s_hi = getattr(lo, "s" + r), getattr(hi, "s" + r)
            d_lo, d_hi = getattr(lo, "ds" + r), getattr(hi, "ds" + r)
            scale = 1.0 + np.abs(getattr(here, "ds" + r))
            np.testing.assert_allclose((s_hi - s_lo) / (2 * H), getattr(here, "ds" + r),
                                       atol=1e-4 * scale.max(), err_msg=curve.label)
            scale2 = 1.0 + np.abs(getattr(here, "dds" + r)).max()
            np.testing.assert_allclose((d_hi - d_lo) / (2 * H), getattr(here, "dds" + r),
                                       atol=2e-3 * scale2, err_msg=curve.label)
        assert np.all(np.diff(here.s1) >= -1e-12) and np.all(np.diff(here.s2) >= -1e-12)


def test_a_scalar_sigma_gives_floats():
    for curve in (CoordinationCurve.from_expression("s1**2"), FunctionCurve(lambda x: (x, x))):
        smp = curve.evaluate(0.5)
        assert isinstance(smp.s2, float) and isinstance(smp.dds2, float)


def test_as_curve_turns_expressions_points_and_functions_into_curves():
    square = CoordinationCurve.from_expression("s1**2")
    assert as_curve(square) is square
    text = as_curve("s1**2")
    assert isinstance(text, CoordinationCurve) and text.label == "s2 = s1**2"
    poly = as_curve(np.array([(0, 0), (0.5, 0.2), (1, 1)]))
    assert isinstance(poly, CoordinationCurve) and len(poly.corners) == 1
    assert as_curve([(0, 0), (1, 1)]).evaluate(0.25).s2 == pytest.approx(0.25)
    fn = as_curve(lambda x: (x, x**2), label="paper")
    assert isinstance(fn, FunctionCurve) and fn.label == "paper"
    smp = fn.evaluate(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(smp.ds2, [0.0, 1.0, 2.0], atol=1e-8)
    np.testing.assert_allclose(smp.dds2, [2.0, 2.0, 2.0], atol=1e-4)
    with pytest.raises(CurveError, match="must be a Curve"):
        as_curve(3.0)
    with pytest.raises(CurveError):
        as_curve("x**2")


def test_timing_takes_a_curve_and_nothing_else():
    from coordspace.timing import CoupledSystem

    scenario = coordspace.load_scenario(coordspace.demo_scenario_path())
    with pytest.raises(CurveError, match="must be a Curve"):
        CoupledSystem(scenario, "s1**2")
    with pytest.raises(CurveError, match="must be a Curve"):
        CoupledSystem(scenario, lambda x: (x, x))


def test_the_trajectory_carries_its_curve_and_the_demo_duration_is_unchanged():
    scenario = coordspace.load_scenario(coordspace.demo_scenario_path())
    curve = coordspace.CoordinationCurve.from_expression("s1**2")
    trajectory = coordspace.time_scale(scenario, curve)
    assert trajectory.curve is curve
    assert trajectory.curve.label == "s2 = s1**2"
    assert trajectory.duration == pytest.approx(0.4672450988, abs=5e-11)
