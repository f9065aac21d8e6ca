"""An id that names nothing is a 404 in the one error shape, for every route that takes one."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.store.conftest import DAY_WIND

MISSING = "0123456789abcdef0123456789abcdef"


@pytest.mark.parametrize(
    ("method", "path", "body"),
    [
        ("GET", f"/api/v1/plans/{MISSING}", None),
        ("GET", f"/api/v1/plans/{MISSING}/record", None),
        ("GET", f"/api/v1/plans/{MISSING}/export", None),
        ("GET", f"/api/v1/plans/{MISSING}/zones.geojson", None),
        ("GET", f"/api/v1/plans/{MISSING}/zones.kml", None),
        ("POST", f"/api/v1/plans/{MISSING}/assessments", {"wind": DAY_WIND}),
        ("GET", f"/api/v1/assessments/{MISSING}", None),
        ("GET", f"/api/v1/assessments/{MISSING}/rerun", None),
        ("GET", f"/api/v1/assessments/{MISSING}/zones.geojson", None),
        ("GET", f"/api/v1/assessments/{MISSING}/zones.kml", None),
        (
            "POST",
            f"/api/v1/assessments/{MISSING}/decisions",
            {"status": "go", "name": "A", "role": "RSO"},
        ),
        ("GET", f"/api/v1/rockets/{MISSING}", None),
        ("GET", f"/api/v1/sites/{MISSING}", None),
        ("GET", f"/plans/{MISSING}", None),
        ("GET", f"/plans/{MISSING}.json", None),
        ("GET", f"/assessments/{MISSING}/datapack", None),
        ("GET", f"/assessments/{MISSING}/datapack.json", None),
    ],
)
def test_unknown_id_is_404(
    app_client: TestClient, method: str, path: str, body: dict[str, Any] | None
) -> None:
    r = app_client.request(method, path, json=body, headers={"accept": "application/json"})
    assert r.status_code == 404, r.text
    errors = r.json()["errors"]
    assert errors and MISSING in errors[0]["message"]


@pytest.mark.parametrize("path", [f"/plans/{MISSING}", f"/assessments/{MISSING}/datapack"])
def test_unknown_id_on_a_page_is_a_404_page(app_client: TestClient, path: str) -> None:
    r = app_client.get(path)
    assert r.status_code == 404
    assert r.headers["content-type"].startswith("text/html")
    assert "Not found" in r.text and MISSING in r.text


def test_zones_of_a_plan_without_assessment_is_404(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id = app_client.post("/api/v1/plans", json=small_plan).json()["id"]
    r = app_client.get(f"/api/v1/plans/{plan_id}/zones.geojson")
    assert r.status_code == 404
    assert "no assessment" in r.json()["errors"][0]["message"]
