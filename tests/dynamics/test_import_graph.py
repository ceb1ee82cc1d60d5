"""No module of dynamics imports one that imports it back, directly or through a chain,
counting imports inside functions."""

import ast

from tests.helpers import ROOT


def _imports() -> dict[str, set[str]]:
    """Each module of dynamics -> the modules of dynamics it imports anywhere in its source."""
    paths = {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"): p
             for p in (ROOT / "dynamics").rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        found = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(parent + ([base] if base else []))
                found |= {f"{base}.{a.name}" if f"{base}.{a.name}" in paths else base for a in node.names}
            elif isinstance(node, ast.Import):
                found |= {a.name for a in node.names}
        graph[name] = {m for m in found if m in paths and m != name}
    return graph


def test_no_module_of_dynamics_imports_one_that_imports_it_back():
    graph = _imports()
    assert graph["dynamics.simulator"] >= {"dynamics.fidelity", "dynamics.equilibrium"}  # the graph is read

    def reachable(start):
        seen, todo = set(), [start]
        while todo:
            for m in graph[todo.pop()] - seen:
                seen.add(m)
                todo.append(m)
        return seen

    assert [m for m in sorted(graph) if m in reachable(m)] == []
