"""StepCurve: a timed motion pair of equal constant-acceleration steps, as a curve."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.curves.steps import StepCurve
from coordspace.exceptions import CurveError


def _pair(dt: float = 0.01):
    """Robot 1: accelerate 3 steps, decelerate 3; robot 2 waits 2 steps, then the same."""
    dv = 1.0 / (9 * dt)  # speed unit: 3 + 3 steps cover s = 1 with k = 1, 2, 3, 2, 1, 0
    v1 = dv * np.array([0, 1, 2, 3, 2, 1, 0, 0, 0], dtype=float)
    v2 = dv * np.array([0, 0, 0, 1, 2, 3, 2, 1, 0], dtype=float)
    s = []
    for v in (v1, v2):
        steps = (v[:-1] + v[1:]) * dt / 2
        s.append(np.concatenate(([0.0], np.cumsum(steps))))
    s = np.array(s)
    s[s > 1.0 - 1e-12] = 1.0  # at the goal exactly, as the lattice puts it
    return StepCurve(dt, s, np.array([v1, v2]), "test pair")


def test_positions_and_derivatives_are_the_constant_acceleration_motion():
    curve = _pair()
    T = curve.makespan
    assert T == pytest.approx(0.08)
    sigma = np.linspace(0.0, 1.0, 2001)
    smp = curve.evaluate(sigma)
    # central differences of the positions give the first derivatives, of those the second
    h = 1e-7
    inner = sigma[(sigma > 2 * h) & (sigma < 1 - 2 * h)]
    inner = inner[np.min(np.abs(inner[:, None] - curve.breakpoints[None, :]), axis=1) > 4 * h]
    hi, lo, mid = curve.evaluate(inner + h), curve.evaluate(inner - h), curve.evaluate(inner)
    for r in ("1", "2"):
        fd = (getattr(hi, "s" + r) - getattr(lo, "s" + r)) / (2 * h)
        np.testing.assert_allclose(fd, getattr(mid, "ds" + r), rtol=1e-6, atol=1e-6)
        fd2 = (getattr(hi, "ds" + r) - getattr(lo, "ds" + r)) / (2 * h)
        np.testing.assert_allclose(fd2, getattr(mid, "dds" + r), rtol=1e-6, atol=1e-4)
    # the velocity is continuous at every knot (from both sides), the knots are hit
    knots = curve.breakpoints[1:-1]
    left, right = curve.evaluate(knots - 1e-12), curve.evaluate(knots)
    np.testing.assert_allclose(left.ds1, right.ds1, atol=1e-8)
    np.testing.assert_allclose(left.ds2, right.ds2, atol=1e-8)
    np.testing.assert_allclose(right.s1, curve.s[0, 1:-1], atol=1e-15)
    assert np.all(np.diff(smp.s1) >= 0) and np.all(np.diff(smp.s2) >= 0)
    assert smp.s1[-1] == 1.0 and smp.s2[-1] == 1.0


def test_a_robot_at_rest_stays_exactly_put():
    curve = _pair()
    T = curve.makespan
    # robot 2 waits the first two steps, robot 1 rests after step 6
    smp = curve.evaluate(np.linspace(0.0, 2 * curve.dt / T, 50))
    np.testing.assert_array_equal(smp.s2, 0.0)
    np.testing.assert_array_equal(smp.ds2, 0.0)
    smp = curve.evaluate(np.linspace(6 * curve.dt / T, 1.0, 50))
    np.testing.assert_array_equal(smp.s1, 1.0)
    np.testing.assert_array_equal(smp.ds1, 0.0)


def test_a_step_ending_at_rest_stays_below_its_end_to_the_last_bit():
    """Near rest s(t) is flat: rounded it would reach the knot early (a corner there shows
    its other side). Inside a step the position stays below the step's end."""
    curve = _pair()
    T = curve.makespan
    end = 6 * curve.dt / T  # robot 1 arrives at s = 1 at rest
    sigma = np.array([end])
    before = []
    for _ in range(200):
        sigma = np.nextafter(sigma, -np.inf)
        before.append(sigma[0])
    s1 = curve.evaluate(np.array(before)).s1
    assert np.all(s1 < 1.0)


@pytest.mark.parametrize(("change", "match"), [
    (lambda s, v: (s * 1.0, -v), "≥ 0"),
    (lambda s, v: (s[:, ::-1], v), "from 0 to 1"),
    (lambda s, v: (s + np.where(np.arange(s.shape[1]) == 3, 1e-9, 0.0), v), "next knot"),
    (lambda s, v: (s, v * 1.01), "next knot"),
    (lambda s, v: (s[:1], v[:1]), "shape"),
])
def test_bad_steps_are_refused(change, match):
    curve = _pair()
    s, v = change(np.array(curve.s), np.array(curve.v))
    with pytest.raises(CurveError, match=match):
        StepCurve(curve.dt, s, v, "bad")


def test_a_bad_time_step_is_refused():
    curve = _pair()
    for dt in (0.0, -1.0, float("nan")):
        with pytest.raises(CurveError, match="positive time step"):
            StepCurve(dt, curve.s, curve.v, "bad")
