"""The package's layers import only downwards (physics never imports numerics, ...).

Every ``import`` in ``src/swellgrow``, including those inside functions, is checked
against the layer order below; a new module that breaks it fails here with the line.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "swellgrow"

# what each part may import from swellgrow, besides itself
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "parameters": {"errors"},
    "physics": {"errors", "parameters"},
    "numerics": {"errors", "physics"},
    "scenario": {"errors", "parameters", "physics"},
    "models": {"errors", "parameters", "physics", "numerics", "scenario"},
    "solve": {"errors", "models", "scenario"},
    "io": {"", "errors", "parameters", "physics", "scenario", "models", "solve"},
    "analysis": {"", "errors", "parameters", "physics", "scenario", "models", "solve", "io"},
    "figures": {"", "errors", "parameters", "physics", "scenario", "models", "solve", "io"},
}
# the light core must not pull in an extra at import time (they are imported lazily)
CORE = ("errors", "parameters", "physics", "numerics", "scenario", "models", "solve")
EXTRAS = {"matplotlib", "xarray", "h5netcdf", "netCDF4", "emcee", "SALib", "dask", "distributed"}


def _part(path: Path) -> str:
    rel = path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def _imports(path: Path):
    """``(line, module, top_level)`` of every absolute import in ``path``."""
    tree = ast.parse(path.read_text())
    top = set(map(id, tree.body))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, id(node) in top
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}:{node.lineno}: use absolute imports"
            yield node.lineno, node.module or "", id(node) in top


def _sources():
    return sorted(p for p in SRC.rglob("*.py") if _part(p) not in ("__init__", "cli"))


def violations(path: Path, part: str) -> list[str]:
    """The imports of ``path`` (a module of ``part``) that go up or sideways."""
    found = []
    for line, module, _ in _imports(path):
        names = module.split(".")
        if names[0] != "swellgrow":
            continue
        target = names[1] if len(names) > 1 else ""
        if target in ("", *ALLOWED) and target != part and target not in ALLOWED[part]:
            found.append(f"{path.name}:{line}: {part} imports {module}")
    return found


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_go_down_the_layers(path: Path) -> None:
    part = _part(path)
    assert part in ALLOWED, f"{part}: a new part of the package; give it a layer in ALLOWED"
    assert violations(path, part) == []


@pytest.mark.parametrize(
    "path",
    [p for p in _sources() if _part(p) in CORE],
    ids=lambda p: str(p.relative_to(SRC)),
)
def test_core_imports_no_optional_dependency_at_module_level(path: Path) -> None:
    for line, module, top_level in _imports(path):
        assert not (top_level and module.split(".")[0] in EXTRAS), f"{path.name}:{line}: {module}"


def test_the_checker_sees_a_lazy_upward_import(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\n\ndef f():\n    from swellgrow.numerics import bdf\n")
    assert violations(bad, "physics") == ["bad.py:4: physics imports swellgrow.numerics"]
    assert violations(bad, "models") == []
