"""The figures a newcomer reads: legends that explain every line and cover nothing, colour
bars, unclipped markers, views limited to the data, a phase plane that shows the motion,
names as written (any script), a pace readout equal to what the GIF plays, and the budget
checked before an animation is rendered."""

from __future__ import annotations

import io
import logging
import re
import warnings

import matplotlib.pyplot as plt
import numpy as np
import pytest
import yaml

from coordspace.budget import Budget
from coordspace.cspace import map_coordination_space
from coordspace.cspace.gl1 import gl1_region
from coordspace.cspace.gl1_curves import BoundaryCurve
from coordspace.exceptions import ModelError, ResourceLimitError
from coordspace.io import demo_scenario_path, load_scenario, scenario_from_dict
from coordspace.planning import plan, solo_velocity_limits
from coordspace.viz import workspace
from coordspace.viz.animation import animate
from coordspace.viz.boundary import plot_boundary_curve, plot_gl1_boundaries
from coordspace.viz.cspace import plot_cspace, plot_dr_space
from coordspace.viz.movie import estimate_movie, frame_interval
from coordspace.viz.timing import (
    plot_curve_phase_plane,
    plot_path_speeds,
    plot_phase_plane,
    plot_torques,
)
from coordspace.viz.workspace import plot_workspace
from coordspace.workflow import save_animation

CJK = ("机械臂甲", "ロボット乙")
GLYPH = re.compile(r"Glyph \d+ .* missing from font")


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(demo_scenario_path())


@pytest.fixture(scope="module")
def cmap(scenario):
    return map_coordination_space(scenario, resolution=80)


@pytest.fixture(scope="module")
def gl1(scenario):
    return gl1_region(scenario, resolution=80)


@pytest.fixture(scope="module")
def planned(scenario):
    """The planner's choice for the demo: a motion curve parameterised by time."""
    return plan(scenario, resolution=80, gridpoints=300)


@pytest.fixture(scope="module")
def renamed():
    """The demo with CJK robot names and an emoji in the scenario's name."""
    data = yaml.safe_load(demo_scenario_path().read_text(encoding="utf-8"))
    data["name"] = "演示 🤖 demo"
    for robot, name in zip(data["robots"], CJK, strict=True):
        robot["name"] = name
    return scenario_from_dict(data)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _draw(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _animate(*args, **kwargs):
    """animate(), drawn once as a viewer would (an animation never drawn warns when
    collected)."""
    anim = animate(*args, **kwargs)
    anim.scene.figure.canvas.draw()
    return anim


def _cspace_figure(cmap, gl1):
    """cspace.png as ``coordspace map`` draws it: the map, then GL1 with legend=False."""
    fig, ax = plt.subplots(figsize=(6, 5.5))
    curves = {"s2 = s1": lambda x: (x, x), "s2 = s1²": lambda x: (x, x**2),
              "certified free, widest clearance": cmap.monotone.points}
    plot_cspace(cmap.distance_map, ax=ax, curves=curves, certificate=cmap.certificate)
    plot_gl1_boundaries(gl1, ax=ax, show_region=False, active_only=True, legend=False)
    return fig, ax, curves


# ------------------------------------------------------------------ cspace.png
def test_cspace_legend_lies_outside_and_names_every_line(cmap, gl1):
    fig, ax, curves = _cspace_figure(cmap, gl1)
    renderer = _draw(fig)
    legend = ax.get_legend()
    box, axes_box = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
    assert box.y1 <= axes_box.y0  # under the axes: it covers no cell of the region
    tick_labels = [t.get_window_extent(renderer) for t in ax.get_xticklabels() if t.get_text()]
    assert all(not box.overlaps(t) for t in tick_labels)
    assert not box.overlaps(ax.xaxis.label.get_window_extent(renderer))
    tight = fig.get_tightbbox(renderer).transformed(fig.dpi_scale_trans)  # inches → px
    assert tight.x0 <= box.x0 and box.x1 <= tight.x1 and tight.y0 <= box.y0  # saved whole
    labels = [t.get_text() for t in legend.get_texts()]
    for expected in ("collision region d ≤ d0", "its boundary d = d0", "uncertain cells",
                     "start (0, 0)", "goal (1, 1)", *curves):
        assert any(label.startswith(expected) for label in labels), (expected, labels)
    assert any(label.startswith("GL1 boundary") for label in labels)  # GL1 joins the legend
    drawn = [line for line in ax.get_lines() if len(line.get_xdata())]
    for line in drawn:  # every line on the map has its entry
        assert line.get_label() in labels, line.get_label()
    assert ax.get_title().startswith("coordination space")  # GL1 kept the map's title


def test_cspace_colour_bar_in_mm(cmap):
    fig, ax = plt.subplots()
    plot_cspace(cmap.distance_map, ax=ax)
    _draw(fig)
    (bar_ax,) = [a for a in fig.axes if a is not ax]
    assert "[mm]" in bar_ax.get_ylabel()
    (shading,) = [im for im in ax.get_images() if im.colorbar is not None]
    free = cmap.distance_map.distance[~cmap.distance_map.collision]
    np.testing.assert_allclose(shading.norm.vmin, free.min() * 1000)
    np.testing.assert_allclose(shading.norm.vmax, free.max() * 1000)
    # the bar is as tall as the (square) map
    renderer = fig.canvas.get_renderer()
    a, b = ax.get_window_extent(renderer), bar_ax.get_window_extent(renderer)
    assert abs(a.height - b.height) < 2 and b.x0 >= a.x1


def test_start_and_goal_are_not_clipped(cmap):
    _fig, ax = plt.subplots()
    plot_cspace(cmap.distance_map, ax=ax, show_distance=False)
    markers = {line.get_label(): line for line in ax.get_lines()}
    for label, xy in (("start (0, 0)", (0, 0)), ("goal (1, 1)", (1, 1))):
        line = markers[label]
        assert line.get_clip_on() is False
        assert (line.get_xdata()[0], line.get_ydata()[0]) == xy
        assert line.get_zorder() > 2  # over the region and the curves


def test_names_label_the_axes(cmap):
    fig, ax = plt.subplots()
    plot_cspace(cmap.distance_map, ax=ax, names=("left $1", "right"), legend="inside")
    assert "robot 1 (left \\$1)" in ax.get_xlabel() and "robot 2 (right)" in ax.get_ylabel()
    _draw(fig)  # a "$" does not start mathtext


def test_dr_space_has_a_colour_bar(cmap):
    fig = plt.figure()
    plot_dr_space(cmap.distance_map, ax=fig.add_subplot(projection="3d"))
    assert any("d [m]" in a.get_ylabel() for a in fig.axes[1:])


# ------------------------------------------------------------------ boundary.png
def test_boundary_view_stays_on_the_data(gl1):
    for curve in gl1.boundary_curves:
        fig, ax = plt.subplots()
        artists = plot_boundary_curve(curve, ax=ax)
        lo, hi = curve.free_range
        slo, shi = curve.solved_range
        width, height = hi - lo, shi - slo
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        assert lo - 0.65 * width <= x0 <= lo and hi <= x1 <= hi + 0.65 * width, curve.kind
        assert slo - 1.1 * height <= y0 <= slo and shi <= y1 <= shi + 1.1 * height, curve.kind
        legend = ax.get_legend()
        assert legend is not None
        labels = [t.get_text() for t in legend.get_texts()]
        for artist in artists:
            assert artist.get_label() in labels
        renderer = _draw(fig)
        assert legend.get_window_extent(renderer).y1 <= ax.get_window_extent(renderer).y0
        plt.close(fig)


def test_boundary_demo_curve_of_the_cli_does_not_run_to_its_far_asymptote(gl1):
    curve = next(c for c in gl1.boundary_curves if c.kind == "v=1")
    assert curve.asymptote > 2  # the old view ran to s1 = 3.5
    _fig, ax = plt.subplots()
    plot_boundary_curve(curve, ax=ax)
    assert ax.get_xlim()[1] < 1.1
    assert "asymptotes outside the view" in ax.get_title()


def test_boundary_near_asymptote_is_shown_with_both_branches():
    curve = BoundaryCurve.from_coefficients("v=1", "s2", 1.0, 0.5, 1.0, 0.5, 0.1)
    _fig, ax = plt.subplots()
    artists = plot_boundary_curve(curve, ax=ax)
    assert ax.get_xlim()[0] < -0.5 < ax.get_xlim()[1]
    assert any("vertical asymptote" in a.get_label() for a in artists)


# ------------------------------------------------------------------ phase_plane.png
def test_phase_plane_shows_each_robot_moving(planned):
    tr = planned.best.trajectory
    assert np.ptp(tr.knots.dsigma) < 1e-6  # σ̇ constant: the old figure was a flat line
    _fig, ax = plt.subplots(figsize=(7, 3.5), sharex=True)  # as `coordspace plan` calls it
    plot_phase_plane(tr, ax, limits=solo_velocity_limits(tr.system.scenario))
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    motions = [line for line in ax.get_lines() if line.get_label().endswith(": motion")]
    assert len(motions) == 2
    for r, line in enumerate(motions):
        s, ds = line.get_xdata(), line.get_ydata()
        assert s.min() == pytest.approx(0, abs=1e-9) and s.max() == pytest.approx(1)
        assert np.ptp(ds) > 1.0  # accelerates from rest, brakes to rest
        assert ds[0] == pytest.approx(0, abs=1e-9) and ds[-1] == pytest.approx(0, abs=1e-6)
        assert f"robot {r + 1} ({tr.robots[r].name}): motion" in labels
    assert sum(label.endswith("velocity limit alone") for label in labels) == 2


def test_motion_stays_under_each_robots_limit_alone(planned):
    """Robot r's own limits involve s_r alone: no coordination exceeds its solo MVC."""
    tr = planned.best.trajectory
    s, cap = solo_velocity_limits(tr.system.scenario, n=801)
    dense = tr.dense(16)
    touched = []
    for r, robot in enumerate(dense.robots):
        bound = np.interp(robot.s, s, cap[r])
        assert np.all(robot.ds <= bound * (1 + 2e-3) + 1e-9), r
        touched.append(np.max(robot.ds / bound))
    assert max(touched) > 0.99  # a time-optimal motion runs at a limit somewhere


def test_curve_phase_plane_is_still_there(planned):
    _fig, ax = plt.subplots()
    assert plot_curve_phase_plane(planned.best.trajectory, ax)


# ------------------------------------------------------------------ names and fonts
def test_figures_use_the_names_as_written(planned):
    tr = planned.best.trajectory
    _, axes = plt.subplots(2, 1)
    plot_torques(tr, axes)
    assert "robot 1 (left)" in axes[0].get_title() and "robot 2 (right)" in axes[1].get_title()
    _fig, ax = plt.subplots()
    plot_path_speeds(tr, ax)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["robot 1 (left)", "robot 2 (right)"]


def _render_png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=50)
    return buf.getvalue()


def test_cjk_names_give_one_notice_and_no_glyph_warnings(renamed, monkeypatch, caplog):
    missing = workspace.missing_glyphs(*CJK)
    monkeypatch.setattr(workspace, "_NOTICE_GIVEN", False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with caplog.at_level(logging.WARNING, logger="coordspace.viz.workspace"):
            for _ in range(2):  # twice: still one notice
                fig, ax = plt.subplots()
                plot_workspace(renamed, ax=ax)
                _render_png(fig)
                plt.close(fig)
    assert not [w for w in caught if GLYPH.search(str(w.message))]
    notices = [r for r in caplog.records if "no installed font" in r.getMessage()]
    if missing:  # no CJK font installed here: one clear notice
        assert len(notices) == 1
        message = notices[0].getMessage()
        assert all(c in message for c in missing) and "fonts-noto-cjk" in message
    else:  # a CJK font is installed: the names simply show
        assert not notices
    _, ax = plt.subplots()
    plot_workspace(renamed, ax=ax)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(CJK[0] in label for label in labels) and ax.get_title() == "演示 🤖 demo"


def test_cjk_names_in_the_animation(renamed, planned, monkeypatch, caplog):
    monkeypatch.setattr(workspace, "_NOTICE_GIVEN", False)
    sample = planned.best.trajectory.sample(200)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with caplog.at_level(logging.WARNING, logger="coordspace.viz.workspace"):
            anim = _animate(renamed, sample, max_frames=3)
            frames = list(anim.scene.render(dpi=30))
    assert len(frames) == 3
    assert not [w for w in caught if GLYPH.search(str(w.message))]
    assert len([r for r in caplog.records if "no installed font" in r.getMessage()]) <= 1
    assert anim.scene.figure.axes[0].get_title() == "演示 🤖 demo"


def test_installed_fallback_fonts_are_used(monkeypatch, caplog):
    """A character the default font lacks comes from the next installed family (here
    matplotlib's own STIX font stands in for a CJK font)."""
    char = "⤸"  # in STIXGeneral, not in DejaVu Sans
    data = yaml.safe_load(demo_scenario_path().read_text(encoding="utf-8"))
    data["name"] = f"demo {char}"
    data["robots"][0]["name"] = f"arm {char}"
    odd = scenario_from_dict(data)
    monkeypatch.setattr(workspace, "FALLBACK_FONTS", ("No Such Font", "STIXGeneral"))
    workspace._families.cache_clear()
    workspace._coverage.cache_clear()
    monkeypatch.setattr(workspace, "_NOTICE_GIVEN", False)
    try:
        assert workspace.font_families()[-1] == "STIXGeneral"
        assert "No Such Font" not in workspace.font_families()
        assert workspace.missing_glyphs(f"arm {char}") == ""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with caplog.at_level(logging.WARNING):
                fig, ax = plt.subplots()  # made before: the title needs name_font
                plot_workspace(odd, ax=ax)
                _render_png(fig)
        assert "STIXGeneral" in ax.title.get_fontfamily()
        (entry,) = [t for t in ax.get_legend().get_texts() if char in t.get_text()]
        assert "STIXGeneral" in entry.get_fontfamily()
        assert not [w for w in caught if GLYPH.search(str(w.message))]
        assert not [r for r in caplog.records if "no installed font" in r.getMessage()]
    finally:
        workspace._families.cache_clear()
        workspace._coverage.cache_clear()


# ------------------------------------------------------------------ the animation
@pytest.mark.parametrize("fps", [30, 24, 7, 100])
def test_pace_readout_is_what_the_gif_plays(scenario, planned, tmp_path, monkeypatch, fps):
    from PIL import Image

    tr = planned.best.trajectory
    anim = _animate(scenario, tr.sample(500), max_frames=12, fps=fps)
    scene = anim.scene
    texts, draw = [], scene.draw

    def recording(k):
        out = draw(k)
        texts.append(scene.time_text.get_text())
        return out

    monkeypatch.setattr(scene, "draw", recording)
    target = save_animation(anim, tmp_path / "m.gif", dpi=30)
    with Image.open(target) as gif:
        durations = []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
    assert len(durations) == len(scene.frames) == 12
    assert len(set(durations)) == 1 and durations[0] == frame_interval(".gif", fps) * 1000
    assert durations[0] == max(20, 10 * round(100 / fps))
    plays = durations[0] / 1000 * (len(scene.frames) - 1) / scene.frames.duration
    (pace,) = {re.search(r"\((.*)\)", t).group(1) for t in texts}
    expected = (f"{plays:.1f}× slower" if plays > 1.05 else f"{1 / plays:.1f}× faster"
                if plays < 0.95 else "real time")
    assert pace == expected
    assert scene.frame_interval == pytest.approx(1 / fps)  # on screen again after saving


def test_huge_dpi_is_refused_before_rendering(scenario, planned, cmap, tmp_path, monkeypatch):
    anim = _animate(scenario, planned.best.trajectory.sample(1000),
                    distance_map=cmap.distance_map)
    n = len(anim.scene.frames)

    def never(dpi=80):
        raise AssertionError("rendered")

    monkeypatch.setattr(anim.scene, "render", never)
    with pytest.raises(ResourceLimitError, match=rf"the animation \({n} frames of "
                                                 r"30000×17500 px at dpi 5000\)") as info:
        save_animation(anim, tmp_path / "big.gif", dpi=5000)
    assert info.value.kind == "memory" and "lower --dpi" in str(info.value)
    assert "--force" in str(info.value)
    with pytest.raises(ResourceLimitError) as info:
        save_animation(anim, tmp_path / "small.gif", dpi=80, budget=Budget(output_bytes=1e4))
    assert info.value.kind == "output"
    assert not list(tmp_path.iterdir())
    for bad in (0, -5, float("nan"), float("inf")):
        with pytest.raises(ModelError, match="dpi"):
            save_animation(anim, tmp_path / "x.gif", dpi=bad)


def test_estimates_bound_what_is_written(scenario, planned, tmp_path):
    anim = _animate(scenario, planned.best.trajectory.sample(1000), max_frames=40)
    target = save_animation(anim, tmp_path / "m.gif", dpi=60)
    estimate = estimate_movie(40, (6.0, 3.5), 60, ".gif")
    assert (estimate.width, estimate.height) == (360, 210)
    assert target.stat().st_size <= estimate.output_bytes
    assert estimate.memory_bytes >= 40 * 360 * 210  # every frame held, one byte a pixel
    gif, mp4 = (estimate_movie(400, (6.0, 3.5), 60, suffix) for suffix in (".gif", ".mp4"))
    assert mp4.memory_bytes < gif.memory_bytes  # streamed, not held
    assert mp4.memory_bytes == estimate_movie(40, (6.0, 3.5), 60, ".mp4").memory_bytes
