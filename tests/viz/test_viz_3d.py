"""3-D figures of arms from URDF: workspace, animation, plan-folder animation, the report.

On the bundled SCARA as URDF along the demo's paths (tests/timing/scenes/scara_urdf.yaml),
planned along s2 = s1² (clear of the collision region). The drawn capsules are checked
against the arms' capsule points and the projection of the axes (their width: the true
radius), the clearance readout against coal, the moving CS point against the sample.
"""

from __future__ import annotations

import base64
import io
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import proj3d
from mpl_toolkits.mplot3d.art3d import Line3DCollection
from PIL import Image

from coordspace.budget import Budget
from coordspace.cspace import CoordinationSpace, map_coordination_space
from coordspace.exceptions import ModelError, ResourceLimitError, SimulationError
from coordspace.io import load_scenario
from coordspace.viz import plot_workspace
from coordspace.viz.animation import animate, frame_indices
from coordspace.viz.movie import render_animation
from coordspace.viz.workspace3d import table_height
from coordspace.workflow import animate_plan_folder, report_outcome, write_plan_folder
from coordspace.workflow.plan import plan_scenario

SCENE = Path(__file__).resolve().parents[1] / "timing" / "scenes" / "scara_urdf.yaml"


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """(scenario file, its text, the outcome along s2 = s1²) for the SCARA URDF scene."""
    data = yaml.safe_load(SCENE.read_text())
    data["coordination"] = {"curve": "s1**2", "gridpoints": 150}
    path = tmp_path_factory.mktemp("scara3d") / "scara_urdf_curve.yaml"
    path.write_text(yaml.safe_dump(data))
    scenario = load_scenario(path)
    assert scenario.dimension == 3
    return path, path.read_text(), plan_scenario(scenario)


@pytest.fixture(scope="module")
def sample(planned):
    tr = planned[2].trajectory
    return tr.at_time(np.linspace(0.0, tr.duration, 40))


def _capsules(artists):
    return [a for a in artists if isinstance(a, Line3DCollection) and hasattr(a, "radius")]


def _view_direction(ax) -> np.ndarray:
    e, a = np.radians(ax.elev), np.radians(ax.azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def _to_points(ax, xyz: np.ndarray) -> np.ndarray:
    """Display coordinates [points] of world points (K, 3) under the axes' projection."""
    x, y, _ = proj3d.proj_transform(xyz[:, 0], xyz[:, 1], xyz[:, 2], ax.M)
    return ax.transData.transform(np.column_stack((x, y))) * 72.0 / ax.figure.dpi


def _axes_3d(figsize=(6.0, 5.0)):
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(projection="3d")


def test_workspace_draws_every_capsule_where_the_arms_are_at_their_true_radius(planned):
    scenario = planned[2].scenario
    positions = ((0.0, 0.0), (0.4, 0.7), (1.0, 1.0))
    fig, ax = _axes_3d()
    capsules = _capsules(plot_workspace(scenario, positions=positions, ax=ax))
    counts = [len(t.arm.capsule_radii) for t in scenario.robots]
    assert len(capsules) == len(positions) * sum(counts)
    fig.canvas.draw()
    it = iter(capsules)
    for pos in positions:
        for r, task in enumerate(scenario.robots):
            ends = task.arm.capsule_points(task.joint_path.q(pos[r]))
            for c in range(counts[r]):
                artist = next(it)
                np.testing.assert_allclose(artist.ends, ends[c], atol=1e-12)
                assert artist.radius == task.arm.capsule_radii[c]
                # what is drawn: the projected segment, 2 r wide, r measured across the view
                drawn = artist.get_segments()[0]
                expected = _to_points(ax, ends[c]) * ax.figure.dpi / 72.0
                np.testing.assert_allclose(ax.transData.transform(drawn), expected, atol=1e-6)
                v = _view_direction(ax)
                u = np.cross(v, [0.3, -0.5, 0.8])
                u /= np.linalg.norm(u)
                p = _to_points(ax, np.array([ends[c][0], ends[c][0] + artist.radius * u]))
                half = np.linalg.norm(p[1] - p[0])
                assert artist.get_linewidths()[0] == pytest.approx(2 * half, rel=1e-9)
    # the tool path's end markers are the path's ends; the bases are the arms' bases
    assert table_height(scenario) == 0.0


def test_the_nearer_capsule_hides_the_farther():
    """Two opaque capsules on one line of sight: the one nearer the eye shows, whichever was
    added first."""
    from coordspace.viz.workspace3d import capsule_artist, set_equal_box

    for order in ((0.3, -0.3), (-0.3, 0.3)):
        fig, ax = _axes_3d((3.0, 3.0))
        set_equal_box(ax, np.zeros(3), np.ones(3))
        v, c = _view_direction(ax), np.full(3, 0.5)  # v points from the scene to the eye
        for offset, color in zip(order, ("red", "blue"), strict=True):
            p = c + offset * v
            capsule_artist(ax, np.array([p, p + np.array([0.02, 0.0, 0.0])]), 0.08, color,
                           alpha=1.0)
        fig.canvas.draw()
        x, y = _to_points(ax, c[None])[0] * fig.dpi / 72.0
        image = np.asarray(fig.canvas.buffer_rgba())
        r, _, b = image[image.shape[0] - 1 - round(y), round(x), :3].astype(int)
        assert (r > b) == (order[0] > 0), (order, r, b)


def test_workspace_3d_needs_a_3d_axes_and_makes_one(planned):
    scenario = planned[2].scenario
    fig = Figure()
    FigureCanvasAgg(fig)
    with pytest.raises(ModelError, match="3-D axes"):
        plot_workspace(scenario, ax=fig.add_subplot())
    import matplotlib.pyplot as plt

    artists = plot_workspace(scenario)
    try:
        assert _capsules(artists)[0].axes.name == "3d"
    finally:
        plt.close(_capsules(artists)[0].axes.figure)


def _coal_clearance(ends1, radii1, ends2, radii2) -> float:
    """Smallest signed capsule distance over all pairs, each pair by coal."""
    coal = pytest.importorskip("coal")

    def placed(a, b, r):
        d = b - a
        length = float(np.linalg.norm(d))
        tf = coal.Transform3s()
        tf.setTranslation(0.5 * (a + b))
        if length > 0:
            z = d / length
            x = np.cross([1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0], z)
            x /= np.linalg.norm(x)
            tf.setRotation(np.column_stack([x, np.cross(z, x), z]))
        return coal.Capsule(float(r), length), tf

    best = np.inf
    for (a1, b1), r1 in zip(ends1, radii1, strict=True):
        for (a2, b2), r2 in zip(ends2, radii2, strict=True):
            g1, t1 = placed(a1, b1, r1)
            g2, t2 = placed(a2, b2, r2)
            d = coal.distance(g1, t1, g2, t2, coal.DistanceRequest(), coal.DistanceResult())
            best = min(best, d)
    return best


def test_animation_frames_capsules_clearance_and_the_moving_cs_point(planned, sample):
    scenario, curve = planned[2].scenario, planned[2].trajectory.curve
    dmap = CoordinationSpace(scenario).distance_map(30)
    anim = animate(scenario, sample, distance_map=dmap, curves={"s2 = s1²": curve},
                   max_frames=12)
    scene = anim.scene
    idx = frame_indices(len(sample.t), 12)
    assert len(scene.frames) == 12 and np.array_equal(scene.frames.index, idx)
    images = list(scene.render(dpi=80))
    width, height = (round(x * 80) for x in scene.figure.get_size_inches())
    assert len(images) == 12 and all(im.shape == (height, width, 4) for im in images)
    ax_cs = scene.cs_point.axes
    arms = scenario.arms
    for k in (0, 5, 11):
        row = idx[k]
        s = [float(robot.s[row]) for robot in sample.robots]
        scene.draw(k)
        np.testing.assert_allclose(np.ravel(scene.cs_point.get_data()), s, atol=1e-12)
        trace = np.column_stack(scene.cs_trace.get_data())
        np.testing.assert_allclose(trace[-1], s, atol=1e-12)
        assert len(trace) == k + 1
        ends = [arm.capsule_points(robot.q[row]) for arm, robot in zip(arms, sample.robots,
                                                                        strict=True)]
        for r in range(2):
            for c, artist in enumerate(scene.capsules[r]):
                np.testing.assert_allclose(artist.ends, ends[r][c], atol=1e-12)
        expected = _coal_clearance(ends[0], arms[0].capsule_radii, ends[1], arms[1].capsule_radii)
        assert scene.frames.clearance[k] == pytest.approx(expected, abs=1e-9)
        assert f"clearance {expected * 1000:.2f} mm" in scene.clearance_text.get_text()
        # the rendered frame shows the point (black) where (s1, s2) is, at the render's dpi
        x, y = ax_cs.transData.transform(s) * 80.0 / scene.figure.dpi
        pixel = images[k][height - 1 - round(y), round(x), :3].astype(int)
        assert pixel.sum() < 200, pixel
        if k < 11:  # where the point will be three frames on: not yet drawn there
            ahead = [float(robot.s[idx[k + 3]]) for robot in sample.robots]
            x, y = ax_cs.transData.transform(ahead) * 80.0 / scene.figure.dpi
            assert images[k][height - 1 - round(y), round(x), :3].astype(int).sum() > 250
    assert not np.array_equal(images[0], images[-1])


def test_gif_of_a_3d_animation_and_its_budget(planned, sample):
    scenario = planned[2].scenario
    anim = animate(scenario, sample, max_frames=6)
    data = render_animation(anim, ".gif", dpi=40)
    with Image.open(io.BytesIO(data)) as gif:
        assert gif.n_frames == 6
    with pytest.raises(ResourceLimitError):
        render_animation(anim, ".gif", dpi=40, budget=Budget(output_bytes=1e3))


def test_animate_plan_folder_of_a_3d_plan(planned, tmp_path):
    _, text, outcome = planned
    folder = tmp_path / "plan"
    write_plan_folder(outcome, folder, rate=200.0, scenario_text=text, figures=False)
    anim = animate_plan_folder(folder, max_frames=8, resolution=24)
    scene = anim.scene
    assert len(scene.frames) == 8 and scene.cs_point is not None
    assert scene.capsules[0][0].axes.name == "3d"
    np.testing.assert_allclose(scene.frames.s[-1], (1.0, 1.0), atol=1e-9)


def _images(text: str) -> list[tuple[str, str, bytes]]:
    out = []
    for match in re.finditer(r'<img src="data:(image/(?:png|gif));base64,([A-Za-z0-9+/=]+)" '
                             r'alt="([^"]*)"', text):
        out.append((match.group(1), match.group(3), base64.b64decode(match.group(2))))
    return out


def test_report_of_a_3d_plan_shows_the_3d_workspace_and_the_animation(planned, tmp_path,
                                                                       monkeypatch):
    _, text, outcome = planned
    result = report_outcome(outcome, tmp_path / "report", scenario_text=text)
    page = result.path.read_text(encoding="utf-8")
    assert result.passed, result.failures
    images = _images(page)
    workspace = [data for mime, alt, data in images if alt.startswith("3-D workspace")]
    assert len(workspace) == 1 and workspace[0].startswith(b"\x89PNG")
    (gif,) = [data for mime, _, data in images if mime == "image/gif"]
    with Image.open(io.BytesIO(gif)) as im:
        assert im.n_frames > 10
    assert "independent verification of the" in page

    # a verifier that cannot check the plan is a failed check on the page, not a crash
    def broken(*args, **kwargs):
        raise SimulationError("left", 0.5, "step size too small")

    written = {}

    def write_report(scenario, out_dir, **results):  # the page's rows, without its figures
        written.update(results)
        return Path(out_dir) / "report.html"

    monkeypatch.setattr("coordspace.workflow.report.verify_outcome", broken)
    monkeypatch.setattr("coordspace.workflow.report.write_report", write_report)
    failed = report_outcome(outcome, tmp_path / "failed", scenario_text=text, gif=gif)
    assert not failed.passed
    (failure,) = failed.failures
    assert "could not check this plan: SimulationError" in failure
    assert [row for row in written["verification"] if row[1] is False] == [
        row for row in failed.checks if row[1] is False]


def test_report_of_a_deadlocked_or_mapped_only_3d_scenario(planned, tmp_path):
    """render_report with a map and no plan (what build_report writes on a deadlock)."""
    from coordspace.workflow import write_report

    scenario = planned[2].scenario
    cmap = map_coordination_space(scenario, resolution=24)
    page = write_report(scenario, tmp_path, verification=[("a collision-free coordination "
                                                           "exists", False, "none")],
                        coordination_map=cmap).read_text(encoding="utf-8")
    assert any(alt.startswith("3-D workspace") for _, alt, _ in _images(page))
    assert "No animation" in page
    assert "GL1 (the paper&#x27;s analytic method) does not apply" in page
