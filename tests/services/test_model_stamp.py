"""The model stamp each stored assessment keeps (issue 17 point 6): the model version and the
versions of the libraries whose numbers are in an answer, so that a re-run that differs says
which changed. The METAR parser (the `metar` package) reads the sky an answer's decision
rules judge, so its version is one of them."""

from __future__ import annotations

from importlib import metadata

from app import MODEL_VERSION
from app.services.plans import RUNTIME_PACKAGES, model_stamp, stamp_changes


def test_the_stamp_names_the_model_and_every_runtime_package_with_its_version() -> None:
    tokens = model_stamp().split()
    assert tokens[0] == MODEL_VERSION
    found = dict(t.split("/", 1) for t in tokens[1:])
    for name in ("numpy", "scipy", "shapely", "pyproj", "metar"):
        assert found.get(name) == metadata.version(name), (name, tokens)
    assert list(found) == list(RUNTIME_PACKAGES)


def test_a_changed_metar_parser_is_named_by_the_rerun() -> None:
    now = model_stamp()
    version = metadata.version("metar")
    older = now.replace(f"metar/{version}", "metar/1.0.0")
    assert older != now
    assert stamp_changes(older, now) == [f"metar 1.0.0 -> {version}"]
    # A stamp from before metar was recorded says so.
    before = " ".join(t for t in now.split() if not t.startswith("metar/"))
    assert stamp_changes(before, now) == [f"metar (not recorded) -> {version}"]
