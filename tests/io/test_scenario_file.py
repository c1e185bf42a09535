"""Scenario files: the demo loads; each kind of bad input gets its own specific message."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
import yaml

from coordspace import (
    JointLimitError,
    ModelError,
    ScenarioError,
    SingularityError,
    UnreachableError,
    demo_scenario_path,
    load_scenario,
)
from coordspace.paths import CartesianPath, blend_corners
from coordspace.scenario import RobotTask

DEMO = yaml.safe_load(demo_scenario_path().read_text())


def test_demo_loads_into_typed_objects():
    sc = load_scenario(demo_scenario_path())
    left, right = sc.robots
    assert (left.name, right.name) == ("left", "right")
    assert left.arm.torque_limits == ((-25.0, 25.0), (-7.0, 7.0))
    assert right.arm.base == (0.95, -0.57)
    assert left.path_speed_limit == 3.0 and right.path_speed_limit == 5.0
    assert sc.coordination.curve == "s1**2"
    assert left.arm.links[1].inertia == pytest.approx(2.0 * 0.4**2 / 12, rel=1e-15)
    assert left.arm.links[1].radius == 0.025


def test_defaults_names_and_optional_fields(tmp_path):
    data = copy.deepcopy(DEMO)
    for robot in data["robots"]:
        del robot["name"]
        del robot["joint_velocity_limits"]
        del robot["joint_limits"]
    del data["coordination"]
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(data))
    sc = load_scenario(f)
    assert [r.name for r in sc.robots] == ["robot 1", "robot 2"]
    assert sc.robots[0].arm.joint_limits is None
    assert sc.coordination.curve is None


def test_moves_with_arc(tmp_path):
    data = copy.deepcopy(DEMO)
    data["robots"][0]["path"] = {
        "start": [0.70, 0.30],
        "moves": [{"line": [0.6, 0.0]}, {"arc": {"via": [0.55, -0.12], "to": [0.45, -0.2]}}],
    }
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(data))
    sc = load_scenario(f)
    path = sc.robots[0].path
    assert len(path.pieces) == 2
    assert path.end == pytest.approx([0.45, -0.2], abs=1e-12)


def _edit(data, dotted, value):
    keys = re.findall(r"[^.\[\]]+", dotted)
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    if value is _DELETE:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value


_DELETE = object()

# (edit path, new value, expected exception, regex the message must match)
BAD = [
    ("robots.1.links.0.mass", -2.0, ScenarioError,
     r"robots\[1\]\.links\[0\]\.mass: must be > 0, got -2\.0"),
    ("robots.0.links.1.lenght", 0.4, ScenarioError,
     r"robots\[0\]\.links\[1\]\.lenght: unknown key; did you mean 'length'\?"),
    ("robots.0.torque_limit", [25, 7], ScenarioError,
     r"robots\[0\]\.torque_limit: unknown key; did you mean 'torque_limits'\?"),
    ("robots.0.torque_limits", [25.0], ScenarioError,
     r"robots\[0\]\.torque_limits: must have one entry per joint \(2\), has 1"),
    ("robots.1.torque_limits", [[5.0, -5.0], 7.0], ScenarioError,
     r"robots\[1\]\.torque_limits\[0\]: must have lower < upper"),
    ("robots.0.elbow", "up", ScenarioError,
     r"robots\[0\]\.elbow: must be 'positive' \(θ2 > 0\) or 'negative' \(θ2 < 0\), got 'up'"),
    ("robots.0.base", [0.0], ScenarioError, r"robots\[0\]\.base: must be a point \[x, y\]"),
    ("safety_margin", -0.01, ScenarioError, r"safety_margin: must be ≥ 0, got -0\.01"),
    ("gravity", "9.81", ScenarioError, r"gravity: must be a finite number, got '9\.81'"),
    ("robots.0.links", _DELETE, ScenarioError, r"robots\[0\]\.links: required field is missing"),
    ("robots.1.path.waypoints", [[0.85, 0.15], [0.85, 0.15], [0.3, -0.03]], ScenarioError,
     r"robots\[1\]\.path\.waypoints\[1\]: repeats waypoint 0 \[0\.85, 0\.15\]"),
    ("robots.0.path.waypoints", [[0.7, 0.3], [1.2, 0.6]], UnreachableError,
     r"robots\[0\]\.path: left: point \(1\.2, 0\.6\) m at s = 1 is out of reach: its distance "
     r"from the base is 1\.34164 m, the reachable annulus is 0\.1 m ≤ r ≤ 0\.9 m"),
    ("robots.0.path.waypoints", [[0.7, 0.3], [-0.7, -0.3]], UnreachableError,
     r"robots\[0\]\.path: left: point .* at s = 0\.5 is out of reach: its distance from the base"
     r" is 0 m"),
    ("robots.0.path.waypoints", [[0.7, 0.3], [0.8999, 0.0]], SingularityError,
     r"robots\[0\]\.path: left: path passes near a singularity: \|sin θ2\| = 0\.\d+ at s = "),
    ("robots.0.joint_limits", [[-0.5, 2.5], [-2.6, 2.6]], JointLimitError,
     r"robots\[0\]\.path: left: joint 1 leaves its limits \[-0\.5, 2\.5\] rad for s in "
     r"\[0\.\d+, 1\]"),
    ("robots.0.path_speed_limit", 0, ScenarioError,
     r"robots\[0\]\.path_speed_limit: must be > 0, got 0"),
    ("robots.1.name", "left", ScenarioError,
     r"robots\[1\]\.name: must differ from robots\[0\]\.name, got 'left'"),
    ("robots.0.path", {"waypoints": [[0.7, 0.3], [0.5, -0.2]], "moves": []}, ScenarioError,
     r"robots\[0\]\.path: needs either 'waypoints' or 'start' with 'moves'"),
    ("robots.0.path", {"start": [0.7, 0.3], "moves": [{"arc": {"via": [0.6, 0.2],
                                                                 "to": [0.5, 0.1]}}]},
     ScenarioError, r"robots\[0\]\.path: arc through .* collinear"),
    ("robots.0.links.0.radius", -0.1, ScenarioError,
     r"robots\[0\]\.links\[0\]\.radius: must be ≥ 0, got -0\.1"),
    ("robots.0.joint_velocity_limits", [6.0, -8.0], ScenarioError,
     r"robots\[0\]\.joint_velocity_limits\[1\]: must be > 0 \(symmetric bound \[-b, b\]\)"),
    ("coordination.curv", "s1", ScenarioError,
     r"coordination\.curv: unknown key; did you mean 'curve'\?"),
    ("robots.0.path.blend_radius", -0.01, ScenarioError,
     r"robots\[0\]\.path\.blend_radius: must be ≥ 0 \[m\] \(0 keeps the corners, where the "
     r"robot stops\), got -0\.01"),
    ("robots.1.path.blend_radius", "2 cm", ScenarioError,
     r"robots\[1\]\.path\.blend_radius: must be a number \[m\] \(the corner blend radius\), "
     r"got '2 cm'"),
    ("robots.0.path.blend_radius", True, ScenarioError,
     r"robots\[0\]\.path\.blend_radius: must be a number \[m\] \(the corner blend radius\), "
     r"got True"),
    ("robots.0.path.blend_radius", math.inf, ScenarioError,
     r"robots\[0\]\.path\.blend_radius: must be a finite number \[m\] ≥ 0, got inf"),
    ("robots.1.path.blend_radius", math.nan, ScenarioError,
     r"robots\[1\]\.path\.blend_radius: must be a finite number \[m\] ≥ 0, got nan"),
    ("robots.0.path.blend_radius_", 0.02, ScenarioError,
     r"robots\[0\]\.path\.blend_radius_: unknown key; did you mean 'blend_radius'\?"),
]


@pytest.mark.parametrize(("field", "value", "error", "pattern"), BAD,
                         ids=[f"{b[0]}-{i}" for i, b in enumerate(BAD)])
def test_bad_scenarios_have_specific_messages(tmp_path, field, value, error, pattern):
    data = copy.deepcopy(DEMO)
    _edit(data, field, value)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data, allow_unicode=True))
    with pytest.raises(error) as info:
        load_scenario(f)
    message = str(info.value)
    assert message.startswith(str(f) + ": ")
    assert re.search(pattern, message), message


def test_bad_messages_are_all_distinct(tmp_path):
    messages = set()
    for k, (field, value, error, _) in enumerate(BAD):
        data = copy.deepcopy(DEMO)
        _edit(data, field, value)
        f = tmp_path / f"bad{k}.yaml"
        f.write_text(yaml.safe_dump(data, allow_unicode=True))
        with pytest.raises(error) as info:
            load_scenario(f)
        messages.add(str(info.value).split(": ", 1)[1])
    assert len(messages) == len(BAD) >= 10


def test_exactly_two_robots(tmp_path):
    data = copy.deepcopy(DEMO)
    data["robots"].append(copy.deepcopy(data["robots"][0]))
    f = tmp_path / "three.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError,
                       match=r"robots: must list exactly two robots, got '3 robots'"):
        load_scenario(f)


def test_yaml_syntax_error_gives_line(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text("name: x\nrobots: [\n  - {a: 1\n")
    with pytest.raises(ScenarioError, match=r"broken\.yaml: invalid YAML at line \d+, column \d+"):
        load_scenario(f)


def test_duplicate_key_is_an_error(tmp_path):
    f = tmp_path / "dup.yaml"
    f.write_text("gravity: 0.0\ngravity: 9.81\nrobots: []\n")
    with pytest.raises(ScenarioError, match=r"invalid YAML at line 2.*duplicate key 'gravity'"):
        load_scenario(f)


def test_missing_file():
    with pytest.raises(ScenarioError, match=r"nope\.yaml: no such scenario file"):
        load_scenario("nope.yaml")


def test_top_level_must_be_mapping(tmp_path):
    f = tmp_path / "list.yaml"
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match=r"scenario: must be a mapping of keys to values"):
        load_scenario(f)


# ------------------------------------------------------------------- corner blends
def _write(tmp_path, data, name="s.yaml"):
    f = tmp_path / name
    f.write_text(yaml.safe_dump(data, allow_unicode=True))
    return f


def _with_path(path, joint_limits=True):
    data = copy.deepcopy(DEMO)
    data["robots"][0]["path"] = path
    if not joint_limits:
        del data["robots"][0]["joint_limits"]
    return data


CORNERED = [[0.7, 0.3], [0.6, 0.0], [0.45, -0.1], [0.51, -0.24]]


def test_blend_radius_with_waypoints(tmp_path):
    task = load_scenario(_write(tmp_path, _with_path({"waypoints": CORNERED,
                                                      "blend_radius": 0.02}))).robots[0]
    original = CartesianPath.from_waypoints(CORNERED)
    assert task.blended == blend_corners(original, 0.02)
    assert task.blended.original == original and task.path is task.blended.path
    assert len(original.corners) == 2 and task.path.corners.shape == (0,)
    assert task.joint_path.corners.shape == (0,)
    assert [b.index for b in task.blended.blends] == [1, 2]
    assert [b.effective_radius for b in task.blended.blends] == [0.02, 0.02]
    assert task.path.length < original.length
    # the other robot, without blend_radius, keeps its path as it was
    assert load_scenario(demo_scenario_path()).robots[0].blended is None


def test_blend_radius_with_moves_and_zero(tmp_path):
    moves = {"start": [0.7, 0.3], "moves": [{"line": [0.6, 0.0]},
                                            {"arc": {"via": [0.5, -0.05], "to": [0.45, -0.2]}},
                                            {"line": [0.3, -0.3]}]}
    task = load_scenario(_write(tmp_path, _with_path({**moves, "blend_radius": 0.05}))).robots[0]
    assert [b.index for b in task.blended.blends] == [1, 2]
    assert task.path.corners.shape == (0,) and task.joint_path.corners.shape == (0,)
    zero = load_scenario(_write(tmp_path, _with_path({**moves, "blend_radius": 0}))).robots[0]
    assert zero.blended is None and len(zero.path.corners) == 2
    assert zero.path == task.blended.original


def test_blend_radius_round_trips_through_yaml(tmp_path):
    data = _with_path({"waypoints": CORNERED, "blend_radius": 0.02})
    first = load_scenario(_write(tmp_path, data, "a.yaml"))
    again = load_scenario(_write(tmp_path, yaml.safe_load(yaml.safe_dump(data)), "b.yaml"))
    assert again.robots[0].path == first.robots[0].path
    assert again.robots[0].blended == first.robots[0].blended


# a corner whose blend of 0.3 m dips inside the inner edge of the annulus (0.1 m) while the
# corner itself and both segments stay at 0.11 m or more from the base
INNER = [[0.2, -0.5], [0.2, 0.11], [-0.6, 0.11]]


def test_unreachable_blend_names_its_corner(tmp_path):
    f = _write(tmp_path, _with_path({"waypoints": INNER}, joint_limits=False), "plain.yaml")
    load_scenario(f)  # without blends, the path is feasible
    f = _write(tmp_path, _with_path({"waypoints": INNER, "blend_radius": 0.3},
                                    joint_limits=False))
    with pytest.raises(UnreachableError) as info:
        load_scenario(f)
    # nearest point of the blend circle (centre (−0.1, −0.19), radius 0.3) to the base
    centre = np.array([-0.1, -0.19])
    nearest = centre - 0.3 * centre / np.linalg.norm(centre)
    np.testing.assert_allclose(info.value.point, nearest, rtol=0, atol=1e-9)
    assert info.value.distance == pytest.approx(0.3 - np.linalg.norm(centre), rel=1e-9)
    message = str(info.value)
    assert message.startswith(f"{f}: robots[0].path.blend_radius: left: point (0.0397")
    assert re.search(r"m at s = 0\.496\d* is out of reach: its distance from the base is "
                     r"0\.0852\d* m, the reachable annulus is 0\.1 m ≤ r ≤ 0\.9 m; s = 0\.496\d* "
                     r"lies on the blend of the corner at robots\[0\]\.path\.waypoints\[1\] "
                     r"\[0\.2, 0\.11\], an arc of radius 0\.3 m for s in \[0\.24\d*, 0\.60\d*\]; "
                     r"use a smaller blend_radius$", message), message


def test_singular_blend_names_its_corner_of_a_moves_path(tmp_path):
    moves = {"start": INNER[0], "moves": [{"line": INNER[1]}, {"line": INNER[2]}],
             "blend_radius": 0.25}
    f = _write(tmp_path, _with_path(moves, joint_limits=False))
    with pytest.raises(SingularityError) as info:
        load_scenario(f)
    message = str(info.value)
    assert re.search(r"robots\[0\]\.path\.blend_radius: left: path passes near a singularity: "
                     r"\|sin θ2\| = 0\.03\d* at s = 0\.51\d*, must stay ≥ 0\.05 .*; s = 0\.51\d* "
                     r"lies on the blend of the corner at the end of robots\[0\]\.path\.moves\[0\] "
                     r"\[0\.2, 0\.11\], an arc of radius 0\.25 m for s in \[0\.27\d*, 0\.57\d*\]; "
                     r"use a smaller blend_radius$", message), message
    # |sin θ2| = 0.0367 is where the blend comes closest to the base (law of cosines)
    centre = np.array([0.2 - 0.25, 0.11 - 0.25])
    r = 0.25 - np.linalg.norm(centre)
    cos2 = (r * r - 0.5**2 - 0.4**2) / (2 * 0.5 * 0.4)
    assert info.value.margin == pytest.approx(math.sqrt(1 - cos2 * cos2), rel=1e-9)


def test_unreachable_outside_the_blends_is_a_path_error(tmp_path):
    f = _write(tmp_path, _with_path({"waypoints": [[0.7, 0.3], [0.6, 0.0], [1.2, 0.6]],
                                     "blend_radius": 0.02}))
    with pytest.raises(UnreachableError, match=r"robots\[0\]\.path: left: point \(1\.2, 0\.6\) "
                                               r"m at s = 1 is out of reach"):
        load_scenario(f)


def test_blend_that_fits_nowhere_names_the_field(tmp_path, monkeypatch):
    monkeypatch.setattr("coordspace.paths.blends._fits", lambda *args: None)
    moves = {"start": [0.7, 0.3], "moves": [{"line": [0.6, 0.0]},
                                            {"arc": {"via": [0.5, -0.05], "to": [0.45, -0.2]}}],
             "blend_radius": 0.05}
    f = _write(tmp_path, _with_path(moves))
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert info.value.field == "robots[0].path.blend_radius" and info.value.value == 0.05
    assert re.fullmatch(rf"{re.escape(str(f))}: robots\[0\]\.path\.blend_radius: corner 1 at "
                        r"\(0\.6, 0\) m \(turn -?\d+\.?\d*°\): no arc tangent to both adjacent "
                        r"pieces fits within half of each; use blend radius 0 \(a stop\) for this "
                        r"path", str(info.value)), str(info.value)


def test_robot_task_blends_must_match_its_path():
    sc = load_scenario(demo_scenario_path())
    blended = blend_corners(CartesianPath.from_waypoints(CORNERED), 0.02)
    with pytest.raises(ModelError, match=r"blended: must record the blends that made path "
                                         r"\(blended\.path == path\), got 'blends of another"):
        RobotTask(arm=sc.robots[0].arm, path=sc.robots[0].path, blended=blended)
    task = RobotTask(arm=sc.robots[0].arm, path=blended.path, blended=blended)
    assert task.blended is blended
