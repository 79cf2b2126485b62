"""The package's layering and privacy rules, checked on the source (README, "Layout").

* A module imports only modules of its own layer or of lower layers.
* No module imports another module's underscore names.
"""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "lmicontrol"

# lowest first; a module belongs to the layer of its first path component
LAYERS = [
    ("core", {"errors", "files", "reproducibility", "provenance", "options", "lmi"}),
    ("models", {"models"}),
    ("systems", {"weights", "interconnect", "lft", "lpv_plants", "trajectories"}),
    ("analysis", {"analysis"}),
    ("synthesis", {"synthesis"}),
    ("simulation", {"simulation"}),
    ("typed objects", {"controllers", "io"}),
    ("cases", {"cases"}),
    ("presentation", {"plotting", "diagrams", "report"}),
    ("glue", {"config", "pipeline"}),
]
RANK = {name: i for i, (_, names) in enumerate(LAYERS) for name in names}


def _modules():
    return sorted(p for p in PACKAGE.rglob("*.py"))


def _dotted(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path):
    """(imported lmicontrol module, imported names) for every import in the file."""
    tree = ast.parse(path.read_text())
    here = _dotted(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("lmicontrol"):
                    yield alias.name, []
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("lmicontrol"):
                names = [a.name for a in node.names]
                if node.module is None:          # from . import x: x is a module
                    for n in names:
                        yield f"{mod}.{n}", []
                else:
                    yield mod, names


def _layer(dotted: str) -> str:
    parts = dotted.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_every_module_has_a_layer():
    unknown = sorted({_layer(_dotted(p)) for p in _modules()} - set(RANK) - {""})
    assert unknown == [], f"modules outside the layer map: {unknown}"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_respect_layers_and_privacy(path):
    here = _layer(_dotted(path))
    if not here:
        return
    bad = []
    for mod, names in _imports(path):
        there = _layer(mod)
        if there in RANK and RANK[there] > RANK[here]:
            bad.append(f"{mod} (layer {LAYERS[RANK[there]][0]!r} above {LAYERS[RANK[here]][0]!r})")
        if mod != _dotted(path):
            bad += [f"{mod}.{n} (private name)" for n in names if n.startswith("_")]
        if any(part.startswith("_") and not part.startswith("__") for part in mod.split(".")):
            bad.append(f"{mod} (private module)")
    assert bad == [], f"{path.relative_to(PACKAGE)} imports " + "; ".join(bad)
