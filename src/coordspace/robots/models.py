"""Bundled robot models: URDF files shipped in ``coordspace/data/models`` with capsule sidecars.

Each model ``<name>`` is a URDF ``<name>.urdf`` (kinematics, inertia, limits; no meshes) and a
sidecar ``<name>.capsules.yaml`` listing its collision capsules as
``{link, a: [x, y, z], b: [x, y, z], radius}`` in the link's frame [m]. The sources of every
number are stated in the files' comments.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

from coordspace.exceptions import ModelError
from coordspace.robots.capsules import Capsule, capsules_from_records
from coordspace.robots.urdf import UrdfArm

__all__ = ["bundled_models", "capsules_path", "load_capsules", "load_model", "model_path"]


def _models_dir() -> Path:
    return Path(str(resources.files("coordspace") / "data" / "models"))


def bundled_models() -> tuple[str, ...]:
    """Names of the bundled models, sorted (e.g. ``("scara", "ur5e")``)."""
    return tuple(sorted(p.stem for p in _models_dir().glob("*.urdf")))


def _check_name(name: object) -> str:
    names = bundled_models()
    if not isinstance(name, str) or name not in names:
        raise ModelError("model", name, f"must be a bundled model, one of {list(names)}")
    return name


def model_path(name: str) -> Path:
    """Path of a bundled model's URDF file.

    Raises:
        ModelError: ``name`` is not a bundled model (the message lists them).
    """
    return _models_dir() / f"{_check_name(name)}.urdf"


def capsules_path(name: str) -> Path:
    """Path of a bundled model's capsule sidecar ``<name>.capsules.yaml``."""
    return _models_dir() / f"{_check_name(name)}.capsules.yaml"


def load_capsules(path: str | Path) -> tuple[Capsule, ...]:
    """Capsules from a sidecar YAML file (a list of ``{link, a, b, radius}``).

    Raises:
        ModelError: The file is missing, not YAML, or a record is invalid.
    """
    path = Path(path)
    try:
        records = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ModelError("capsules", str(path), f"must be a readable YAML file: {exc}") from exc
    except yaml.YAMLError as exc:
        raise ModelError("capsules", str(path), f"must be valid YAML: {exc}") from exc
    return capsules_from_records(records, path.name)


def load_model(name: str, /, **overrides: object) -> UrdfArm:
    """A bundled model as a :class:`UrdfArm`, with its capsules from the sidecar.

    Args:
        name: A name of :func:`bundled_models`.
        **overrides: Keyword arguments of :class:`UrdfArm` (``base``, ``gravity``,
            ``torque_limits``, ``joint_velocity_limits``, ``name`` (the robot's name, default
            the model name), ``capsules`` (replacing the sidecar's), ...).

    Returns:
        The arm; its ``name`` defaults to the model name.

    Raises:
        ModelError: An unknown model name (listing the bundled ones) or a bad override.
    """
    path = model_path(name)
    if "capsules" not in overrides:
        sidecar = capsules_path(name)
        overrides["capsules"] = load_capsules(sidecar) if sidecar.is_file() else ()
    overrides.setdefault("name", name)
    return UrdfArm(path, **overrides)
