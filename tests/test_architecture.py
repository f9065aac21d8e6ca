"""The layer contract of the project (docs/architecture.md), checked over every module of app/.

Imports go one way, from a higher layer to a lower one (a module may also import its own
layer). The table, lowest first, and why each module sits where it does:

0. ``app`` (the package: version and MODEL_VERSION), ``app.units`` (unit constants),
   ``app.quantities`` (numbers and sentences in the chosen unit system: the pages and the
   data pack PDF, a service, both write them),
   ``app.errors`` (the error vocabulary, pydantic errors translated), ``app.jsonsafe`` (the
   one JSON reader; raises app.errors), ``app.config`` (Settings: pydantic-settings, used by
   every edge), ``app.paths`` (where templates, static files and plotly.js live). None of them
   knows any other layer.
1. ``app.physics``: numpy only (and the :data:`PHYSICS_FORBIDDEN` list below).
2. ``app.schemas``: the plan and the answers (pydantic), the API contract.
3. ``app.formats``, ``app.examples``, ``app.store``, ``app.signing``: the edges that read and
   write outside data. Parsers build the plan's ``Wind`` (a schema) and use physics
   (projection, decision kinds), so formats sit above both schemas and physics; the store
   (plain sqlite3, the package ``app.store``: db < base < migrations/chain < one module per
   table group < ``app.store`` itself, which assembles ``Store``) and the built-in example
   import nothing of app but layer 0 and sit here so services may use them;
   ``app.signing`` (the installation's Ed25519 key file beside the database, the export
   signature) is store-side I/O of the same kind.
   (the first sketch had formats below schemas; the parsers' product is the schema's Wind, and a
   parallel dataclass plus a converter would state the same contract twice.)
4. ``app.services``: plan -> physics -> answer; the one place that wires them.
5. ``app.web`` and ``app.plots`` (answers -> Plotly figure dicts, used only by pages).
   The plan form is split by job (issue 17 point 3), one way inside the layer:
   ``app.web.form_spec`` (one field) < ``app.web.form_fields_flight`` (the whole flight's
   fields) < ``app.web.form_fields`` (the field table) < ``app.web.form_values`` (typed text
   <-> values) < ``app.web.form_units`` (the form in the other unit system) <
   ``app.web.form_errors`` (errors in the form's words) < ``app.web.forms``
   (plan <-> form, what the pages import): :func:`test_the_plan_form_is_split_by_job`.
   ``app.web.flight_inputs`` (the whole flight's rows of the results page's inputs) is used
   by ``app.web.results`` only.
6. ``app.main`` (create_app: assembles the web), ``app.serve`` (uvicorn around it) and
   ``app.cli`` (the command line; it calls services like the web
   does and reaches the web only through ``app.serve``:
   :func:`test_the_cli_does_not_import_the_web`).

No module hides an import from this test with ``importlib.import_module`` or ``__import__``.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
APP = ROOT / "app"

LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "app",
        "app.units",
        "app.quantities",
        "app.errors",
        "app.jsonsafe",
        "app.config",
        "app.paths",
    ),
    ("app.physics",),
    ("app.schemas",),
    ("app.formats", "app.examples", "app.store", "app.signing"),
    ("app.services",),
    ("app.web", "app.plots"),
    ("app.main", "app.serve", "app.cli"),
)

PHYSICS_FORBIDDEN = {
    "fastapi",
    "pydantic",
    "pydantic_settings",
    "sqlite3",
    "plotly",
    "jinja2",
    "httpx",
    "starlette",
    "uvicorn",
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(APP.glob("**/*.py"))}


def _imports(path: Path) -> set[str]:
    """Every module named by an import statement anywhere in the file (inside functions
    too); ``from app import x`` names ``app.x`` when that is a module, else ``app``."""
    modules = _modules()
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            for alias in node.names:
                child = f"{node.module}.{alias.name}"
                names.add(child if child in modules else node.module)
    return names


def _layer(module: str) -> int | None:
    """The layer of an app module (the longest matching prefix in LAYERS); None outside app."""
    best: tuple[int, int] | None = None
    for rank, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > best[1]:
                    best = (rank, len(prefix))
    return None if best is None else best[0]


def test_every_module_of_app_has_a_layer() -> None:
    modules = _modules()
    assert len(modules) > 50, "app/ was not found"
    # "app" alone matches every module: require a more specific entry for all but app itself.
    unplaced = [
        name
        for name in modules
        if name != "app"
        and not any(
            name == prefix or name.startswith(prefix + ".")
            for prefixes in LAYERS
            for prefix in prefixes
            if prefix != "app"
        )
    ]
    assert not unplaced, f"add these modules to LAYERS (and say why in the docstring): {unplaced}"


def test_imports_go_only_downwards() -> None:
    offenders = []
    for name, path in _modules().items():
        own = _layer(name)
        assert own is not None
        for imported in _imports(path):
            theirs = _layer(imported)
            if theirs is not None and theirs > own:
                offenders.append(f"{name} (layer {own}) imports {imported} (layer {theirs})")
    assert not offenders, "\n".join(sorted(offenders))


def test_no_hidden_imports() -> None:
    offenders = []
    for name, path in _modules().items():
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Call):
                continue
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if called in {"import_module", "__import__"}:
                offenders.append(f"{name}:{node.lineno} calls {called}")
    assert not offenders, offenders


def test_physics_imports_nothing_of_the_web() -> None:
    files = sorted((APP / "physics").glob("**/*.py"))
    assert files, "app/physics has no modules"
    offenders = {
        f"{path.name}: {name}"
        for path in files
        for name in _imports(path)
        if name.split(".")[0] in PHYSICS_FORBIDDEN
    }
    assert not offenders, offenders


def test_the_cli_does_not_import_the_web() -> None:
    files = sorted((APP / "cli").glob("*.py"))
    assert files, "app/cli has no modules"
    imported = {name for path in files for name in _imports(path)}
    assert not {m for m in imported if m == "app.web" or m.startswith("app.web.")}
    assert "app.main" not in imported


def test_the_table_catches_an_upward_import(tmp_path: Path) -> None:
    # The checker itself: a services module importing the web must be seen.
    assert _layer("app.services.plans") == 4 and _layer("app.web.errors") == 5
    assert _layer("app.physics.drift") == 1 and _layer("app.units") == 0
    assert _layer("app.plots") == 5 and _layer("numpy") is None


# Issue 17: no module of app/ is over this many lines; a module that grows past it is split
# by job (a package whose __init__ keeps the public names, see docs/architecture.md).
MAX_MODULE_LINES = 500

# The modules over the limit that other lanes are splitting in this session (round 2,
# issue 17 point 3): each leaves the list when its split lands. A module listed here that
# is no longer over the limit fails the test too, so the list cannot go stale.
BEING_SPLIT: frozenset[str] = frozenset()


def _lines(path: Path) -> int:
    return len(path.read_text().splitlines())


def test_no_module_of_app_is_over_500_lines() -> None:
    sizes = {name: _lines(path) for name, path in _modules().items()}
    over = {name: n for name, n in sizes.items() if n > MAX_MODULE_LINES}
    new = sorted(f"{name} ({n} lines)" for name, n in over.items() if name not in BEING_SPLIT)
    assert not new, f"split these by job (at most {MAX_MODULE_LINES} lines a module): {new}"
    done = sorted(name for name in BEING_SPLIT if name not in over)
    assert not done, f"these are split (or gone): take them out of BEING_SPLIT: {done}"


def test_the_line_limit_catches_a_long_module(tmp_path: Path) -> None:
    long = tmp_path / "long.py"
    long.write_text("x = 1\n" * (MAX_MODULE_LINES + 1))
    short = tmp_path / "short.py"
    short.write_text("x = 1\n" * MAX_MODULE_LINES)
    assert _lines(long) > MAX_MODULE_LINES >= _lines(short)


FORM_MODULES = (
    "app.web.form_fields",
    "app.web.form_values",
    "app.web.form_units",
    "app.web.form_errors",
    "app.web.forms",
)


def test_the_plan_form_is_split_by_job() -> None:
    modules = _modules()
    for rank, name in enumerate(FORM_MODULES):
        path = modules[name]
        lines = len(path.read_text().splitlines())
        assert lines <= 500, f"{name} has {lines} lines (issue 17: at most 500)"
        later = set(FORM_MODULES[rank + 1 :])
        assert not _imports(path) & later, f"{name} imports a form module above it"


FLIGHT_MODULES = (
    "app.physics.air_column",
    "app.physics.ascent",
    "app.physics.ascent_forces",
    "app.physics.ascent_inputs",
    "app.physics.barrowman",
    "app.physics.fall",
    "app.physics.flight",
    "app.physics.flight_draws",
    "app.physics.flight_winds",
    "app.physics.layer_descent",
    "app.physics.sampled_wind",
    "app.physics.step_events",
    "app.physics.thrust",
    "app.physics.trajectory",
    "app.physics.trajectory_inputs",
    "app.services.drift",
    "app.services.drift_answer",
    "app.services.flight",
)


def test_the_whole_flight_modules_are_split_by_job() -> None:
    """Issue 17 for the flight's modules (ascent, flight, trajectory, drift were 636 to 1,140
    lines): each at most 500."""
    modules = _modules()
    for name in FLIGHT_MODULES:
        lines = len(modules[name].read_text().splitlines())
        assert lines <= 500, f"{name} has {lines} lines (issue 17: at most 500)"


# Issue 17 for the season/window/forecast lane: each module under 500 lines, and the parts
# split out import one way (the exports do not import the assess service, the season's
# answer does not import the season run, the Open-Meteo GET knows no forecast parser).
SPLIT_MODULES = {
    "app.services.assess": (),
    "app.services.exports": ("app.services.assess",),
    "app.services.window": (),
    "app.services.forecast": (),
    "app.services.openmeteo": ("app.services.forecast", "app.services.sky_forecast"),
    "app.services.sky_forecast": ("app.services.forecast",),
    "app.services.season": (),
    "app.services.season_summary": ("app.services.season",),
    "app.services.season_import": (),
    "app.services.archives": ("app.services.season",),
    "app.formats.archive": (),
    "app.web.season_page": (),
}


def test_the_season_and_forecast_modules_are_split_by_job() -> None:
    modules = _modules()
    for name, not_imported in SPLIT_MODULES.items():
        path = modules[name]
        lines = len(path.read_text().splitlines())
        assert lines <= 500, f"{name} has {lines} lines (issue 17: at most 500)"
        assert not _imports(path) & set(not_imported), f"{name} imports {not_imported}"


# Issue 17: a module's _private names are its own. A helper another module needs gets a
# public name in the module that owns it (or moves to a common module); an import of
# another module's _private name (``from app.x import _helper``, inside a function too, or
# ``x._helper`` on an imported app module) fails here. Dunder names (``__version__``) are
# public. The allow-list below held the imports still being mended during round 2's split;
# it is empty now (every module mended) and must stay so: a helper gets a public name.
PRIVATE_IMPORTS_BEING_MENDED: frozenset[str] = frozenset()


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _private_imports(name: str, path: Path) -> set[str]:
    """``importer -> module.name`` for each _private name of another app module that the file
    at ``path`` (module ``name``) imports or reads as an attribute of an imported module."""
    modules = _modules()
    found: set[str] = set()
    bound: dict[str, str] = {}  # local name -> the app module it is bound to
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("app"):
            for alias in node.names:
                child = f"{node.module}.{alias.name}"
                if child in modules:
                    bound[alias.asname or alias.name] = child
                elif _private(alias.name) and node.module != name:
                    found.add(f"{name} -> {child}")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("app.") and alias.asname:
                    bound[alias.asname] = alias.name
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in bound
            and _private(node.attr)
            and bound[node.value.id] != name
        ):
            found.add(f"{name} -> {bound[node.value.id]}.{node.attr}")
    return found


def test_no_module_imports_another_modules_private_names() -> None:
    found = {f for name, path in _modules().items() for f in _private_imports(name, path)}
    new = sorted(found - PRIVATE_IMPORTS_BEING_MENDED)
    assert not new, "give these helpers a public name in the module that owns them:\n" + "\n".join(
        new
    )
    mended = sorted(PRIVATE_IMPORTS_BEING_MENDED - found)
    assert not mended, f"mended (or gone): take them out of PRIVATE_IMPORTS_BEING_MENDED: {mended}"


def test_the_private_import_check_sees_both_forms(tmp_path: Path) -> None:
    source = tmp_path / "mod.py"
    source.write_text(
        "from app.cli.common import _helper, __version__, public\n"
        "from app import plots\n"
        "def f():\n"
        "    from app.web.pages import _page as page\n"
        "    return plots._layout, plots.layout, page\n"
    )
    assert _private_imports("app.other", source) == {
        "app.other -> app.cli.common._helper",
        "app.other -> app.web.pages._page",
        "app.other -> app.plots._layout",
    }
