"""One GET to an Open-Meteo service (the forecast, the ensembles, the sky, the season's
historical forecast), with the field laptop's failures said in words: offline, a timeout,
a 5xx or an answer that is not JSON is :class:`ServiceUnavailable` naming what still
works without the service; a 4xx is a 422 on the field its reason names. Split out of
app/services/forecast.py (issue 17: modules under 500 lines)."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import date
from typing import Any
from urllib.parse import urlsplit

import httpx

from app.errors import PlanError, ServiceUnavailable

MANUAL_PATHS = "the manual paths (F214 text, winds aloft, sounding or CSV upload) still work"


def day_query(lat: float, lon: float, day: date, hourly: Sequence[str]) -> dict[str, str]:
    """The query of one UTC day's ``hourly`` variables at (lat, lon), speeds in m/s (the
    wind forecast, its ensembles and the sky ask the same way)."""
    return {
        "latitude": f"{lat:.5f}",
        "longitude": f"{lon:.5f}",
        "hourly": ",".join(hourly),
        "wind_speed_unit": "ms",
        "timezone": "UTC",
        "start_date": day.isoformat(),
        "end_date": day.isoformat(),
    }


def get_json(
    base_url: str,
    params: dict[str, str],
    timeout_s: float,
    transport: httpx.BaseTransport | None,
    what: str = "forecast",
    manual: str = MANUAL_PATHS,
    field: str | None = None,
) -> dict[str, Any]:
    """One GET to an Open-Meteo service; offline, timeout, 5xx and non-JSON are
    ServiceUnavailable saying ``manual`` (what still works without it), a 4xx a 422 on the
    field its reason names (or ``field``). The wind forecast, the ensembles, the sky and the
    season's historical-forecast importer use it."""
    host = urlsplit(base_url).netloc or base_url
    try:
        with httpx.Client(transport=transport, timeout=timeout_s) as client:
            response = client.get(base_url, params=params)
    except httpx.TimeoutException as exc:
        raise ServiceUnavailable(
            f"the {what} service {host} did not answer within {timeout_s:g} s; {manual}"
        ) from exc
    except httpx.TransportError as exc:
        raise ServiceUnavailable(
            f"the {what} service {host} cannot be reached ({type(exc).__name__}: the "
            f"laptop may be offline); {manual}"
        ) from exc
    if response.status_code >= 500:
        raise ServiceUnavailable(
            f"the {what} service {host} failed (HTTP {response.status_code}); {manual}"
        )
    data = _json(response, host, manual)
    if response.status_code >= 400:
        reason = str(data.get("reason", f"HTTP {response.status_code}"))
        raise PlanError.single(field or _field_of(reason), f"the {what} service refused: {reason}")
    return data


def _json(response: httpx.Response, host: str, manual: str = MANUAL_PATHS) -> dict[str, Any]:
    try:
        data = response.json()
    except ValueError as exc:
        raise ServiceUnavailable(
            f"the forecast service {host} answered HTTP {response.status_code} without JSON; "
            f"{manual}"
        ) from exc
    if not isinstance(data, dict):
        raise ServiceUnavailable(f"the forecast service {host} answered in an unknown form")
    return data


def _field_of(reason: str) -> str:
    lowered = reason.lower()
    if "date" in lowered:
        return "date"
    if "latitude" in lowered:
        return "lat"
    if "longitude" in lowered:
        return "lon"
    return "forecast"
