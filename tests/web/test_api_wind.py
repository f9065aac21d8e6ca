"""POST /api/v1/wind/parse, /wind/parse/upload and /wind/forecast through the real app."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from app.config import get_settings
from app.main import create_app
from tests.services import openmeteo_mock

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"


def _text(name: str) -> str:
    return (FIXTURES / name).read_text()


def _errors(response: Any) -> list[dict[str, str]]:
    assert response.status_code == 422, response.text
    errors: list[dict[str, str]] = response.json()["errors"]
    return errors


@pytest.mark.parametrize(
    ("body", "unit", "count", "station"),
    [
        ({"format": "f214", "text": _text("f214_bristol.txt")}, "kt", 6, None),
        (
            {
                "format": "fb",
                "text": _text("fb_kwno_121200.txt"),
                "station": "DEN",
                "date": "2026-06-12",
            },
            "kt",
            7,
            "DEN",
        ),
        (
            {"format": "wyoming", "text": _text("wyoming_larkhill_2026061312.html")},
            "kt",
            10,
            "03743 Larkhill",
        ),
        (
            {"format": "wyoming_csv", "text": _text("wyoming_larkhill_2026061312.csv")},
            "ms",
            10,
            "lat 51.2000, lon -1.8000",
        ),
        ({"format": "csv", "text": _text("profile_m_ms.csv")}, "ms", 4, None),
    ],
)
def test_parse_each_format(
    client: TestClient, body: dict[str, str], unit: str, count: int, station: str | None
) -> None:
    response = client.post("/api/v1/wind/parse", json=body)
    assert response.status_code == 200, response.text
    wind = response.json()
    assert wind["speed_unit"] == unit and len(wind["levels"]) == count
    assert wind["station"] == station
    assert wind["source"]
    assert set(wind) >= {"valid_from", "valid_to", "notes", "altitude_unit", "direction"}


def test_parsed_block_is_a_plan_wind(client: TestClient, plan: dict[str, Any]) -> None:
    wind = client.post(
        "/api/v1/wind/parse", json={"format": "f214", "text": _text("f214_bristol.txt")}
    ).json()
    assert wind["valid_from"] == "2026-06-13T09:00:00Z"
    plan["wind"] = wind
    from app.schemas.plan import Plan

    assert Plan.model_validate(plan).wind is not None


def test_fb_validity_and_7799_note(client: TestClient) -> None:
    body = {
        "format": "fb",
        "text": _text("fb_kwno_121200.txt"),
        "station": "DEN",
        "date": "2026-06-12",
    }
    wind = client.post("/api/v1/wind/parse", json=body).json()
    assert (wind["valid_from"], wind["valid_to"]) == (
        "2026-06-12T14:00:00Z",
        "2026-06-12T21:00:00Z",
    )
    assert any("199 kt or more" in n for n in wind["notes"])


@pytest.mark.parametrize(
    ("body", "field", "expected"),
    [
        # a file in none of the formats
        (
            {"format": "fb", "text": "hello\nthis is a shopping list\n"},
            "text",
            "expected an 'FT  3000    6000 ...' header",
        ),
        (
            {"format": "f214", "text": "<html><body>not a chart</body></html>"},
            "text",
            "no F214 level found",
        ),
        (
            {"format": "wyoming", "text": "PRES,HGHT\n1,2\n"},
            "text",
            "expected a Wyoming TEXT:LIST sounding",
        ),
        ({"format": "csv", "text": _text("f214_bristol.txt")}, "text", "is not a known column"),
        # a sounding without winds
        (
            {"format": "wyoming", "text": _text("wyoming_nowind.html")},
            "text",
            "the sounding has no winds",
        ),
        # a level repeated
        (
            {"format": "wyoming", "text": _text("wyoming_repeated_clash.html")},
            "text",
            "line 15: height 769 m is repeated with a different wind",
        ),
        (
            {"format": "f214", "text": "10 | 270 | 45\n10 | 250 | 25\n"},
            "text",
            "line 2: altitude 10000 ft is given twice",
        ),
        # a bulletin without the chosen station
        (
            {"format": "fb", "text": _text("fb_kwno_121200.txt"), "station": "SFO"},
            "station",
            "SFO not found in the bulletin",
        ),
        ({"format": "f214", "text": "  \n"}, "text", "empty"),
        ({"format": "grib", "text": "x"}, "format", ""),
        ({"format": "f214"}, "text", "required"),
    ],
)
def test_bad_input_is_a_422_saying_what_was_expected(
    client: TestClient, body: dict[str, str], field: str, expected: str
) -> None:
    errors = _errors(client.post("/api/v1/wind/parse", json=body))
    assert errors[0]["field"] == field
    assert expected in errors[0]["message"]


def test_wrong_format_names_the_format_read(client: TestClient) -> None:
    body = {"format": "wyoming_csv", "text": _text("wyoming_larkhill_2026061312.html")}
    [error] = _errors(client.post("/api/v1/wind/parse", json=body))
    assert error["message"].endswith(
        "(read as University of Wyoming sounding, TEXT:CSV; the text looks like University of "
        "Wyoming sounding, TEXT:LIST page: choose format 'wyoming')"
    )


def test_upload_a_file(client: TestClient) -> None:
    response = client.post(
        "/api/v1/wind/parse/upload",
        data={"format": "fb", "station": "OKC", "date": "2026-06-12"},
        files={"file": ("fb.txt", (FIXTURES / "fb_kwno_121200.txt").read_bytes(), "text/plain")},
    )
    assert response.status_code == 200, response.text
    assert response.json()["station"] == "OKC"


def test_upload_too_big_or_binary(tmp_path: Path) -> None:
    settings = get_settings(db_path=tmp_path / "rso.sqlite3", max_upload_bytes=1_000)
    with TestClient(create_app(settings)) as client:
        big = b"24 | 270 | 45 | -37\n" * 100
        response = client.post(
            "/api/v1/wind/parse/upload",
            data={"format": "f214"},
            files={"file": ("f214.txt", big, "text/plain")},
        )
        # the body guard (app/web/middleware.py) stops it before the route reads it
        assert response.status_code == 413
        assert "limit of 1000 bytes" in response.json()["errors"][0]["message"]
        response = client.post(
            "/api/v1/wind/parse/upload",
            data={"format": "f214"},
            files={"file": ("x.bin", b"\x00\x01\x02", "application/octet-stream")},
        )
        assert _errors(response)[0]["message"].startswith("not a text file")


def test_forecast_hours(client: TestClient) -> None:
    client.app.state.forecast_transport = openmeteo_mock.transport()  # type: ignore[attr-defined]
    response = client.post(
        "/api/v1/wind/forecast",
        json={"lat": 51.45, "lon": -2.58, "date": "2026-06-13", "top_m_amsl": 9000},
    )
    assert response.status_code == 200, response.text
    hours = response.json()["hours"]
    assert len(hours) == 24
    assert hours[0]["time"] == "2026-06-13T00:00:00Z"
    assert hours[0]["wind"]["valid_from"] == "2026-06-12T23:30:00Z"
    assert hours[0]["wind"]["speed_unit"] == "ms"


def test_forecast_offline_is_a_503_with_the_way_out(client: TestClient) -> None:
    def offline(request: httpx.Request) -> httpx.Response:
        raise httpx.ConnectError("[Errno 101] Network is unreachable")

    client.app.state.forecast_transport = httpx.MockTransport(offline)  # type: ignore[attr-defined]
    response = client.post(
        "/api/v1/wind/forecast", json={"lat": 51.45, "lon": -2.58, "date": "2026-06-13"}
    )
    assert response.status_code == 503
    [error] = response.json()["errors"]
    assert error["field"] == "service" and "manual paths" in error["message"]
    # ... and the manual path still works on the same app
    manual = client.post(
        "/api/v1/wind/parse", json={"format": "f214", "text": _text("f214_bristol.txt")}
    )
    assert manual.status_code == 200


def test_forecast_bad_request(client: TestClient) -> None:
    client.app.state.forecast_transport = openmeteo_mock.transport()  # type: ignore[attr-defined]
    errors = _errors(
        client.post("/api/v1/wind/forecast", json={"lat": 95, "lon": 0, "date": "2026-06-13"})
    )
    assert errors[0]["field"] == "lat"
    errors = _errors(
        client.post("/api/v1/wind/forecast", json={"lat": 51, "lon": 0, "date": "2031-01-01"})
    )
    assert errors[0]["field"] == "date" and "out of allowed range" in errors[0]["message"]
