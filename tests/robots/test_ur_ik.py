"""Closed-form UR inverse kinematics against an independent forward kinematics (pinocchio)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from coordspace.exceptions import ModelError, UnreachableError
from coordspace.robots.ur_ik import (
    UR5E,
    PoseUnreachableError,
    branch_of,
    select_branch,
    ur_fk,
    ur_ik,
)

ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)


def dh_model(dh):
    """A pinocchio chain built from the DH table: joint i+1 placed at Tz(d_i) Tx(a_i) Rx(α_i)."""
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i in range(6):
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        placement = (pin.SE3(np.eye(3), np.array([0.0, 0.0, dh.d[i]]))
                     * pin.SE3(np.eye(3), np.array([dh.a[i], 0.0, 0.0]))
                     * pin.SE3(pin.utils.rotate("x", ALPHA[i]), np.zeros(3)))
    model.addFrame(pin.Frame("flange", parent, 0, placement, pin.FrameType.OP_FRAME))
    return model


MODEL = dh_model(UR5E)
DATA = MODEL.createData()
FLANGE = MODEL.getFrameId("flange")


def pin_fk(q):
    pin.framesForwardKinematics(MODEL, DATA, np.asarray(q, dtype=float))
    return DATA.oMf[FLANGE].homogeneous


def test_ur_fk_is_the_dh_product():
    rng = np.random.default_rng(3)
    for q in rng.uniform(-math.pi, math.pi, (50, 6)):
        assert np.abs(ur_fk(UR5E, q) - pin_fk(q)).max() < 1e-14


def test_every_solution_reaches_the_pose():
    rng = np.random.default_rng(0)
    worst_p = worst_r = 0.0
    counts = []
    for q in rng.uniform(-math.pi, math.pi, (300, 6)):
        target = pin.SE3(pin_fk(q))
        sols = ur_ik(UR5E, target.homogeneous)
        counts.append(len(sols))
        back = [np.angle(np.exp(1j * (s - q))) for s in sols.values()]
        assert min(np.abs(b).max() for b in back) < 1e-8  # the drawn q is one of them
        for s in sols.values():
            err = pin.log6(target.actInv(pin.SE3(pin_fk(s))))
            worst_p = max(worst_p, np.linalg.norm(err.linear))
            worst_r = max(worst_r, np.linalg.norm(err.angular))
            assert np.all(np.abs(s) <= math.pi)
    assert worst_p < 1e-10 and worst_r < 1e-10
    assert max(counts) == 8


def test_the_branch_flags_are_the_solutions_keys():
    rng = np.random.default_rng(1)
    for q in rng.uniform(-math.pi, math.pi, (200, 6)):
        for key, s in ur_ik(UR5E, pin_fk(q)).items():
            assert branch_of(UR5E, s) == key


def test_the_usual_pose_is_left_up_noflip():
    q = np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
    assert branch_of(UR5E, q) == ("left", "up", "noflip")
    got = select_branch(UR5E, pin_fk(q), {"shoulder": "left", "elbow": "up", "wrist": "noflip"})
    assert np.allclose(got, q, atol=1e-12)


def test_shoulder_left_means_the_wrist_centre_behind_x1():
    """left ⇔ x1·w < 0, with w the wrist centre (frame 5) from pinocchio."""
    rng = np.random.default_rng(5)
    for q in rng.uniform(-math.pi, math.pi, (100, 6)):
        for key, s in ur_ik(UR5E, pin_fk(q)).items():
            pin.forwardKinematics(MODEL, DATA, s)
            w = DATA.oMi[6].translation  # joint 6's origin = frame 5's origin
            x1 = np.array([math.cos(s[0]), math.sin(s[0]), 0.0])
            assert (x1 @ w < 0) == (key[0] == "left")


def test_elbow_up_puts_the_elbow_above_the_shoulder_wrist_line():
    rng = np.random.default_rng(2)
    checked = 0
    for q in rng.uniform(-math.pi, math.pi, (200, 6)):
        for key, s in ur_ik(UR5E, pin_fk(q)).items():
            pin.forwardKinematics(MODEL, DATA, s)
            sh, el, j4, w = (DATA.oMi[i].translation for i in (2, 3, 4, 6))
            x1 = np.array([math.cos(s[0]), math.sin(s[0]), 0.0])
            if np.sign(x1 @ j4) != np.sign(x1 @ w):
                continue
            u, v = j4 - sh, el - sh
            perp = v - u * (v @ u) / (u @ u)
            assert (perp[2] > 0) == (key[1] == "up")
            checked += 1
    assert checked > 1000


def test_wrist_singular_pose_still_solves():
    q = np.array([0.3, -1.2, 1.4, -0.5, 0.0, 0.7])
    sols = ur_ik(UR5E, pin_fk(q))
    assert sols
    for s in sols.values():
        assert np.abs(pin_fk(s) - pin_fk(q)).max() < 1e-10


def test_unreachable_pose_has_no_solution():
    pose = np.eye(4)
    pose[:3, 3] = [1.5, 0.0, 0.2]
    assert ur_ik(UR5E, pose) == {}
    with pytest.raises(PoseUnreachableError) as info:
        select_branch(UR5E, pose, ("left", "up", "noflip"), robot="left arm")
    assert isinstance(info.value, UnreachableError)
    assert info.value.robot == "left arm" and "none" in str(info.value)


@pytest.mark.parametrize("branch", [{"shoulder": "left", "elbow": "up"},
                                    {"shoulder": "left", "elbow": "sideways", "wrist": "flip"},
                                    {"shoulder": "left", "elbow": "up", "wrist": "flip", "x": 1}])
def test_bad_flags_raise(branch):
    with pytest.raises(ModelError):
        select_branch(UR5E, pin_fk(np.zeros(6)), branch)
