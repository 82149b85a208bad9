"""The package's shape: every module imports, no two modules import each other (directly or round a loop),
and a layer imports only the layers below it (docs/architecture.md).

Imports are read from the source with ``ast``: module-level and function-level (lazy) imports alike, since a
lazy import is still a dependency; only imports under ``if TYPE_CHECKING:`` are left out (they never run).
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "handplan"

# A layer may import the layers after it in this list (and the shared modules at the package top).
LAYERS = ("run", "review", "physics", "robot", "core")
SHARED = (
    "handplan.errors",
    "handplan.results",
    "handplan.strict_yaml",
    "handplan._lazy",
    "handplan._pydrake",
)


def _modules() -> dict[str, Path]:
    mods = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(name: str, path: Path) -> set[str]:
    """The handplan modules that ``name`` imports (resolved to modules, not packages' attributes)."""
    tree = ast.parse(path.read_text())
    is_pkg = path.name == "__init__.py"
    found: set[str] = set()

    def resolve(mod: str) -> str | None:
        while mod and mod not in MODULES:
            mod = mod.rpartition(".")[0]
        return mod or None

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for c in child.orelse:
                    visit(c)
                continue
            if isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.startswith("handplan"):
                        r = resolve(a.name)
                        if r:
                            found.add(r)
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    pkg = name if is_pkg else name.rpartition(".")[0]
                    for _ in range(child.level - 1):
                        pkg = pkg.rpartition(".")[0]
                    base = f"{pkg}.{base}" if base else pkg
                if not base.startswith("handplan"):
                    continue
                for a in child.names:
                    full = f"{base}.{a.name}"
                    r = full if full in MODULES else resolve(base)
                    if r:
                        found.add(r)
            visit(child)

    visit(tree)
    found.discard(name)
    return found


GRAPH = {m: _imports(m, p) for m, p in MODULES.items()}


def _layer(mod: str) -> str | None:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in LAYERS else None


@pytest.mark.parametrize("module", sorted(set(MODULES) - {"handplan.__main__"}))
def test_every_module_imports(module):
    importlib.import_module(module)


def test_no_import_cycle_between_handplan_modules():
    # Tarjan's strongly connected components; a component of more than one module is a cycle.
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            strong(v)
    assert cycles == [], f"import cycles: {cycles}"


def test_a_layer_imports_only_the_layers_below_it():
    wrong = []
    for mod, deps in GRAPH.items():
        if mod in ("handplan", "handplan.__main__"):
            continue  # the package's front door may name anything
        lm = _layer(mod)
        for d in deps:
            ld = _layer(d)
            if lm is None:  # a shared module: imports only shared modules
                if mod not in SHARED:
                    wrong.append(f"{mod} is neither in a layer nor a shared module")
                elif d not in SHARED:
                    wrong.append(f"shared module {mod} -> {d}")
            elif ld is None:
                if d not in SHARED:
                    wrong.append(f"{mod} -> {d} (not a shared module)")
            elif LAYERS.index(ld) < LAYERS.index(lm):
                wrong.append(f"{mod} ({lm}) -> {d} ({ld})")
    assert wrong == [], "imports against the layering:\n" + "\n".join(sorted(set(wrong)))


def test_the_analysis_sees_imports():
    # the checks above are only as good as the import reader: it must find known edges
    assert "handplan.core.statics" in GRAPH["handplan.run.planner"]
    assert "handplan.errors" in GRAPH["handplan.core.statics.grasp"]
    assert len(MODULES) >= 20


def test_every_sub_package_is_installed():
    # pyproject.toml lists the packages (handplan.robots maps to robots/): a new sub-package left out would
    # import here, from the source tree, and be missing from a wheel
    import tomllib

    listed = set(
        tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    on_disk = {".".join(p.parent.relative_to(PACKAGE.parent).parts) for p in PACKAGE.rglob("__init__.py")}
    assert on_disk - listed == set()
