"""The package's layers, read from its imports: downward only, and no circles.

Every import of one of the package's modules by another counts, at the top of a module or
inside a function (a deferred import is a dependency all the same).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import cochlea

PACKAGE = Path(cochlea.__file__).parent
#: The layers from the ground up; a module imports from its own layer or those below.
LAYERS = ("base", "model", "discretisation", "solvers", "extensions", "studies", "paper")
TOP = ("cochlea", "cochlea.cli", "cochlea.__main__")


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path) -> set[str]:
    """The package's modules that ``path`` imports (resolved to modules, not names)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("cochlea")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.startswith("cochlea"):
                target = node.module
            else:
                continue
            for a in node.names:           # `from . import fe` names a module
                candidate = f"{target}.{a.name}"
                found.add(candidate if candidate in MODULES else target)
    return {m for m in found if m in MODULES and m != name}


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}
GRAPH = {name: imports(path) for name, path in MODULES.items()}


def layer(name: str) -> int:
    if name in TOP:
        return len(LAYERS)
    return LAYERS.index(name.split(".")[1])


def test_every_module_is_in_a_layer():
    assert {p.name for p in PACKAGE.iterdir() if p.is_dir() and p.name != "__pycache__"} == \
        set(LAYERS)
    assert all(name in TOP or name.split(".")[1] in LAYERS for name in MODULES)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_only_run_down_the_layers(name):
    up = sorted(m for m in GRAPH[name] if layer(m) > layer(name))
    assert not up, f"{name} (layer {layer(name)}) imports from higher layers: {up}"


def test_no_import_circles():
    state: dict[str, int] = {}

    def visit(name, path):
        state[name] = 1
        for m in sorted(GRAPH[name]):
            if state.get(m) == 1:
                cycle = path[path.index(m):] + [m]
                raise AssertionError(f"import circle: {' -> '.join(cycle)}")
            if m not in state:
                visit(m, path + [m])
        state[name] = 2

    for name in sorted(GRAPH):
        if name not in state:
            visit(name, [name])


def test_the_short_names_a_reader_types():
    for name in ("BoxModel", "Mesh", "Study", "Reading", "fe", "wfe", "segments",
                 "decomposition", "dispersion", "partition", "sweeps", "blas_threads"):
        assert hasattr(cochlea, name) and name in cochlea.__all__
    assert cochlea.fe is cochlea.solvers.fe


def test_nothing_cites_an_issue_number():
    """Code, tests and book explain themselves: no "issue N" that a reader cannot look up."""
    root = PACKAGE.parent
    files = [*PACKAGE.rglob("*.py"), *(root / "tests").glob("*.py"),
             *(root / "benchmarks").glob("*.py"), *(root / "book").glob("*.md"),
             root / "README.md", root / "CONTRIBUTING.md", root / "environment-notes.md"]
    pattern = re.compile(r"\bissues? \d+|\bissue #\d+", re.IGNORECASE)
    hits = [f"{p.relative_to(root)}:{i}: {line.strip()}" for p in files
            for i, line in enumerate(p.read_text().splitlines(), 1) if pattern.search(line)]
    assert not hits, "\n".join(hits)


#: The most lines a module may have: one concept, readable in a sitting.
MAX_LINES = 700


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_is_too_long(name):
    lines = len(MODULES[name].read_text().splitlines())
    assert lines <= MAX_LINES, f"{name}: {lines} lines (at most {MAX_LINES})"
