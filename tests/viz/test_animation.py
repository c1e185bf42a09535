"""The animation: frames, moving capsules, the clearance readout against shapely, saving."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.animation import writers
from shapely.geometry import LineString

from coordspace import load_scenario
from coordspace.cspace import CoordinationSpace
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path
from coordspace.io.exports import write_csv
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.verify import PlanFileError
from coordspace.viz.animation import (
    MAX_FRAMES,
    WriterUnavailableError,
    animate,
    frame_indices,
)
from coordspace.viz.workspace import capsule_outline
from coordspace.workflow import animate_plan_folder, save_animation


def _animate(*args, **kwargs):
    """animate(), then the whole figure drawn once as a viewer would (an animation never
    drawn warns when it is collected)."""
    anim = animate(*args, **kwargs)
    anim.scene.figure.canvas.draw()
    return anim


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(demo_scenario_path())


@pytest.fixture(scope="module")
def trajectories(scenario):
    """The paper's curve (clear) and the straight line (collides by ~50 mm)."""
    return {expr: time_scale(scenario, CoordinationCurve.from_expression(expr), gridpoints=300)
            for expr in ("s1**2", "s1")}


@pytest.fixture(scope="module")
def distance_map(scenario):
    return CoordinationSpace(scenario).distance_map(60)


def _joint_points(arm, q):
    """Forward kinematics written out again: base, then l_j (cos φ_j, sin φ_j), φ cumulative."""
    phi = arm.base_angle + np.cumsum(q)
    steps = np.array([[link.length * np.cos(p), link.length * np.sin(p)]
                      for link, p in zip(arm.links, phi, strict=True)])
    return np.vstack((arm.base, np.asarray(arm.base) + np.cumsum(steps, axis=0)))


def _shapely_clearance(scenario, q1, q2):
    """min over link pairs of (segment distance − both radii), distances by shapely."""
    (a1, a2), best = scenario.arms, np.inf
    p1, p2 = _joint_points(a1, q1), _joint_points(a2, q2)
    for i, link_i in enumerate(a1.links):
        for j, link_j in enumerate(a2.links):
            d = LineString(p1[i:i + 2]).distance(LineString(p2[j:j + 2]))
            best = min(best, d - link_i.radius - link_j.radius)
    return best


def test_frame_indices_keep_first_and_last_and_at_most_max():
    assert frame_indices(50, 120).tolist() == list(range(50))
    idx = frame_indices(1001, 120)
    assert len(idx) == 120 and idx[0] == 0 and idx[-1] == 1000 and np.all(np.diff(idx) > 0)
    with pytest.raises(ModelError, match="max_frames"):
        frame_indices(10, 1)


@pytest.mark.parametrize(("rate", "expected"), [(1000.0, MAX_FRAMES), (60.0, None)])
def test_one_frame_per_row_up_to_max_frames(scenario, trajectories, distance_map, rate,
                                            expected):
    sample = trajectories["s1**2"].sample(rate)
    anim = _animate(scenario, sample, distance_map=distance_map)
    n = expected or len(sample.t)
    assert len(list(anim.new_frame_seq())) == n == len(anim.scene.frames)
    assert anim.scene.frames.index[-1] == len(sample.t) - 1
    assert len(anim.scene.figure.axes) == 2


def test_drawing_a_frame_moves_the_arms_and_the_cs_point(scenario, trajectories, distance_map):
    sample = trajectories["s1**2"].sample(500)
    anim = _animate(scenario, sample, distance_map=distance_map,
                   curves={"s2 = s1**2": lambda x: (x, x**2)})
    scene = anim.scene
    scene.draw(0)
    before = [p.get_xy().copy() for p in scene.capsules[0] + scene.capsules[1]]
    skeleton_before = np.column_stack(scene.skeletons[1].get_data())
    k = len(scene.frames) // 2
    scene.draw(k)
    after = [p.get_xy() for p in scene.capsules[0] + scene.capsules[1]]
    assert len(after) == 4  # every link of both arms has a radius
    assert all(not np.allclose(b, a) for b, a in zip(before, after, strict=True))
    row = scene.frames.index[k]
    for r, arm in enumerate(scenario.arms):  # the capsules sit where the arm is at that row
        pts = _joint_points(arm, sample.robots[r].q[row])
        for j, polygon in enumerate(scene.capsules[r]):
            np.testing.assert_allclose(polygon.get_xy(),
                                       capsule_outline(pts[j], pts[j + 1], arm.links[j].radius),
                                       atol=1e-12)
        np.testing.assert_allclose(np.column_stack(scene.skeletons[r].get_data()), pts,
                                   atol=1e-12)
    assert not np.allclose(skeleton_before, np.column_stack(scene.skeletons[1].get_data()))
    x, y = scene.cs_point.get_data()
    assert (x[0], y[0]) == (sample.robots[0].s[row], sample.robots[1].s[row])
    ee = np.column_stack(scene.traces[0].get_data())  # the trace ends at the end effector
    np.testing.assert_allclose(ee[-1], _joint_points(scenario.arms[0],
                                                     sample.robots[0].q[row])[-1], atol=1e-12)
    assert re.match(r"t = \d\.\d{3} s of 0\.\d{3} s", scene.time_text.get_text())


@pytest.mark.parametrize("curve", ["s1**2", "s1"])
def test_clearance_readout_equals_shapely(scenario, trajectories, curve):
    sample = trajectories[curve].sample(400)
    anim = _animate(scenario, sample, max_frames=40)
    scene = anim.scene
    readouts = []
    for k in range(len(scene.frames)):
        scene.draw(k)
        text = scene.clearance_text.get_text()
        value = float(re.match(r"clearance (-?\d+\.\d{2}) mm", text).group(1))
        row = scene.frames.index[k]
        expected = _shapely_clearance(scenario, sample.robots[0].q[row],
                                      sample.robots[1].q[row]) * 1000
        assert abs(value - expected) <= 0.005 + 1e-9, (k, text, expected)
        readouts.append(value)
    if curve == "s1":  # the straight line collides: the readout says so, in red
        k = int(np.argmin(readouts))
        scene.draw(k)
        assert readouts[k] < -40 and "COLLISION" in scene.clearance_text.get_text()
        assert scene.clearance_text.get_color() == "tab:red"
    else:
        assert min(readouts) > 77


def test_gif_is_valid_and_written_atomically(scenario, trajectories, distance_map, tmp_path):
    from PIL import Image

    anim = _animate(scenario, trajectories["s1**2"].sample(1000), distance_map=distance_map,
                   max_frames=48)
    target = save_animation(anim, tmp_path / "motion.gif")
    assert target == tmp_path / "motion.gif"
    assert [p.name for p in tmp_path.iterdir()] == ["motion.gif"]  # no temporary file left
    with Image.open(target) as gif:
        assert gif.format == "GIF" and gif.is_animated
        assert gif.n_frames == 48
        assert gif.size == (480, 280)  # 6 × 3.5 in at 80 dpi
    assert target.stat().st_size < 400_000


def test_unknown_suffix_and_failed_writes_leave_nothing(scenario, trajectories, tmp_path,
                                                        monkeypatch):
    anim = _animate(scenario, trajectories["s1**2"].sample(100), max_frames=5)
    with pytest.raises(ModelError, match=r"\.gif .*\.mp4"):
        save_animation(anim, tmp_path / "motion.avi")
    (tmp_path / "motion.gif").write_bytes(b"old")

    def broken(dpi=80):
        yield np.zeros((280, 480, 4), np.uint8)
        raise RuntimeError("disk full")

    monkeypatch.setattr(anim.scene, "render", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        save_animation(anim, tmp_path / "motion.gif")
    assert [p.name for p in tmp_path.iterdir()] == ["motion.gif"]
    assert (tmp_path / "motion.gif").read_bytes() == b"old"  # the old file is untouched


@pytest.mark.skipif(not writers.is_available("ffmpeg"),
                    reason="ffmpeg is not installed: matplotlib cannot write MP4 here")
def test_mp4_with_ffmpeg(scenario, trajectories, distance_map, tmp_path):
    anim = _animate(scenario, trajectories["s1**2"].sample(1000), distance_map=distance_map,
                   max_frames=20)
    target = save_animation(anim, tmp_path / "motion.mp4")
    data = target.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    assert [p.name for p in tmp_path.iterdir()] == ["motion.mp4"]


def test_mp4_without_ffmpeg_says_so(scenario, trajectories, tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    anim = _animate(scenario, trajectories["s1**2"].sample(100), max_frames=5)
    with pytest.raises(WriterUnavailableError, match=r"needs ffmpeg.*\.gif") as info:
        save_animation(anim, tmp_path / "motion.mp4")
    assert info.value.writer == "ffmpeg"
    assert not list(tmp_path.iterdir())


def test_plan_folder(scenario, trajectories, tmp_path):
    sample = trajectories["s1**2"].sample(250)
    (tmp_path / "scenario.yaml").write_text(demo_scenario_path().read_text())
    write_csv(tmp_path / "trajectory.csv", sample)
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0]
    anim = animate_plan_folder(tmp_path, max_frames=30)
    anim.scene.figure.canvas.draw()
    direct = _animate(scenario, sample, max_frames=30).scene.frames
    frames = anim.scene.frames
    np.testing.assert_allclose(frames.t, direct.t)
    np.testing.assert_allclose(frames.clearance, direct.clearance, atol=1e-12)
    np.testing.assert_allclose(frames.s, direct.s)
    assert anim.scene.cs_point is not None
    (tmp_path / "trajectory.csv").write_text("t,s1\n0,0\n")
    with pytest.raises(PlanFileError, match=r"trajectory\.csv"):
        animate_plan_folder(tmp_path)
    (tmp_path / "trajectory.csv").write_text(header + "\n0,abc\n")
    with pytest.raises(PlanFileError, match="line 2"):
        animate_plan_folder(tmp_path)
    (tmp_path / "trajectory.csv").unlink()
    with pytest.raises(PlanFileError, match="no such file"):
        animate_plan_folder(tmp_path)


def test_without_a_map_one_axes(scenario, trajectories):
    anim = _animate(scenario, trajectories["s1**2"].sample(100))
    assert anim.scene.cs_point is None and len(anim.scene.figure.axes) == 1
    frames = list(anim.scene.render(dpi=40))
    assert len(frames) == len(anim.scene.frames) and frames[0].shape == (140, 140, 4)
    assert not np.array_equal(frames[0], frames[-1])


def test_names_stay_plain_text(scenario, trajectories):
    """A "$" in a name is a dollar sign, not mathtext (which would fail to parse here)."""
    import dataclasses

    odd = dataclasses.replace(scenario, name="cost $\\notacommand$ <b>")
    anim = _animate(odd, trajectories["s1**2"].sample(100), max_frames=3)
    assert anim.scene.figure.axes[0].get_title() == "cost $\\notacommand$ <b>"
