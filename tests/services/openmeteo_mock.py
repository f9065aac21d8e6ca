"""A stand-in for the Open-Meteo forecast API: the recorded answer, cut to what was asked.

Like the real service it answers only the hourly variables the request names, and a
400 ``{"error": true, "reason": ...}`` for a date outside the recording.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx

FIXTURE = (
    Path(__file__).resolve().parent.parent
    / "fixtures"
    / "wind"
    / "openmeteo_bristol_2026-06-13.json"
)
RECORDED_DAY = "2026-06-13"
# The site the recording was made for, and a parcel around it whose owner said yes.
SITE = {"lat": 51.45, "lon": -2.58, "elevation_m": 229.0}
GRANTED = [[-2.66, 51.40], [-2.46, 51.40], [-2.46, 51.52], [-2.66, 51.52], [-2.66, 51.40]]


def site_plan() -> dict[str, Any]:
    """The built-in example flown from the recorded site, inside a granted parcel."""
    from app.examples import example_plan

    data = example_plan()
    data["site"].update(SITE)
    data["features"] = {
        "type": "FeatureCollection",
        "features": [
            {
                "type": "Feature",
                "properties": {"kind": "parcel", "permission": "granted", "name": "Home farm"},
                "geometry": {"type": "Polygon", "coordinates": [GRANTED]},
            }
        ],
    }
    return data


def recorded() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(FIXTURE.read_text())
    return data


def handler(requests: list[httpx.Request] | None = None) -> Any:
    def answer(request: httpx.Request) -> httpx.Response:
        if requests is not None:
            requests.append(request)
        params = request.url.params
        if params.get("start_date") != RECORDED_DAY:
            reason = "Parameter 'start_date' is out of allowed range from 2026-06-01 to 2026-06-29"
            return httpx.Response(400, json={"error": True, "reason": reason})
        wanted = params.get("hourly", "").split(",")
        data = recorded()
        data["hourly"] = {k: v for k, v in data["hourly"].items() if k == "time" or k in wanted}
        data["hourly_units"] = {
            k: v for k, v in data["hourly_units"].items() if k == "time" or k in wanted
        }
        return httpx.Response(200, json=data)

    return answer


def transport(requests: list[httpx.Request] | None = None) -> httpx.MockTransport:
    return httpx.MockTransport(handler(requests))
