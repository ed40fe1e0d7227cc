"""The shape of the code: no import circles among grmtool's modules, and imports go down the
layers only (docs/architecture.md, "The layers").

Read from the source with :mod:`ast` (nothing is imported): every ``import`` and
``from ... import`` counts, at module level and inside functions alike. A module's layer is
its package below ``grmtool`` (``grmtool.dynamics.fast`` is in ``dynamics``); the few
modules still at the root are given the layer of the folder they belong to (ROOT_LAYER),
so the rules read the same before and after they move into their folders.
"""
from __future__ import annotations

import ast
from pathlib import Path

PKG_DIR = Path(__file__).resolve().parents[2] / "grmtool"

#: root modules and the layer they belong to (errors: every layer raises its types)
ROOT_LAYER = {"errors": "errors", "__init__": "grmtool"}

#: layer -> the layers it must not import (directly or inside a function)
FORBIDDEN = {
    "schema": {"model", "dynamics", "analysis", "output", "sizing", "sweep", "view", "cli"},
    "model": {"dynamics", "analysis", "output", "sizing", "sweep", "view", "cli"},
    "dynamics": {"analysis", "output", "sizing", "sweep", "view", "cli"},
}
#: imported by no other layer
TOP = {"cli"}

#: Import circles allowed (none: a new one fails the test).
KNOWN: list[tuple[str, str]] = []

#: Imports against the layers that are allowed, each with its reason (module, imported).
KNOWN_LAYER = [
    # the pint registry keeps its parsed definitions in the tool's cache folder, which the
    # kernel cache owns (dynamics/kernelcache.py cache_dir, through dynamics/generated.py);
    # a function-level import, only when a file writes a unit
    ("grmtool.schema.units", "grmtool.dynamics.generated"),
]


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG_DIR.rglob("*.py")):
        parts = list(p.relative_to(PKG_DIR.parent).with_suffix("").parts)
        if "__pycache__" in parts:
            continue
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def _imports(name: str, path: Path, modules) -> set[str]:
    """The grmtool modules ``name`` imports (a ``from pkg import x`` of a module x counts
    as an import of ``pkg.x``, else of ``pkg``)."""
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in modules:
                    found.add(a.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1])
                base = f"{base}.{node.module}" if node.module else base
            else:
                base = node.module or ""
            if base == "grmtool" and all(a.name == "__version__" for a in node.names):
                continue        # the version string of the package's root: no layer
            for a in node.names:
                if f"{base}.{a.name}" in modules:
                    found.add(f"{base}.{a.name}")
                elif base in modules:
                    found.add(base)
    found.discard(name)
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(KNOWN)
    return {m: {t for t in _imports(m, p, modules) if (m, t) not in known}
            for m, p in modules.items()}


def _layer(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "grmtool"
    if len(parts) == 2 and (PKG_DIR / f"{parts[1]}.py").is_file():
        return ROOT_LAYER.get(parts[1], parts[1])
    return parts[1]


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle through each strongly connected component of more than one module
    (Tarjan's algorithm, then a shortest path back to the start inside the component)."""
    index, low, stack, on, comps = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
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
                comps.append(set(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    circles = []
    for comp in comps:
        start = min(comp)
        prev, frontier = {start: None}, [start]
        end = None
        while frontier and end is None:      # breadth first inside the component
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & comp):
                    if w == start:
                        end = v
                        break
                    if w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if end is not None:
                    break
            frontier = nxt
        path, v = [], end
        while v is not None:
            path.append(v)
            v = prev[v]
        circles.append(path[::-1] + [start])
    return circles


def test_the_import_graph_is_read():
    graph = _graph()
    assert len(graph) > 50
    assert any(t.endswith("model.mechanism") for t in graph[next(m for m in graph
                                                                  if m.endswith("two_step"))])


def test_no_import_circles():
    circles = _cycles(_graph())
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


def test_the_circle_finder_finds_one():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c", "a"]]


def test_imports_go_down_the_layers():
    wrong = []
    for m, targets in _graph().items():
        lm = _layer(m)
        for t in sorted(targets):
            lt = _layer(t)
            if (m, t) in KNOWN_LAYER:
                continue
            if lt in FORBIDDEN.get(lm, ()) or (lt in TOP and lm != lt):
                wrong.append(f"{m} ({lm}) imports {t} ({lt})")
    assert not wrong, "imports against the layers:\n" + "\n".join(wrong)
