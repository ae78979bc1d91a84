"""Meta-test: dependencies point one way (style.md): core <- numerics <- library <- scissor
<- cli/reporting, io beside core. A module may import only from its own layer or below."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "bondlift"
RANK = {"errors": 0, "units": 0, "core": 1, "io": 1.5, "numerics": 2, "library": 3,
        "scissor": 4, "reporting": 5, "fmu": 5, "explorer": 5.5, "cli": 6, "examples": 0,
        "presets": 0, "__init__": 7, "__main__": 7}


def layer(module: Path) -> str:
    relative = module.relative_to(PACKAGE)
    return relative.parts[0].removesuffix(".py")


def imported_layers(module: Path) -> set[str]:
    tree = ast.parse(module.read_text())
    layers = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        for name in names:
            parts = name.split(".")
            if parts[0] == "bondlift" and len(parts) > 1:
                layers.add(parts[1])
    return layers


MODULES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("module", MODULES, ids=lambda m: str(m.relative_to(PACKAGE)))
def test_imports_point_down_the_layers(module):
    own = layer(module)
    for target in imported_layers(module):
        assert RANK[target] <= RANK[own], f"{own} must not import from {target}"


def test_every_layer_is_ranked():
    assert {layer(m) for m in MODULES} <= set(RANK)
