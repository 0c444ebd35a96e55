"""No module of coathanger imports one that imports it back.

The graph is read from the source with ``ast``: every import statement,
at the top or inside a function (a lazy import is still a dependency),
relative or absolute. Edges go to the package's own modules only; an import
of a package is an edge to its ``__init__``, ``from pkg import name`` an
edge to ``pkg.name`` when that is a module, else to ``pkg``. Importing
``pkg.mod`` also runs ``pkg/__init__``; that is not an edge (an ``__init__``
importing its own modules is no circle). A cycle is named module by module.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "python"
PACKAGE = "coathanger"


def module_files(root=ROOT, package=PACKAGE) -> dict:
    """{dotted module name: path} of every .py file of the package."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imported_names(name, path, modules) -> set:
    """The package's modules that module ``name`` (at ``path``) imports."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()

    def add(target):
        # the deepest existing module along the dotted name
        while target and target not in modules:
            target = target.rpartition(".")[0]
        if target:
            out.add(target)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == PACKAGE:
                    add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                if node.level - 1 >= len(base):
                    raise ValueError(f"{path}:{node.lineno}: relative import beyond the package")
                base = base[:len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] != PACKAGE:
                continue
            for alias in node.names:
                full = f"{source}.{alias.name}"
                add(full if full in modules else source)
    out.discard(name)
    return out


def import_graph(root=ROOT, package=PACKAGE) -> dict:
    """{module: set of the package's modules it imports}."""
    modules = module_files(root, package)
    return {name: imported_names(name, path, modules) for name, path in modules.items()}


def cycles(graph) -> list:
    """One cycle, [m0, m1, ..., m0], through each strongly connected component."""
    return [_cycle_in(graph, comp) for comp in components(graph)]


def components(graph) -> list:
    """The strongly connected components with more than one module (Tarjan's
    algorithm), each a sorted list."""
    index, low, stack, on_stack, comps = {}, {}, [], set(), []

    def visit(v):
        # iterative: the graph has hundreds of modules
        work = [(v, iter(sorted(graph[v])))]
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        while work:
            node, children = work[-1]
            for w in children:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on_stack:
                    low[node] = min(low[node], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == node:
                            break
                    if len(comp) > 1:
                        comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return comps


def _cycle_in(graph, comp) -> list:
    """A shortest cycle through the first module of a strongly connected component."""
    members, start = set(comp), comp[0]
    prev, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while prev[path[-1]] is not None:
                        path.append(prev[path[-1]])
                    return path[::-1] + [start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"not a cycle: {comp}")


def test_graph_sees_all_kinds_of_import(tmp_path):
    """The parser finds top-level, function-level, relative and absolute
    imports, and a cycle made only of a lazy import."""
    pkg = tmp_path / PACKAGE
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text("import coathanger.sub.b\n\ndef f():\n    from .sub import c\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("from coathanger import sub\n")
    (pkg / "sub" / "c.py").write_text("def g():\n    from ..a import f\n")
    graph = import_graph(tmp_path)
    assert graph == {"coathanger": {"coathanger.a"},
                     "coathanger.a": {"coathanger.sub.b", "coathanger.sub.c"},
                     "coathanger.sub": set(),
                     "coathanger.sub.b": {"coathanger.sub"},
                     "coathanger.sub.c": {"coathanger.a"}}
    assert cycles(graph) == [["coathanger.a", "coathanger.sub.c", "coathanger.a"]]


def test_no_import_cycles():
    graph = import_graph()
    assert len(graph) > 50 and "coathanger.runner" in graph
    found = components(graph)
    assert not found, "import cycles in python/coathanger:\n" + "\n".join(
        " -> ".join(_cycle_in(graph, comp)) + (f"  (circle of {len(comp)}: {', '.join(comp)})"
                                                if len(comp) > 2 else "")
        for comp in found)


def _reachable(graph, start) -> set:
    seen, stack = set(), [start]
    while stack:
        for w in graph[stack.pop()]:
            if w not in seen:
                seen.add(w)
                stack.append(w)
    return seen


def test_two_parameter_handlers_do_not_reach_the_runner():
    """The modules of the ISW = 2 handlers (those the registry imports) depend
    on neither the runner nor the registry, directly or through others."""
    graph = import_graph()
    registry = "coathanger.codim2.registry"
    assert registry in _reachable(graph, "coathanger.runner")
    handlers = graph[registry] - {"coathanger.errors", "coathanger.codim2"}
    assert {"coathanger.folds", "coathanger.branch_points", "coathanger.hopf_bvp",
            "coathanger.equilibria"} <= handlers
    for module in sorted(handlers):
        reached = _reachable(graph, module)
        assert "coathanger.runner" not in reached and registry not in reached, module


if __name__ == "__main__":
    for c in cycles(import_graph()):
        print(" -> ".join(c))
    pytest.main([__file__, "-q"])
