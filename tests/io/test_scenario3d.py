"""3-D scenario files: arms from URDF along 3-D tool paths, and their errors."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from coordspace.exceptions import ScenarioError
from coordspace.io import load_scenario, scenario_from_dict
from coordspace.robots.models import model_path

EXAMPLE = Path(__file__).parents[2] / "examples" / "two_ur5e.yaml"


@pytest.fixture(scope="module")
def data():
    return yaml.safe_load(EXAMPLE.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(EXAMPLE)


def _error(data, change) -> str:
    d = copy.deepcopy(data)
    change(d)
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(d, "two_ur5e.yaml")
    return str(info.value)


def test_the_example_loads_as_two_ur5e_arms_on_their_paths(scenario):
    assert scenario.dimension == 3
    for task in scenario.robots:
        arm, jp = task.arm, task.joint_path
        assert arm.n_joints == 6 and arm.gravity == pytest.approx(9.81)
        s = np.linspace(0.0, 1.0, 201)
        pose = arm.tcp_pose(jp.evaluate(s).q)
        target = task.path.evaluate(s)
        np.testing.assert_allclose(pose.position, target.position, atol=1e-10)
        np.testing.assert_allclose(pose.rotation, target.rotation, atol=1e-9)
    # the right robot's base: 1 m along x, turned by π about z
    np.testing.assert_allclose(scenario.robots[1].arm.base[:3, 3], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(scenario.robots[1].arm.base[:2, 0], [-1.0, 0.0], atol=1e-12)


def test_a_urdf_file_is_found_relative_to_the_scenario(data, scenario, tmp_path):
    d = copy.deepcopy(data)
    # a URDF of the user's: branch flags need UR's DH lengths, start joint angles do not
    del d["robots"][0]["configuration"]
    d["robots"][0]["initial"] = scenario.robots[0].joint_path.evaluate(0.0).q.tolist()
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "arm.urdf").write_text(model_path("ur5e").read_text())
    del d["robots"][0]["model"]
    d["robots"][0]["urdf"] = "models/arm.urdf"
    d["robots"][0]["capsules"] = [{"link": "wrist_3_link", "a": [0, 0, 0], "b": [0, 0, 0.05],
                                   "radius": 0.04}]
    scenario = scenario_from_dict(d, str(tmp_path / "s.yaml"))
    assert scenario.robots[0].arm.urdf_path == tmp_path / "models" / "arm.urdf"
    assert len(scenario.robots[0].arm.capsules) == 1


@pytest.mark.parametrize(("change", "match"), [
    (lambda d: d["robots"][0].update(model="ur10"), r"robots\[0\].*model.*ur5e"),
    (lambda d: d["robots"][0].update(urdf="x.urdf"), r"robots\[0\].model.*either model"),
    (lambda d: d["robots"][0].update(colour="red"), r"robots\[0\].colour: unknown key"),
    (lambda d: d["robots"][0].update(base={"xyz": [0, 0]}), r"robots\[0\].base.xyz.*3 numbers"),
    (lambda d: d["robots"][0].update(base={"pos": [0, 0, 0]}), r"robots\[0\].base.pos"),
    (lambda d: d["robots"][0].update(configuration={"elbow": "sideways"}),
     r"robots\[0\].configuration.elbow.*up, down"),
    (lambda d: d["robots"][0].update(initial=[0.0] * 6), r"robots\[0\].initial.*together"),
    (lambda d: d["robots"][0].update(torque_limits=[1, 2]), r"robots\[0\].*torque"),
    (lambda d: d["robots"][0].update(path_speed_limit=-1), r"robots\[0\].path_speed_limit"),
    (lambda d: d["robots"][0]["path"].update(orientation={"rpy": [0, 0]}),
     r"robots\[0\].path.orientation.rpy.*3 numbers"),
    (lambda d: d["robots"][0]["path"].update(orientation={"rpy": [0, 0, 0], "rpys": []}),
     r"robots\[0\].path.orientation.*rpy.*rpys"),
    (lambda d: d["robots"][0]["path"].update(waypoints=[[0.4, 0.0, 0.2]]),
     r"robots\[0\].path.*waypoints"),
    (lambda d: d["robots"][0]["path"].update(blend_radius=-0.1), r"robots\[0\].path.blend"),
    (lambda d: d["robots"][0].update(path={"start": [0.35, -0.3, 0.2], "blend_radius": 0.01,
                                           "moves": [{"line": [0.65, 0.3, 0.2]}]}),
     r"robots\[0\].path.blend_radius: .*waypoints only"),
    (lambda d: d["robots"][0].update(capsules=[{"link": "nowhere", "a": [0, 0, 0],
                                                "b": [0, 0, 1], "radius": 0.1}]),
     r"robots\[0\].*nowhere"),
    (lambda d: d["robots"].__setitem__(1, {"name": "planar", "links": [], "base": [0, 0],
                                           "torque_limits": [1, 1], "path": {}}),
     r"robots\[1\].*same kind"),
])
def test_each_bad_3d_field_is_named(data, change, match):
    assert _error(data, change) == _error(data, change)  # deterministic
    import re

    assert re.search(match, _error(data, change)), _error(data, change)


def test_an_infeasible_tool_path_names_the_field_the_robot_and_s(data):
    from coordspace.exceptions import SingularityError, UnreachableError

    d = copy.deepcopy(data)
    d["robots"][0]["path"]["waypoints"] = [[1.6, -0.30, 0.20], [0.35, 0.30, 0.20]]
    with pytest.raises(UnreachableError) as info:  # the start lies out of reach
        scenario_from_dict(d, "two_ur5e.yaml")
    assert "robots[0].path: left" in str(info.value) and "s = 0" in str(info.value)
    # stretching out of reach mid-path: the elbow's singularity comes first
    d["robots"][0]["path"]["waypoints"] = [[0.35, -0.30, 0.20], [1.6, 0.30, 0.20]]
    with pytest.raises(SingularityError) as info:
        scenario_from_dict(d, "two_ur5e.yaml")
    assert "robots[0].path: left" in str(info.value) and "smallest singular value" in str(
        info.value)


def _cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "coordspace.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_check_and_map_take_3d_arms(tmp_path):
    out = _cli("check", str(EXAMPLE))
    assert out.returncode == 0, out.stderr
    text = out.stdout
    for fragment in ("3-D arms", "robot 1 (left): 6 joints from ur5e.urdf", "robot 2 (right)",
                     "path: 1 piece(s), length", "reach:", "singularity margin: smallest "
                     "singular value", "joint 6 (", "capsules: 9", "ok: the scenario is valid"):
        assert fragment in text, fragment
    out = _cli("map", str(EXAMPLE), "-o", str(tmp_path / "m"), "--resolution", "60")
    assert out.returncode == 0, out.stderr
    assert "a monotone collision-free curve from (0, 0) to (1, 1): exists" in out.stdout
    # capsules are named by index and link, not as links of a planar arm
    assert "(capsule 6 (forearm_link) of robot 1 (left) and capsule 9 (wrist_3_link) of " \
           "robot 2 (right))" in out.stdout, out.stdout
    assert (tmp_path / "m" / "cspace.png").is_file()


def test_models_lists_the_bundled_models_and_their_files():
    out = _cli("models")
    assert out.returncode == 0, out.stderr
    assert "ur5e: 6 revolute joints" in out.stdout and "scara: 2 revolute joints" in out.stdout
    assert str(model_path("ur5e")) in out.stdout


def test_a_bad_3d_input_exits_2_with_one_line(data, tmp_path):
    d = copy.deepcopy(data)
    d["robots"][1]["configuration"] = {"elbow": "sideways"}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(d), encoding="utf-8")
    for command in ("check", "plan"):
        out = _cli(command, str(bad))
        assert out.returncode == 2, (command, out.stdout, out.stderr)
        lines = out.stderr.strip().splitlines()
        assert len(lines) == 1 and "robots[1].configuration.elbow" in lines[0], lines


def test_branch_flags_work_for_a_ur5e_urdf_of_any_file_name(data, scenario, tmp_path):
    """The DH table is matched by the arm's kinematics, not by the URDF's file name."""
    d = copy.deepcopy(data)
    (tmp_path / "my_arm.urdf").write_text(model_path("ur5e").read_text())
    del d["robots"][0]["model"]
    d["robots"][0]["urdf"] = "my_arm.urdf"
    other = scenario_from_dict(d, str(tmp_path / "s.yaml"))
    np.testing.assert_allclose(other.robots[0].joint_path.evaluate(0.5).q,
                               scenario.robots[0].joint_path.evaluate(0.5).q, atol=1e-12)


@pytest.mark.parametrize(("change", "field"), [
    ({"torque_limits": [1, 2]}, "robots[0].torque_limits: "),
    ({"model": "ur10"}, "robots[0].model: "),
    ({"tcp_frame": "nope"}, "robots[0].tcp_frame: "),
    ({"capsules": [{"link": "nowhere", "a": [0, 0, 0], "b": [0, 0, 1], "radius": 0.1}]},
     "robots[0].capsules[0].link: "),
])
def test_a_model_error_names_the_scenario_field(data, change, field):
    """The arm's own field names (``left.torque_limits``) become the file's."""
    message = _error(data, lambda d: d["robots"][0].update(change))
    assert message.startswith(f"two_ur5e.yaml: {field}"), message
