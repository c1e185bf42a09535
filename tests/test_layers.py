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

ABOVE_CORE = {"planning", "verify", "viz", "workflow", "text", "cli", "cli_study", "study"}

#: layer → layers it must not import (docs/architecture.md)
FORBIDDEN = {
    "exceptions": {"*"},
    "defaults": {"*"},
    "_version": {"*"},
    "budget": {"*"} - {"exceptions"},
    "geometry": {"robots", "paths", "scenario", "curves", "io", "cspace", "timing"} | ABOVE_CORE,
    "robots": {"geometry", "paths", "scenario", "curves", "io", "cspace", "timing"} | ABOVE_CORE,
    "paths": {"scenario", "curves", "io", "cspace", "timing"} | ABOVE_CORE,
    "scenario": {"curves", "io", "cspace", "timing"} | ABOVE_CORE,
    "curves": {"timing", "planning", "cspace", "io", "viz", "workflow", "verify", "study",
               "cli", "cli_study"},
    "io": {"timing", "cspace"} | ABOVE_CORE,
    "cspace": {"timing"} | ABOVE_CORE,
    "timing": {"cspace"} | ABOVE_CORE,
    "scenes": ABOVE_CORE,
    "planning": ABOVE_CORE - {"planning"},
    "verify": {"timing", "planning", "viz", "workflow", "text", "cli", "cli_study", "study"},
    "viz": {"planning", "verify", "workflow", "text", "cli", "cli_study", "study"},
    "workflow": {"cli", "cli_study", "study"},
    "text": {"workflow", "cli", "cli_study", "study"},
    "study": {"cli", "cli_study"},
}

#: the io modules that write files: viz draws, it never writes
IO_WRITERS = ("coordspace.io.atomic", "coordspace.io.exports", "coordspace.io.plan_folder",
              "coordspace.io.map_file", "coordspace.io.comparison", "coordspace.io.plan_reader")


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
    forbidden = FORBIDDEN[layer]
    bad = sorted((target, where) for source, target, where in _arrows()
                 if source == layer and (target in forbidden or "*" in forbidden)
                 and not ("*" in forbidden and target == "exceptions" and layer == "budget"))
    assert not bad, f"{layer} must not import {sorted(forbidden)}: {bad}"


def test_viz_never_imports_an_io_writer():
    bad = []
    for path in (ROOT / "viz").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module in IO_WRITERS:
                bad.append((path.name, node.module))
    assert not bad


def test_the_layers_have_no_cycle():
    graph: dict[str, set[str]] = {}
    for source, target, _ in _arrows():
        if source != "__init__":
            graph.setdefault(source, set()).add(target)
    state: dict[str, int] = {}

    def visit(node: str, trail: tuple[str, ...]) -> None:
        if state.get(node) == 2:
            return
        assert state.get(node) != 1, f"import cycle: {' -> '.join((*trail, node))}"
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            visit(nxt, (*trail, node))
        state[node] = 2

    for node in sorted(graph):
        visit(node, ())
