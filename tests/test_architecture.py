"""The lint contract of STYLE.md: app/physics is pure numpy and knows nothing of the web."""

from __future__ import annotations

import ast
from pathlib import Path

PHYSICS = Path(__file__).resolve().parent.parent / "app" / "physics"
FORBIDDEN = {
    "fastapi",
    "pydantic",
    "sqlite3",
    "plotly",
    "jinja2",
    "httpx",
    "starlette",
    "app.web",
    "app.schemas",
    "app.services",
    "app.store",
}


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_physics_imports_nothing_of_the_web() -> None:
    files = sorted(PHYSICS.glob("**/*.py"))
    assert files, "app/physics has no modules"
    offenders = {
        f"{path.name}: {name}"
        for path in files
        for name in _imports(path)
        if any(name == bad or name.startswith(bad + ".") for bad in FORBIDDEN)
    }
    assert not offenders, offenders
