"""Bundled models: names, files, sidecar capsules, the published UR5e numbers, bad names."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from coordspace.exceptions import ModelError
from coordspace.robots.capsules import Capsule, capsules_from_records
from coordspace.robots.models import (
    bundled_models,
    capsules_path,
    load_capsules,
    load_model,
    model_path,
)
from coordspace.robots.urdf import UrdfArm


def test_the_bundled_models_are_listed_with_their_files():
    names = bundled_models()
    assert {"ur5e", "scara"} <= set(names)
    for name in names:
        assert model_path(name).is_file() and model_path(name).suffix == ".urdf"
        assert capsules_path(name).is_file()


def test_the_urdfs_load_without_meshes():
    for name in bundled_models():
        root = ET.parse(model_path(name)).getroot()
        assert root.find(".//mesh") is None and root.find(".//visual") is None


def test_ur5e_carries_the_published_numbers():
    arm = load_model("ur5e")
    assert arm.name == "ur5e" and arm.n_joints == 6 and arm.tcp_frame == "tool0"
    masses = [arm.model.inertias[j].mass for j in range(1, 7)]
    np.testing.assert_allclose(masses, [3.761, 8.058, 2.846, 1.37, 1.3, 0.365])
    np.testing.assert_array_equal(arm.torque_upper, [150, 150, 150, 28, 28, 28])
    assert arm.joint_velocity_limits == ((-math.pi, math.pi),) * 6
    assert arm.joint_limits == ((-2 * math.pi, 2 * math.pi),) * 6
    # zero pose of the UR's DH model: x = a2 + a3, y = −(d4 + d6), z = d1 − d5
    np.testing.assert_allclose(arm.tcp_pose(np.zeros(6)).position,
                               [-0.8172, -0.2329, 0.0628], atol=1e-12)


def test_ur5e_centres_of_mass_are_the_published_ones_in_the_dh_frames():
    """Centres of mass of UR's table, in DH frame i, mapped through the DH product."""
    arm = load_model("ur5e")
    dh_com = [[0, -0.02561, 0.00193], [0.2125, 0, 0.11336], [0.15, 0, 0.0265],
              [0, -0.0018, 0.01634], [0, 0.0018, 0.01634], [0, 0, -0.001159]]
    d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]
    a = [0, -0.425, -0.3922, 0, 0, 0]
    alpha = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    for j in range(6):
        # link j+1's frame is DH frame j turned by θ: DH frame j+1 = Tz(d) Tx(a) Rx(α) in it
        c, s = math.cos(alpha[j]), math.sin(alpha[j])
        rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        expected = np.array([a[j], 0, d[j]]) + rot @ dh_com[j]
        np.testing.assert_allclose(arm.model.inertias[j + 1].lever, expected, atol=1e-12)


def test_the_bundled_inertias_are_physical():
    """Every link's rotational inertia is positive definite and obeys the triangle inequality."""
    for name in bundled_models():
        arm = load_model(name)
        for j in range(1, arm.n_joints + 1):
            moments = np.linalg.eigvalsh(arm.model.inertias[j].inertia)
            assert moments.min() > 0
            assert moments[0] + moments[1] >= moments[2] * (1 - 1e-12)


def test_ur5e_capsules_come_from_the_sidecar():
    arm = load_model("ur5e")
    assert len(arm.capsules) == len(load_capsules(capsules_path("ur5e"))) >= 6
    frames = {c.frame for c in arm.capsules}
    assert {"upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
            "wrist_3_link"} <= frames
    assert all(0.03 <= c.radius <= 0.1 for c in arm.capsules)


def test_overrides_reach_the_arm():
    arm = load_model("scara", name="left", gravity=0.0, torque_limits=[20, 5], capsules=())
    assert arm.name == "left" and arm.capsules == ()
    assert arm.torque_limits == ((-20.0, 20.0), (-5.0, 5.0))


def test_an_unknown_bundled_model():
    with pytest.raises(ModelError, match=r"model: must be a bundled model, one of \[") as info:
        load_model("ur10")
    assert info.value.value == "ur10"
    assert "'ur5e'" in str(info.value) and "'scara'" in str(info.value)
    with pytest.raises(ModelError, match="must be a bundled model"):
        model_path("../two_scara")


def test_a_sidecar_naming_an_unknown_link(tmp_path):
    sidecar = tmp_path / "arm.capsules.yaml"
    sidecar.write_text("- {link: gripper, a: [0, 0, 0], b: [0, 0, 0.1], radius: 0.03}\n")
    with pytest.raises(ModelError, match=r"ur5e\.capsules\[0\]\.link: must be a link of the "
                                         r"URDF, one of \[") as info:
        UrdfArm(model_path("ur5e"), capsules=load_capsules(sidecar))
    assert info.value.value == "gripper"


def test_a_sidecar_record_with_a_missing_key(tmp_path):
    sidecar = tmp_path / "arm.capsules.yaml"
    sidecar.write_text("- {link: tool0, a: [0, 0, 0], b: [0, 0, 0.1]}\n")
    with pytest.raises(ModelError, match=r"arm\.capsules\.yaml\[0\]: must have exactly the keys "
                                         r".*missing \['radius'\]"):
        load_capsules(sidecar)


def test_a_sidecar_with_a_bad_point_or_radius():
    with pytest.raises(ModelError, match=r"side\[1\]\.b: must be a point \[x, y, z\]"):
        capsules_from_records([{"link": "l", "a": [0, 0, 0], "b": [0, 0, 0], "radius": 0.1},
                               {"link": "l", "a": [0, 0, 0], "b": [0, 0], "radius": 0.1}],
                              "side")
    with pytest.raises(ModelError, match=r"side\[0\]\.radius: must be ≥ 0"):
        capsules_from_records([{"link": "l", "a": [0, 0, 0], "b": [0, 0, 1], "radius": -1}],
                              "side")
    with pytest.raises(ModelError, match=r"side: must be a list"):
        capsules_from_records({"link": "l"}, "side")


def test_a_missing_or_invalid_sidecar_file(tmp_path):
    with pytest.raises(ModelError, match="capsules: must be a readable YAML file"):
        load_capsules(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("- {link: [unclosed\n")
    with pytest.raises(ModelError, match="capsules: must be valid YAML"):
        load_capsules(bad)


def test_capsule_records_are_values():
    cap = Capsule("tool0", [0, 0, 0], np.array([0.0, 0.0, 0.1]), 0.02)
    assert cap.a == (0.0, 0.0, 0.0) and cap.b == (0.0, 0.0, 0.1) and cap.radius == 0.02
    assert cap == Capsule("tool0", (0, 0, 0), (0, 0, 0.1), 0.02)
