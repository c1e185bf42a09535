"""The compiled path-torque RNEA (urdf_rnea) against pinocchio's rnea and generalized gravity,
called per point on the bundled UR5e and SCARA and on a URDF with unaligned axes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from coordspace.exceptions import ModelError
from coordspace.robots.models import load_model
from coordspace.robots.urdf_rnea import chain_arrays, path_coefficients

TILTED_BASE = {"xyz": [0.3, -0.2, 0.75], "rpy": [0.2, -0.4, 1.1]}


def _link(name: str, mass: float, xyz: str, rpy: str, inertia: str) -> str:
    return (f'<link name="{name}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/>'
            f'<mass value="{mass}"/><inertia {inertia}/></inertial></link>')


def _joint(name: str, parent: str, child: str, xyz: str, rpy: str, axis: str | None,
           kind: str = "revolute") -> str:
    axis_tag = "" if axis is None else f'<axis xyz="{axis}"/>'
    limit = "" if kind == "fixed" else '<limit lower="-3" upper="3" effort="10" velocity="2"/>'
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>{axis_tag}{limit}</joint>')


FULL = 'ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"'
SKEWED = "".join([
    '<robot name="skewed"><link name="base"/>',
    _joint("j1", "base", "l1", "0.1 -0.05 0.2", "0.3 -0.2 0.5", "0 0 1"),
    _link("l1", 2.5, "0.02 0.1 0.05", "0.1 0.2 -0.3", FULL),
    _joint("j2", "l1", "l2", "0.0 0.15 0.3", "-0.4 0.1 0.2", "0.36 0.48 0.8"),
    _link("l2", 1.7, "0.2 -0.01 0.03", "0 0.5 0", FULL),
    _joint("f", "l2", "l2b", "0.3 0.0 0.1", "0.2 0.3 -0.1", None, "fixed"),
    _link("l2b", 0.8, "0.05 0.02 -0.04", "0.3 0 0.2", FULL),
    _joint("j3", "l2b", "l3", "0.1 0.1 0.0", "0 0 0", "0 -1 0"),
    _link("l3", 0.9, "0.1 0.0 0.02", "0 0 0", FULL),
    _joint("j4", "l3", "l4", "0.25 0.0 -0.05", "1.2 0 -0.7", "1 0 0"),
    _link("l4", 0.4, "0.0 0.03 0.06", "0.2 0.1 0", FULL),
    '</robot>',
])


def _skewed_model() -> pin.Model:
    model = pin.buildModelFromXML(SKEWED)
    model.gravity = pin.Motion(np.r_[2.1, -3.4, -8.7, 0.0, 0.0, 0.0])
    return model


def _reference(model: pin.Model, q, d1, d2):
    """pinocchio per point: rnea(model0, q, 0, q'), rnea(model0, q, q', q''), g(q)."""
    model0 = model.copy()
    model0.gravity = pin.Motion.Zero()
    data, data0 = model.createData(), model0.createData()
    zero = np.zeros(model.nv)
    a = np.array([pin.rnea(model0, data0, qi, zero, di) for qi, di in zip(q, d1, strict=True)])
    b = np.array([pin.rnea(model0, data0, qi, di, ei)
                  for qi, di, ei in zip(q, d1, d2, strict=True)])
    c = np.array([pin.computeGeneralizedGravity(model, data, qi) for qi in q])
    return a, b, c


def _samples(n: int, count: int = 200, seed: int = 7):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (count, n)), rng.uniform(-3.0, 3.0, (count, n)),
            rng.uniform(-10.0, 10.0, (count, n)))


def _assert_close(ours, ref):
    for x, y in zip(ours, ref, strict=True):
        assert x.shape == y.shape
        np.testing.assert_allclose(x, y, rtol=1e-10, atol=1e-10 * np.abs(y).max())


@pytest.mark.parametrize("name", ["ur5e", "scara"])
@pytest.mark.parametrize("base", [None, TILTED_BASE])
def test_bundled_models_match_pinocchio(name, base):
    model = load_model(name, gravity=9.81, base=base).model
    q, d1, d2 = _samples(model.nv)
    _assert_close(path_coefficients(chain_arrays(model), q, d1, d2), _reference(model, q, d1, d2))


def test_unaligned_axes_fixed_joint_and_rotated_placements_match_pinocchio():
    model = _skewed_model()
    kinds = [model.joints[k].shortname() for k in range(1, model.njoints)]
    assert "JointModelRevoluteUnaligned" in kinds and "JointModelRX" in kinds
    assert model.njoints - 1 == 4  # the fixed joint is folded into a placement
    q, d1, d2 = _samples(model.nv)
    _assert_close(path_coefficients(chain_arrays(model), q, d1, d2), _reference(model, q, d1, d2))


def test_armature_enters_as_pinocchio_rnea():
    model = _skewed_model()
    model.armature = np.array([0.3, 0.1, 0.05, 0.02])
    q, d1, d2 = _samples(model.nv, count=20)
    ours = path_coefficients(chain_arrays(model), q, d1, d2)
    _assert_close(ours, _reference(model, q, d1, d2))
    # the coefficients define the torque along the path: τ = a s̈ + b ṡ² + c
    sd, sdd = 0.7, -1.3
    tau = np.array([pin.rnea(model, model.createData(), qi, di * sd, ei * sd**2 + di * sdd)
                    for qi, di, ei in zip(q, d1, d2, strict=True)])
    a, b, c = ours
    np.testing.assert_allclose(a * sdd + b * sd**2 + c, tau, rtol=1e-10,
                               atol=1e-10 * np.abs(tau).max())


def test_single_point_and_empty_batches():
    model = load_model("ur5e", gravity=9.81).model
    chain = chain_arrays(model)
    q, d1, d2 = _samples(6, count=1)
    _assert_close(path_coefficients(chain, q, d1, d2), _reference(model, q, d1, d2))
    empty = np.zeros((0, 6))
    assert all(x.shape == (0, 6) for x in path_coefficients(chain, empty, empty, empty))


def test_bad_shapes_are_refused():
    chain = chain_arrays(load_model("scara").model)
    good = np.zeros((3, 2))
    with pytest.raises(ModelError, match=r"dq_ds: must have shape \(N, 2\)"):
        path_coefficients(chain, good, np.zeros((4, 2)), good)
    with pytest.raises(ModelError, match="q: must have shape"):
        path_coefficients(chain, np.zeros(2), good, good)


def test_non_revolute_and_branched_models_are_refused():
    prismatic = SKEWED.replace('name="j3" type="revolute"', 'name="j3" type="prismatic"')
    with pytest.raises(ModelError, match="one-angle revolute joint"):
        chain_arrays(pin.buildModelFromXML(prismatic))
    branched = SKEWED.replace('<parent link="l3"/>', '<parent link="l1"/>')
    with pytest.raises(ModelError, match="serial chain"):
        chain_arrays(pin.buildModelFromXML(branched))
