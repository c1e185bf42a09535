"""GL1, the paper's analytic collision region, against independent computations.

Oracles: direct evaluation of the same linear-elbow model per cell, Cramer's rule checked by
substitution, shapely's segment intersection, and the exact (per-cell IK) end links.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from coordspace import Arc, CartesianPath, Line, Link, PlanarArm, RobotTask, Scenario
from coordspace.cspace.end_links import (
    RegionGridError,
    end_link_intersection_region,
    inside_unit_indices,
)
from coordspace.cspace.gl1 import AnalyticMethodError, gl1_model, gl1_region, gl1_sampled_region
from coordspace.cspace.gl1_compare import compare_methods
from coordspace.cspace.gl1_curves import BoundaryCurve, boundary_curves
from coordspace.exceptions import CoordspaceError, ModelError
from coordspace.io import demo_scenario_path, load_scenario


def _arm(name, base, lengths=(0.5, 0.4), elbow="positive"):
    return PlanarArm(links=tuple(Link(x, 2.0) for x in lengths),
                     torque_limits=tuple(10.0 for _ in lengths), base=base, elbow=elbow,
                     name=name)


def _scenario(base2, path1, path2, elbows=("positive", "positive")):
    r1 = RobotTask(_arm("one", (0.0, 0.0), elbow=elbows[0]), path1)
    r2 = RobotTask(_arm("two", base2, elbow=elbows[1]), path2)
    sc = Scenario((r1, r2))
    sc.joint_paths  # noqa: B018 - validate reach and singularities now
    return sc


def _random_scenario(seed):
    """Straight paths between two 0.5 + 0.4 m arms whose end links do intersect."""
    rng = np.random.default_rng(seed)
    while True:
        base2 = np.array([rng.uniform(0.6, 1.1), rng.uniform(-0.5, 0.5)])
        w1, w2 = base2 / 2 + rng.uniform(-0.45, 0.45, (2, 2, 2))
        elbows = tuple(rng.choice(["positive", "negative"], 2))
        try:
            sc = _scenario(base2, CartesianPath.from_waypoints(w1),
                           CartesianPath.from_waypoints(w2), elbows)
        except CoordspaceError:
            continue
        if 0.03 < gl1_sampled_region(sc, 40).area < 0.6:
            return sc


def _polyline_scenario():
    """Two pieces per robot (Fig. 6): four sub-squares; the elbows sweep widely."""
    p1 = CartesianPath.from_waypoints([(0.66, 0.37), (0.40, 0.05), (0.13, -0.33)])
    p2 = CartesianPath.from_waypoints([(0.77, 0.08), (0.50, -0.20), (0.16, -0.24)])
    return _scenario((0.81, 0.2), p1, p2)


def _wide_sweep_scenario():
    """One straight piece each; the elbows leave their chords by 0.27 m and 0.33 m."""
    return _scenario((0.81, 0.2), CartesianPath.from_waypoints([(0.66, 0.37), (0.13, -0.33)]),
                     CartesianPath.from_waypoints([(0.77, 0.08), (0.16, -0.24)]))


SCENARIOS = {
    "demo": lambda: load_scenario(demo_scenario_path()),
    "random-1": lambda: _random_scenario(1),
    "random-2": lambda: _random_scenario(2),
    "random-5": lambda: _random_scenario(5),
    "polyline": _polyline_scenario,
}


@pytest.fixture(scope="module", params=sorted(SCENARIOS))
def scenario(request):
    return SCENARIOS[request.param]()


def _near_boundary(mask):
    """Cells with an 8-neighbour of the other class."""
    padded = np.pad(mask, 1, mode="edge")
    out = np.zeros_like(mask)
    r1, r2 = mask.shape
    for di in (0, 1, 2):
        for dj in (0, 1, 2):
            out |= padded[di:di + r1, dj:dj + r2] != mask
    return out


def _cells_crossed(curves, shape):
    out = np.zeros(shape, dtype=bool)
    for curve in curves:
        pts = curve.points(8 * max(shape))
        pts = pts[~np.isnan(pts[:, 0])]
        i = np.clip((pts[:, 0] * shape[0]).astype(int), 0, shape[0] - 1)
        j = np.clip((pts[:, 1] * shape[1]).astype(int), 0, shape[1] - 1)
        out[i, j] = True
    return out


# ------------------------------------------------------------------ (a) analytic = sampled
@pytest.mark.parametrize("refinement", [1, 2])
def test_analytic_region_equals_sampled_model(scenario, refinement):
    resolution = (157, 143)  # unequal, to catch a transposed mask
    analytic = gl1_region(scenario, resolution, refinement)
    sampled = gl1_sampled_region(scenario, resolution, refinement)
    assert analytic.mask.shape == (157, 143)
    assert sampled.area > 0.01
    differ = analytic.mask != sampled.mask
    assert differ.mean() <= 0.005
    adjacent = _near_boundary(sampled.mask) | _cells_crossed(analytic.boundary_curves, differ.shape)
    assert np.all(adjacent[differ])
    assert analytic.scanline_area == pytest.approx(analytic.area, abs=0.01)


def test_scanline_intervals_are_exact(scenario):
    model = gl1_model(scenario, 1)
    rng = np.random.default_rng(7)
    fine = np.linspace(0.0, 1.0, 4001)
    for s1 in rng.uniform(0, 1, 12):
        intervals = model.intervals(s1)
        # every interval end is on u or v = 0 or 1 (or on the edge of the CS)
        for e in intervals.ravel():
            if 1e-12 < e < 1 - 1e-12:
                nu, nv, det = model.indices(s1, e)
                u, v = nu / det, nv / det
                assert min(abs(u), abs(u - 1), abs(v), abs(v - 1)) < 1e-8
        # membership agrees with u, v evaluated on a fine scanline, away from the ends
        inside = inside_unit_indices(*model.indices(np.full_like(fine, s1), fine))
        in_intervals = np.zeros_like(inside)
        for a, b in intervals:
            in_intervals |= (fine >= a) & (fine <= b)
        far = np.min(np.abs(fine[:, None] - intervals.ravel()[None, :]), axis=1, initial=1.0) > 1e-9
        assert np.array_equal(inside[far], in_intervals[far])


# ------------------------------------------------------------------ (b) u, v: Cramer and shapely
def test_indices_solve_the_intersection_and_agree_with_shapely(scenario):
    model = gl1_model(scenario, 2)
    rng = np.random.default_rng(11)
    s1, s2 = rng.uniform(0, 1, 400), rng.uniform(0, 1, 400)
    p1, q1 = model.points(0, s1)
    p2, q2 = model.points(1, s2)
    nu, nv, det = model.indices(s1, s2)
    u, v = nu / det, nv / det
    np.testing.assert_allclose(p1 + u[:, None] * (q1 - p1), p2 + v[:, None] * (q2 - p2),
                               atol=1e-9 * (1 + np.abs(np.c_[u, v]).max()))
    # the sub-square polynomials give the same u, v
    for k in range(0, 400, 37):
        sq = next(sq for sq in model.subsquares if sq.s1_range[0] <= s1[k] <= sq.s1_range[1]
                  and sq.s2_range[0] <= s2[k] <= sq.s2_range[1])
        np.testing.assert_allclose(sq.indices(s1[k], s2[k]), (u[k], v[k]), rtol=1e-9, atol=1e-9)
    hits = 0
    for k in range(400):
        hit = LineString([p1[k], q1[k]]).intersection(LineString([p2[k], q2[k]]))
        margin = min(u[k], 1 - u[k], v[k], 1 - v[k])
        if margin > 1e-7:
            hits += 1
            assert isinstance(hit, Point)
            np.testing.assert_allclose(hit.coords[0], p1[k] + u[k] * (q1[k] - p1[k]), atol=1e-9)
        elif margin < -1e-7:
            assert hit.is_empty
    assert hits >= 4


def test_exact_reference_agrees_with_shapely(scenario):
    region = end_link_intersection_region(scenario, (31, 29))
    pts1 = scenario.joint_paths[0].points(region.s1)
    pts2 = scenario.joint_paths[1].points(region.s2)
    assert region.mask.any()
    for i in range(31):
        a = LineString(pts1[i, 1:])
        for j in range(29):
            b = LineString(pts2[j, 1:])
            if a.distance(b) > 1e-9 or region.mask[i, j]:
                assert region.mask[i, j] == a.intersects(b)


# ------------------------------------------------------------------ (c) explicit curves
def test_boundary_curves_satisfy_their_equations(scenario):
    for refinement in (1, 3):
        model = gl1_model(scenario, refinement)
        assert len(model.boundary_curves) >= 4 * len(model.subsquares)
        checked = 0
        for curve in model.boundary_curves:
            pts = curve.points(64)
            pts = pts[~np.isnan(pts[:, 0])]
            if not len(pts):
                continue
            nu, nv, det = model.indices(pts[:, 0], pts[:, 1])
            index = (nu if curve.kind[0] == "u" else nv) / det
            ok = np.abs(det) > 1e-6 * np.abs(det).max()
            np.testing.assert_allclose(index[ok], float(curve.kind[-1]), atol=1e-9)
            # the eq. 19 coefficients give the same curve
            x = pts[:, 1] if curve.solved_for == "s1" else pts[:, 0]
            form = curve.F * x**2 + curve.A * x + curve.B + curve.E / (curve.C * x + curve.D)
            np.testing.assert_allclose(form, curve.evaluate(x), rtol=1e-7, atol=1e-7)
            checked += 1
        assert checked >= 2


def test_fig5_curve():
    curve = BoundaryCurve.from_coefficients("v=1", "s2", A=1.0, B=0.5, C=1.0, D=0.5, E=0.1)
    x = np.linspace(0, 1, 11)
    np.testing.assert_allclose(curve.evaluate(x), x + 0.5 + 0.1 / (x + 0.5), rtol=1e-14)
    assert (curve.A, curve.B, curve.C, curve.D) == pytest.approx((1.0, 0.5, 1.0, 0.5))
    assert curve.E == pytest.approx(0.1)
    assert curve.asymptote == pytest.approx(-0.5)
    assert curve.free_variable == "s1"


def test_degenerate_curves():
    zero = np.zeros((3, 3))
    # u does not depend on s1: (s2 - 0.3)(s2 - 0.6) = 0 gives two lines s2 = const
    nu = zero.copy()
    nu[0] = (0.18, -0.9, 1.0)
    lines = [c for c in boundary_curves(nu, zero, zero, (0, 1), (0, 1)) if c.kind == "u=0"]
    assert sorted(c.evaluate(0.5) for c in lines) == pytest.approx([0.3, 0.6])
    assert all(c.solved_for == "s2" and c.A == 0 and c.E == 0 for c in lines)
    # C = 0: 2 s1 + s2² - 0.5 = 0, a parabola s1 = 0.25 - s2²/2
    nu = zero.copy()
    nu[1, 0], nu[0, 2], nu[0, 0] = 2.0, 1.0, -0.5
    (curve,) = [c for c in boundary_curves(nu, zero, zero, (0, 1), (0, 1)) if c.kind == "u=0"]
    assert (curve.C, curve.E, curve.asymptote) == (0.0, 0.0, None)
    assert (curve.F, curve.A, curve.B) == pytest.approx((-0.5, 0.0, 0.25))
    # E = 0: (s2 - 0.4)(s1 - s2) = 0 is the line s1 = s2 and the line s2 = 0.4
    nu = zero.copy()
    nu[1, 0], nu[1, 1], nu[0, 1], nu[0, 2] = -0.4, 1.0, 0.4, -1.0
    curves = [c for c in boundary_curves(nu, zero, zero, (0, 1), (0, 1)) if c.kind == "u=0"]
    assert len(curves) == 2
    assert curves[0].evaluate(0.7) == pytest.approx(0.7)
    assert (curves[1].solved_for, curves[1].evaluate(0.1)) == ("s2", pytest.approx(0.4))
    # an index identically 0 has no curve
    assert boundary_curves(zero, zero, zero, (0, 1), (0, 1)) == ()


# ------------------------------------------------------------------ sub-squares, refinement
def test_polyline_gives_nxm_subsquares():
    sc = _polyline_scenario()
    model = gl1_model(sc, 1)
    assert [sq.pieces for sq in model.subsquares] == [(0, 0), (0, 1), (1, 0), (1, 1)]
    np.testing.assert_allclose(model.knots[0], sc.robots[0].path.breakpoints)
    model3 = gl1_model(sc, 3)
    assert len(model3.subsquares) == 36
    assert {sq.pieces for sq in model3.subsquares} == {(0, 0), (0, 1), (1, 0), (1, 1)}
    assert set(sc.robots[1].path.breakpoints) <= set(model3.knots[1])


@pytest.mark.parametrize("refinement", [1, 4])
def test_elbow_is_exact_at_the_knots_and_the_end_effector_everywhere(refinement):
    sc = _polyline_scenario()
    model = gl1_model(sc, refinement)
    for r, task in enumerate(sc.robots):
        knots = model.knots[r]
        assert len(knots) == 2 * refinement + 1
        exact = task.joint_path.points(knots)
        np.testing.assert_allclose(model.elbow[r], exact[:, 1], atol=1e-12)
        _, q = model.points(r, knots)
        np.testing.assert_allclose(q, exact[:, 1], atol=1e-12)
        s = np.linspace(0, 1, 101)
        np.testing.assert_allclose(model.points(r, s)[0], task.path.position(s), atol=1e-12)


# ------------------------------------------------------------------ (d) error falls as 1/K²
@pytest.mark.parametrize(("make", "coarse"),
                         [(_wide_sweep_scenario, 0.5), (SCENARIOS["demo"], 0.05)])
def test_refinement_error_falls_like_inverse_square(make, coarse):
    sc = make()
    cmp = compare_methods(sc, 200, refinements=(1, 2, 4, 8, 16), repeats=1)
    errors = [cmp.analytic(k).symmetric_difference for k in (1, 2, 4, 8, 16)]
    assert errors[0] > coarse * cmp.reference.area  # the paper's K = 1 is coarse here
    assert all(b < a for a, b in itertools.pairwise(errors))
    assert errors[4] < errors[2] / 8
    assert cmp.analytic(16).relative_error(cmp.reference.area) < 0.02
    sampled = next(m for m in cmp.methods if m.method == "sampled")
    assert sampled.area == pytest.approx(cmp.analytic(1).area, abs=0.005)
    assert "analytic" in cmp.table()
    with pytest.raises(ModelError, match="refinement"):
        cmp.analytic(3)


# ------------------------------------------------------------------ (e) what GL1 cannot do
def test_arc_paths_are_refused():
    arc = CartesianPath((Line((0.6, 0.3), (0.6, 0.0)), Arc((0.45, 0.0), 0.15, 0.0, -math.pi / 2)))
    sc = _scenario((0.9, 0.0), arc, CartesianPath.from_waypoints([(0.7, 0.2), (0.3, -0.1)]))
    for method in (gl1_region, gl1_sampled_region, compare_methods):
        with pytest.raises(AnalyticMethodError, match="straight") as info:
            method(sc, 20)
        assert (info.value.robot, info.value.field, info.value.value) == (
            "one", "path.pieces[1]", "Arc")
        assert isinstance(info.value, CoordspaceError)
    assert end_link_intersection_region(sc, 20).mask.shape == (20, 20)  # the reference copes


def test_other_arms_and_bad_arguments_are_refused():
    three = RobotTask(_arm("three", (0, 0), lengths=(0.3, 0.3, 0.3)),
                      CartesianPath.from_waypoints([(0.5, 0.2), (0.4, -0.2)]))
    sc = Scenario((three, _wide_sweep_scenario().robots[1]))
    with pytest.raises(AnalyticMethodError, match="2-link") as info:
        gl1_region(sc, 10)
    assert info.value.value == 3
    demo = load_scenario(demo_scenario_path())
    for bad in (0, 1.5, True):
        with pytest.raises(ModelError, match="refinement"):
            gl1_region(demo, 10, bad)
    for bad in (0, (10,), (10, -1)):
        with pytest.raises(ModelError, match="resolution"):
            gl1_region(demo, bad)
    with pytest.raises(RegionGridError):
        gl1_region(demo, 10).symmetric_difference(gl1_region(demo, 12))


# ------------------------------------------------------------------ figures
def test_figures_return_their_artists():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coordspace.viz.boundary import plot_boundary_curve, plot_gl1_boundaries

    region = gl1_region(_polyline_scenario(), 60, 2)
    fig, (a, b, c) = plt.subplots(1, 3)
    assert len(plot_gl1_boundaries(region, ax=a)) >= 4
    assert len(plot_gl1_boundaries(region, ax=b, active_only=True, show_region=False)) >= 4
    curve = BoundaryCurve.from_coefficients("v=1", "s2", 1.0, 0.5, 1.0, 0.5, 0.1)
    artists = plot_boundary_curve(curve, ax=c)
    assert len(artists) == 4  # curve, oblique and vertical asymptotes, sub-square
    assert c.get_xlim()[0] < -0.5 < c.get_xlim()[1]
    plt.close(fig)
