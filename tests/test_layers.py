"""Imports go one way: support, params -> model -> control -> sim -> experiments -> cli.

Parses every module of the package and checks that no module imports a later layer
(imports at module level and inside functions; those under ``if TYPE_CHECKING:`` are
annotations only and not counted), and that module-level imports have no cycles (an
import inside a function, run when called, may reach back into its own package, as
``Scenario.replace`` does to validate the changed scenario with the loader).
"""

from __future__ import annotations

import ast
from pathlib import Path

import heliafc

PACKAGE = Path(heliafc.__file__).parent
LAYERS = {"_jit": 0, "support": 0, "params": 1, "model": 2, "control": 3, "sim": 4}
LAYERS |= {"experiments": 5, "gym": 5, "interop": 5, "cli": 6}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = ["heliafc", *rel.parts]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(path: Path, module_level: bool = False) -> set[str]:
    tree = ast.parse(path.read_text())
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip |= {id(n) for stmt in node.body for n in ast.walk(stmt)}
        if module_level and isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            skip |= {id(n) for n in ast.walk(node)}
    names = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names |= {f"{node.module}.{a.name}" for a in node.names}
    return {n for n in names if n.startswith("heliafc.")}


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_imports_go_one_way() -> None:
    modules = _modules()
    bad = []
    for name, path in modules.items():
        own = _layer(name)
        if own is None:
            continue  # the package's lazy public __init__
        for imported in _imports(path):
            other = _layer(imported)
            if other is not None and other > own:
                bad.append(f"{name} imports {imported}")
    assert not bad, "\n".join(sorted(bad))


def test_no_import_cycles_between_modules() -> None:
    modules = _modules()
    graph = {
        name: {m for m in _imports(path, module_level=True) if m in modules and m != name}
        for name, path in modules.items()
    }
    # a package's __init__ re-exporting its modules is not a cycle with them
    for name in graph:
        graph[name] = {m for m in graph[name] if not m.startswith(name + ".")}
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node: str, stack: list[str]) -> bool:
        state[node] = 1
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle.extend(
                    stack[stack.index(nxt) :] + [node, nxt] if nxt in stack else [node, nxt]
                )
                return True
            if state.get(nxt) is None and visit(nxt, [*stack, node]):
                return True
        state[node] = 2
        return False

    for name in sorted(graph):
        if state.get(name) is None and visit(name, []):
            break
    assert not cycle, " -> ".join(cycle)
