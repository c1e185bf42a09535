"""Scenario files: the demo loads; each kind of bad input gets its own specific message."""

from __future__ import annotations

import copy
import re

import pytest
import yaml

from coordspace import (
    JointLimitError,
    ScenarioError,
    SingularityError,
    UnreachableError,
    demo_scenario_path,
    load_scenario,
)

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
