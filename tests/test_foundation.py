"""The app's skeleton: health, settings factory, one error shape."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

from app.config import get_settings


def test_healthz(client: TestClient) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json()["status"] == "ok"


def test_settings_read_environment(monkeypatch: Any) -> None:
    monkeypatch.setenv("RSO_MAX_SAMPLES", "123")
    monkeypatch.setenv("RSO_PORT", "9001")
    s = get_settings()
    assert s.max_samples == 123
    assert s.port == 9001


def test_no_docs_page_that_needs_a_cdn(client: TestClient) -> None:
    # Swagger UI / ReDoc fetch their scripts from a CDN; the field laptop is offline.
    assert client.get("/docs").status_code == 404
    assert client.get("/redoc").status_code == 404
    assert client.get("/openapi.json").json()["info"]["title"] == "RSO Planner"
