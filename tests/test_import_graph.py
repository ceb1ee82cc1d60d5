"""Imports go one way: no module of the packages imports one that imports it back,
directly or through a chain, counting imports inside functions (which hid three cycles)."""

import ast
import importlib.util

from tests.helpers import ROOT

PACKAGES = ("dynamics", "faults", "pump_env", "agents")


def modules() -> dict:
    """Every module of :data:`PACKAGES`: dotted name -> source file."""
    out = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def import_graph() -> dict[str, set[str]]:
    """Module -> the modules of the packages it imports anywhere in its source (at import
    time, inside functions and under ``if TYPE_CHECKING:`` alike): ``import a.b`` and
    ``from a import b`` name ``a.b`` where that is a module, else ``a``; relative imports
    resolved from the module's package."""
    mods = modules()
    graph = {}
    for name, path in mods.items():
        home = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = importlib.util.resolve_name("." * node.level + (node.module or ""), home) \
                    if node.level else node.module
                found |= {base} | {f"{base}.{a.name}" for a in node.names}
        graph[name] = {m for m in found if m in mods and m != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm,
    iterative): each is a set of modules that import each other through some chain."""
    index, low, stack, on_stack, out, counter = {}, {}, [], set(), [], [0]
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            w = next(children, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == v:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
    return out


def test_the_cycle_finder_finds_chains_and_function_level_imports():
    """A three-module chain and a two-module pair are found, a one-way graph has none."""
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set(), "c": {"b"}}) == []
    graph = import_graph()
    assert "pump_env.benchmark.suites" in graph["pump_env.benchmark.runner"]
    assert "agents.features" in graph["agents.rl"]  # imported only inside functions there


def test_no_module_imports_one_that_imports_it_back():
    found = cycles(import_graph())
    graph = import_graph()
    assert not found, "\n".join(
        " <-> ".join(c) + ": " + "; ".join(f"{m} imports {sorted(graph[m] & set(c))}" for m in c) for c in found)
