"""No import cycle among the modules of the lower layers (physics, schemas, formats,
services): a module that needs another's code imports it at the top, and what two modules
both need lives below both (issue 17; services/flight once imported services/drift and
services/ballistic inside functions to dodge the cycles it made: the error model moved to
services/convert and the motor to services/motor).

The graph counts every import statement, inside functions too, as tests/test_architecture.py
does."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
APP = ROOT / "app"
CHECKED = ("app.physics", "app.schemas", "app.formats", "app.services")


def _name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _graph() -> dict[str, set[str]]:
    modules = {_name(p): p for p in sorted(APP.glob("**/*.py"))}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        if not name.startswith(CHECKED):
            continue
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            else:
                continue
            found.update(t for t in targets if t in modules and t != name)
        graph[name] = {t for t in found if t.startswith(CHECKED)}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[frozenset[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_checker_finds_a_cycle_through_a_function_level_import() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [frozenset({"a", "b", "c"})]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycle_in_physics_schemas_formats_and_services() -> None:
    graph = _graph()
    assert "app.services.flight" in graph and "app.physics.flight" in graph
    found = cycles(graph)
    assert not [sorted(c) for c in found], [sorted(c) for c in found]


def test_the_data_pack_content_drawing_and_files_import_one_way() -> None:
    """The last known cycle (issue 17): the pack's content (datapack) < its drawing
    (datapack_pdf) < the files of a stored assessment and the signing (datapack_files)."""
    graph = _graph()
    assert "app.services.datapack_pdf" not in graph["app.services.datapack"]
    assert "app.services.datapack_files" not in graph["app.services.datapack_pdf"]
    assert {"app.services.datapack", "app.services.datapack_pdf"} <= graph[
        "app.services.datapack_files"
    ]


def test_the_whole_flight_imports_neither_the_drift_nor_the_ballistic_service() -> None:
    imported = _graph()["app.services.flight"]
    above = ("app.services.drift", "app.services.ballistic")
    assert not {m for m in imported if m.startswith(above)}
