"""The seeded scene generator: deterministic, and each scene's tag holds at a finer map."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import LineString

from coordspace import scenes as scenes_module
from coordspace.cspace import map_coordination_space
from coordspace.exceptions import CoordspaceError, ModelError
from coordspace.scenes import (
    KINDS,
    TAG_RESOLUTION,
    Scene,
    SceneError,
    diagonal_collides,
    random_scene,
    scenes,
)


def _geometry(scene: Scene) -> list:
    """Everything that makes a scene: per robot its links, base, limits and path points."""
    out = []
    for task in scene.scenario.robots:
        arm, path = task.arm, task.path
        s = np.concatenate((path.breakpoints, np.linspace(0.0, 1.0, 17)))
        out.append(([(link.length, link.mass, link.radius) for link in arm.links], arm.base,
                    arm.base_angle, arm.elbow, arm.torque_limits, task.path_speed_limit,
                    [type(p).__name__ for p in path.pieces], path.position(s).tolist()))
    return [*out, scene.scenario.safety_margin]


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_gives_the_same_scene(kind):
    first, again = random_scene(2031, kind), random_scene(2031, kind)
    assert first == again
    assert _geometry(first) == _geometry(again)
    assert (first.label, first.components, first.attempts) == (
        again.label, again.components, again.attempts)
    assert first.label.startswith(f"{kind}-") and first.label.endswith("-s2031")
    other = random_scene(2032, kind)
    assert _geometry(other) != _geometry(first)


def test_scenes_are_random_scene_of_consecutive_seeds():
    batch = scenes(2, "multi", seed=40)
    assert [s.seed for s in batch] == [40, 41]
    assert batch[1] == random_scene(41, "multi")
    assert scenes(0, "single") == []


def _clearance(scenario, s1, s2):
    """Minimum capsule distance [m] between the robots at each (s1, s2), by shapely."""
    (jp1, jp2), (a1, a2) = scenario.joint_paths, scenario.arms
    p1, p2 = jp1.points(s1), jp2.points(s2)
    return np.array([
        min(LineString(p1[k, i:i + 2]).distance(LineString(p2[k, j:j + 2]))
            - a1.radii[i] - a2.radii[j]
            for i in range(a1.n_joints) for j in range(a2.n_joints))
        for k in range(len(s1))])


def _confirm(scene: Scene) -> None:
    """The tag holds on the tagging map and on one twice as fine.

    The finer map's monotone staircase keeps the margin at its corners (by shapely).
    """
    assert scene.resolution == TAG_RESOLUTION
    coarse = map_coordination_space(scene.scenario, resolution=scene.resolution)
    fine = map_coordination_space(scene.scenario, resolution=2 * scene.resolution)
    assert len(coarse.components) == len(fine.components) == scene.components
    assert coarse.monotone.exists and fine.monotone.exists
    points = fine.monotone.points
    clear = _clearance(scene.scenario, points[:, 0], points[:, 1])
    assert np.min(clear) > scene.scenario.safety_margin


@pytest.mark.parametrize("seed", [1, 2026, 77])
def test_single_scene_has_one_component_and_a_colliding_diagonal(seed):
    scene = random_scene(seed, "single")
    assert scene.kind == "single" and scene.components == 1
    assert all(len(t.path.pieces) == 1 for t in scene.scenario.robots)  # straight lines
    _confirm(scene)
    assert diagonal_collides(scene.scenario)
    s = np.linspace(0.0, 1.0, 2001)  # the same samples, by shapely
    assert np.min(_clearance(scene.scenario, s, s)) <= scene.scenario.safety_margin


@pytest.mark.parametrize("seed", [1, 2026, 77, 5])
def test_multi_scene_has_several_components(seed):
    scene = random_scene(seed, "multi")
    assert scene.kind == "multi" and scene.components >= 2
    _confirm(scene)
    family = scene.label.split("-")[1]
    assert family in {"s", "3wp", "4wp", "5wp", "arc"}
    if family.endswith("wp"):
        assert len(scene.scenario.robots[0].path.pieces) == int(family[0]) - 1


def test_unknown_kind_is_refused_with_the_valid_kinds():
    with pytest.raises(CoordspaceError) as info:
        random_scene(1, "double")
    assert isinstance(info.value, ModelError)
    text = str(info.value)
    assert "'double'" in text and "'single'" in text and "'multi'" in text
    with pytest.raises(ModelError, match="kind"):
        scenes(3, "triple")
    with pytest.raises(ModelError, match="count"):
        scenes(-1, "single")
    with pytest.raises(ModelError, match="seed"):
        random_scene(-3, "single")


def test_no_scene_within_the_attempts_raises_with_the_reasons(monkeypatch):
    def reject(*args):
        raise scenes_module._Reject("components")

    monkeypatch.setattr(scenes_module, "MAX_ATTEMPTS", 3)
    monkeypatch.setattr(scenes_module, "_tag", reject)
    with pytest.raises(SceneError) as info:
        random_scene(9, "multi")
    err = info.value
    assert isinstance(err, CoordspaceError)
    assert (err.kind, err.seed, err.attempts, err.reasons) == ("multi", 9, 3, {"components": 3})
    assert "'multi'" in str(err) and "seed 9" in str(err)
