"""Schemathesis over the whole OpenAPI of the app, through a real uvicorn on 127.0.0.1.

Each operation gets a bounded number of generated requests, valid ones (by the schema) and
invalid ones; the checks are: no 5xx, and every answer whose status the schema documents
conforms to the documented schema. The server caps Monte Carlo samples low so that a
generated valid plan stays quick. ``RSO_FUZZ_EXAMPLES`` raises the count for a longer run.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis import GenerationMode
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import response_schema_conformance

from app.config import Settings, get_settings
from app.main import create_app
from tests.ops.conftest import live_server

EXAMPLES = int(os.environ.get("RSO_FUZZ_EXAMPLES", "8"))


def _settings(db_path: Path) -> Settings:
    return get_settings(
        db_path=db_path,
        max_samples=300,
        workers=2,
        queue_size=8,
        request_timeout_s=60,
        # Never the real forecast service: a closed local port, so the route's designed
        # answer to an unreachable service (503, field "service") is what the fuzz meets.
        forecast_url="http://127.0.0.1:9/v1/forecast",
        forecast_timeout_s=2,
    )


def _raw_schema() -> dict[str, Any]:
    # Only to list the operations at collection time; no database is opened (no lifespan).
    with tempfile.TemporaryDirectory() as tmp:
        return create_app(_settings(Path(tmp) / "unused.sqlite3")).openapi()


RAW = _raw_schema()
METHODS = {"get", "post", "put", "patch", "delete"}


def _negatable(op: dict[str, Any]) -> bool:
    """Whether the schema lets anything of the request be invalid (a body, a typed value)."""
    if "requestBody" in op:
        return True
    return any(
        p.get("in") != "path" or p.get("schema", {}).get("type", "string") != "string"
        for p in op.get("parameters", [])
    )


CASES = sorted(
    (f"{method.upper()} {path}", mode)
    for path, methods in RAW["paths"].items()
    for method, op in methods.items()
    if method in METHODS
    for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE)
    if mode is GenerationMode.POSITIVE or _negatable(op)
)
# The one deliberate 5xx: an outside service that cannot be reached (app.errors).
OUTSIDE_SERVICE_ROUTES = {"/api/v1/wind/forecast"}


def _deliberate_unavailable(path: str, response: Any) -> bool:
    if path not in OUTSIDE_SERVICE_ROUTES or response.status_code != 503:
        return False
    return [e["field"] for e in response.json()["errors"]] == ["service"]


@pytest.mark.slow
@pytest.mark.parametrize(("label", "mode"), CASES, ids=[f"{a}-{b.value}" for a, b in CASES])
def test_no_server_error_and_answers_match_the_schema(
    label: str, mode: GenerationMode, tmp_path: Path
) -> None:
    method, path = label.split(" ", 1)
    app = create_app(_settings(tmp_path / "fuzz.sqlite3"))
    with live_server(app) as base:
        schema = schemathesis.openapi.from_url(f"{base}/openapi.json")
        strategy = schema[path][method].as_strategy(generation_mode=mode)

        @given(case=strategy)
        @settings(
            max_examples=EXAMPLES,
            deadline=None,
            derandomize=True,
            database=None,
            suppress_health_check=list(HealthCheck),
        )
        def run(case: schemathesis.Case) -> None:
            response = case.call(base_url=base, timeout=60)
            checks = [response_schema_conformance]
            if not _deliberate_unavailable(path, response):
                checks.append(not_a_server_error)
            case.validate_response(response, checks=checks)

        run()
