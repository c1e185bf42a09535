"""Mixed passing orders: the waits-at-rest-points curve, its motions and the lower bound."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.cspace import clearance_along, map_coordination_space
from coordspace.curves import MotionCurve, WaitCurve
from coordspace.exceptions import CurveError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import exact_trajectory, plan, solo_motions
from coordspace.planning.mixed import mixed_orders
from coordspace.scenes import scenes


@pytest.fixture(scope="module")
def multi():
    """Two zig-zag scenes (corners: rest points) and one of arcs, each needing coordination."""
    found = [s for s in scenes(8, "multi") if "wp" in s.label][:2]
    found += [s for s in scenes(8, "multi") if "arc" in s.label][:1]
    return [(s, solo_motions(s.scenario)) for s in found]


def _rest_times(solos):
    out = []
    for solo in solos:
        tr = solo.trajectory
        k = np.searchsorted(tr.solution.sigma, tr.system.stops)
        out.append(tr.t[k])
    return tuple(out)


def test_start_waits_alone_are_the_delayed_motion():
    solos = solo_motions(load_scenario(demo_scenario_path()))
    delayed = MotionCurve(solos, (0.0, 0.031), "delay")
    waits = WaitCurve(solos, (np.array([]), np.array([])), ((0.0,), (0.031,)), "waits")
    sigma = np.linspace(0.0, 1.0, 4001)
    a, b = delayed.evaluate(sigma), waits.evaluate(sigma)
    for name in ("s1", "s2", "ds1", "ds2", "dds1", "dds2"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(delayed.breakpoints, waits.breakpoints)


def test_waits_at_corners_keep_the_solo_motion_and_rest(multi):
    scene, solos = multi[0]
    rest = _rest_times(solos)
    assert len(rest[0]) + len(rest[1]) >= 2, "a zig-zag scene has corners"
    waits = tuple(tuple(0.01 * (k + 1) for k in range(len(r) + 1)) for r in rest)
    curve = WaitCurve(solos, rest, waits, "waits")
    assert curve.makespan == pytest.approx(max(so.duration + sum(w)
                                               for so, w in zip(solos, waits, strict=True)))
    T = curve.makespan
    for r, solo in enumerate(solos):
        tau = np.concatenate(([0.0], rest[r]))
        shift = np.cumsum(waits[r])
        for j in range(len(tau)):
            # during the wait at rest point j the robot stands at its corner
            arrive = tau[j] + (shift[j - 1] if j else 0.0)
            t = np.linspace(arrive, arrive + waits[r][j], 7)[1:-1]
            smp = curve.evaluate(t / T)
            s = (smp.s1, smp.s2)[r]
            ds = (smp.ds1, smp.ds2)[r]
            np.testing.assert_allclose(s, solo.trajectory.solution.sigma[
                np.searchsorted(solo.trajectory.t, tau[j])], atol=1e-15)
            np.testing.assert_array_equal(ds, 0.0)
            # between rest points it is the solo motion, shifted
            end = tau[j + 1] if j + 1 < len(tau) else solo.duration
            local = np.linspace(tau[j], end, 9)[1:-1]
            smp = curve.evaluate((local + shift[j]) / T)
            own = solo.trajectory.at_time(local)
            np.testing.assert_allclose((smp.s1, smp.s2)[r], own.sigma, atol=1e-12)
            np.testing.assert_allclose((smp.ds1, smp.ds2)[r], own.dsigma * T, rtol=1e-9,
                                       atol=1e-9)
    # the curve's derivatives are those of its points (central differences)
    sigma = np.linspace(0.001, 0.999, 3001)
    h = 1e-7
    hi, lo, mid = curve.evaluate(sigma + h), curve.evaluate(sigma - h), curve.evaluate(sigma)
    for name in ("s1", "s2"):
        fd = (getattr(hi, name) - getattr(lo, name)) / (2 * h)
        np.testing.assert_allclose(fd, getattr(mid, "d" + name), atol=1e-4 * T)
    trajectory = exact_trajectory(scene.scenario, curve)
    assert trajectory.audit().passed
    assert trajectory.duration == pytest.approx(T, rel=1e-6)


def test_bad_waits_are_refused(multi):
    _, solos = multi[0]
    rest = _rest_times(solos)
    with pytest.raises(CurveError, match="must hold"):
        WaitCurve(solos, rest, ((0.0,), (0.0,) * (len(rest[1]) + 2)), "x")
    with pytest.raises(CurveError, match="finite and ≥ 0"):
        WaitCurve(solos, rest, ((-0.1,) + (0.0,) * len(rest[0]), (0.0,) * (len(rest[1]) + 1)),
                  "x")


def test_the_bound_holds_for_every_clear_motion_found(multi):
    rng = np.random.default_rng(7)
    for scene, solos in multi:
        cmap = map_coordination_space(scene.scenario, resolution=150)
        found = mixed_orders(cmap.space, cmap, solos)
        bound = found.lower_bound()
        t_lb = max(s.optimum for s in solos)
        assert bound >= t_lb * (1 - 1e-12)
        assert found.best is not None and found.best.makespan >= bound
        for a in found.assignments:
            # every waits motion is certified clear, independently, and executable
            assert clearance_along(cmap.space, a.curve, tolerance=1e-9).is_clear(
                cmap.space.safety_margin)
            assert a.makespan >= bound * (1 - 1e-12)
        # random clear motions (random waits at the rest points, about the best ones and
        # any) never beat it
        rest = _rest_times(solos)
        beaten = clear = 0
        for k in range(80):
            spread = 0.01 if k % 2 else 0.1
            waits = tuple(tuple(max(0.0, w + rng.normal(0.0, spread)) for w in ws)
                          for ws in found.best.waits)
            curve = WaitCurve(solos, rest, waits, "random")
            d = cmap.space.distance(*curve(np.linspace(0.0, 1.0, 4001))).distance
            if d.min() > cmap.space.safety_margin:
                clear += 1
                beaten += curve.makespan < bound * (1 - 1e-9)
        assert beaten == 0 and clear >= 3, (scene.label, clear)


def test_the_planner_takes_the_best_mixed_order(multi):
    for scene, _ in multi:
        result = plan(scene.scenario)
        assert result.mixed is not None
        best_waits = result.mixed.best
        assert result.best.makespan <= best_waits.makespan * (1 + 1e-9)
        assert result.best.makespan >= result.optimum_bound * (1 - 1e-12)
        assert result.best.makespan <= 1.01 * result.optimum_bound
        assert result.best.trajectory.audit().passed
        if result.best.curve is best_waits.curve or "waits" in result.best.note:
            # the motion passes each component in the order of its assignment
            assert result.passing_orders == best_waits.leaders
        assert "order" in result.order_lines()[0]
        # one comparison row per assignment: its makespan above its own bound, which is
        # never below the overall one
        waits = [row for row in result.rows if row.method.startswith("waits (orders")]
        assert len(waits) == len(result.mixed.assignments) >= 1
        for row in waits:
            assert result.optimum_bound * (1 - 1e-12) <= row.lower_bound_s
            assert row.lower_bound_s <= row.makespan_s * (1 + 1e-12)


def test_clusters_of_the_bound_are_connected_in_collision(multi):
    from coordspace.planning.relaxation import _certified_clusters

    scene, _ = multi[0]
    cmap = map_coordination_space(scene.scenario, resolution=150)
    dmap, space = cmap.distance_map, cmap.space
    labels, count = _certified_clusters(space, dmap)
    assert 1 <= count <= 8
    # every proven point of a cluster is in collision; neighbours of one cluster are
    # joined through the collision region (checked on 2001 samples of their segment)
    assert np.all(dmap.distance[labels > 0] <= dmap.safety_margin)
    rng = np.random.default_rng(3)
    i, j = np.nonzero(labels > 0)
    checked = 0
    for k in rng.permutation(len(i))[:400]:
        for di, dj in ((1, 0), (0, 1), (1, 1)):
            a, b = i[k] + di, j[k] + dj
            if a < labels.shape[0] and b < labels.shape[1] and labels[a, b] == labels[i[k], j[k]]:
                frac = np.linspace(0.0, 1.0, 2001)
                s1 = dmap.s1[i[k]] + (dmap.s1[a] - dmap.s1[i[k]]) * frac
                s2 = dmap.s2[j[k]] + (dmap.s2[b] - dmap.s2[j[k]]) * frac
                assert space.distance(s1, s2).distance.max() <= dmap.safety_margin
                checked += 1
    assert checked > 100


def test_a_robot_arriving_at_its_corner_is_before_it_to_the_last_bit(multi):
    """Near a stop s(t) is flat: rounded, it reaches the corner before the robot does.

    The instants just before the arrival must still see s below the corner (the path's piece
    the robot is on, with its tangent), else the approach's s̈ meets the next piece's tangent
    and the motion is slowed down for a torque it never needs (a 31% slower motion on one
    scene). Checked on the 64 floating-point σ before every arrival at a corner.
    """
    for scene, solos in multi:
        rest = _rest_times(solos)
        curve = WaitCurve(solos, rest, tuple((0.0,) * (len(r) + 1) for r in rest), "waits")
        T = curve.makespan
        for r in (0, 1):
            corners = solos[r].trajectory.solution.sigma[
                np.searchsorted(solos[r].trajectory.t, rest[r])]
            for tau, corner in zip(rest[r], corners, strict=True):
                sigma = np.array([tau / T])
                before = []
                for _ in range(64):
                    sigma = np.nextafter(sigma, -np.inf)
                    before.append(sigma[0])
                s = (curve.evaluate(np.array(before)).s1,
                     curve.evaluate(np.array(before)).s2)[r]
                assert np.all(s < corner), (scene.label, r, corner, s.max())
        assert exact_trajectory(scene.scenario, curve).solution.info.time_stretch \
            == pytest.approx(1.0, abs=1e-6), scene.label
