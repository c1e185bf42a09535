"""The import graph of the package: lower layers never import higher ones.

Every module under src/coordspace is parsed (not imported); each ``from coordspace.X ...``
or ``import coordspace.X`` anywhere in it (function-local imports included) is an arrow from
the module's layer to X.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import coordspace

ROOT = Path(coordspace.__file__).parent

#: layer → layers it must not import
FORBIDDEN = {
    "curves": {"timing", "planning", "cspace", "io", "viz", "workflow", "verify", "study",
               "cli", "cli_outputs"},
    "io": {"timing"},
}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "coordspace" and len(parts) > 1 else None


def _arrows() -> set[tuple[str, str, str]]:
    """(layer, imported layer, file) for every import of coordspace.X in the package."""
    out = set()
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT)
        layer = rel.parts[0].removesuffix(".py")
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
                if node.module == "coordspace":  # from coordspace import io
                    names = [f"coordspace.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                target = _layer(name)
                if target is not None and target != layer:
                    out.add((layer, target, str(rel)))
    return out


def test_the_package_is_parsed():
    arrows = _arrows()
    assert ("timing", "curves", "timing/system.py") in arrows
    assert ("io", "curves", "io/scenario_file.py") in arrows


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_no_forbidden_arrow(layer):
    bad = sorted((target, where) for source, target, where in _arrows()
                 if source == layer and target in FORBIDDEN[layer])
    assert not bad, f"{layer} must not import {sorted(FORBIDDEN[layer])}: {bad}"
