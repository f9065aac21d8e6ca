"""Hourly wind profiles for one day from the Open-Meteo forecast API (httpx).

One GET to ``settings.forecast_url`` (https://api.open-meteo.com/v1/forecast) asks for the
10 m wind and, on each pressure level from 1000 hPa up to the first level above the
flight's top, ``wind_speed_<p>hPa``, ``wind_direction_<p>hPa`` and
``geopotential_height_<p>hPa``, with ``wind_speed_unit=ms``, ``timezone=UTC`` and
``start_date = end_date =`` the day. The answer's ``hourly`` block holds one array per
variable aligned with ``hourly.time``; a null (a level the model lacks that hour) is
skipped. Each hour becomes one Wind (m AMSL, m/s, direction from) valid for the hour
+/- 30 min; the surface level is 10 m above the grid point's ``elevation``; levels at or
below it (a 1000 hPa surface under high ground) are dropped. The geopotential height is
used as the altitude AMSL (they differ by well under 1% below 30 km).

The field laptop is often offline: a connection error, a timeout or a 5xx raises
:class:`ServiceUnavailable` saying so and that the manual paths still work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import UTC, date, datetime, timedelta
from typing import Any
from urllib.parse import urlsplit

import httpx

from app.errors import PlanError, ServiceUnavailable
from app.formats.wind_common import RawLevel, build_wind
from app.schemas.plan import Wind

PRESSURE_LEVELS_HPA: tuple[int, ...] = (
    1000, 975, 950, 925, 900, 850, 800, 700, 600, 500, 400, 300, 250, 200, 150, 100, 70, 50, 30
)  # fmt: skip
SURFACE_WIND_HEIGHT_M = 10.0
MANUAL_PATHS = "the manual paths (F214 text, winds aloft, sounding or CSV upload) still work"


@dataclass(frozen=True)
class ForecastHour:
    time: datetime
    wind: Wind


def isa_height_m(pressure_hpa: float) -> float:
    """ISA pressure altitude (m) of a pressure level: 44330.8 * (1 - (p/1013.25)^0.190263)."""
    return 44_330.8 * (1.0 - (pressure_hpa / 1013.25) ** 0.190263)


def levels_for(top_m_amsl: float | None) -> list[int]:
    """1000 hPa up to the first level whose ISA height reaches ``top_m_amsl`` (all if None)."""
    if top_m_amsl is None:
        return list(PRESSURE_LEVELS_HPA)
    chosen: list[int] = []
    for level in PRESSURE_LEVELS_HPA:
        chosen.append(level)
        if isa_height_m(level) >= top_m_amsl:
            break
    return chosen


def hourly_variables(levels: list[int]) -> list[str]:
    names = ["wind_speed_10m", "wind_direction_10m"]
    for p in levels:
        names += [f"wind_speed_{p}hPa", f"wind_direction_{p}hPa", f"geopotential_height_{p}hPa"]
    return names


def query(
    lat: float, lon: float, day: date, levels: list[int], elevation_m: float | None = None
) -> dict[str, str]:
    params = {
        "latitude": f"{lat:.5f}",
        "longitude": f"{lon:.5f}",
        "hourly": ",".join(hourly_variables(levels)),
        "wind_speed_unit": "ms",
        "timezone": "UTC",
        "start_date": day.isoformat(),
        "end_date": day.isoformat(),
    }
    if elevation_m is not None:
        params["elevation"] = f"{elevation_m:.1f}"
    return params


def fetch_day(
    lat: float,
    lon: float,
    day: date,
    *,
    base_url: str,
    timeout_s: float = 10.0,
    top_m_amsl: float | None = None,
    elevation_m: float | None = None,
    transport: httpx.BaseTransport | None = None,
) -> list[ForecastHour]:
    """Every forecast hour of ``day`` (UTC) at (lat, lon) as a Wind, oldest first."""
    if not -90 <= lat <= 90:
        raise PlanError.single("lat", f"{lat:g} is not a latitude (-90 to 90)")
    if not -180 <= lon <= 180:
        raise PlanError.single("lon", f"{lon:g} is not a longitude (-180 to 180)")
    levels = levels_for(top_m_amsl)
    params = query(lat, lon, day, levels, elevation_m)
    host = urlsplit(base_url).netloc or base_url
    try:
        with httpx.Client(transport=transport, timeout=timeout_s) as client:
            response = client.get(base_url, params=params)
    except httpx.TimeoutException as exc:
        raise ServiceUnavailable(
            f"the forecast service {host} did not answer within {timeout_s:g} s; {MANUAL_PATHS}"
        ) from exc
    except httpx.TransportError as exc:
        raise ServiceUnavailable(
            f"the forecast service {host} cannot be reached ({type(exc).__name__}: the "
            f"laptop may be offline); {MANUAL_PATHS}"
        ) from exc
    if response.status_code >= 500:
        raise ServiceUnavailable(
            f"the forecast service {host} failed (HTTP {response.status_code}); {MANUAL_PATHS}"
        )
    data = _json(response, host)
    if response.status_code >= 400:
        reason = str(data.get("reason", f"HTTP {response.status_code}"))
        raise PlanError.single(_field_of(reason), f"the forecast service refused: {reason}")
    return parse_response(data, day, lat=lat, lon=lon, levels=levels)


def parse_response(
    data: dict[str, Any], day: date, *, lat: float, lon: float, levels: list[int]
) -> list[ForecastHour]:
    """Open-Meteo's JSON answer into one Wind per hour of ``day``."""
    try:
        hourly = data["hourly"]
        if not isinstance(hourly, dict):
            raise TypeError("hourly is not an object")
        times = [_hour(t) for t in hourly["time"]]
        elevation = float(data["elevation"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ServiceUnavailable(
            f"the forecast answer lacks hourly.time or elevation ({exc!r}); {MANUAL_PATHS}"
        ) from exc
    _check_units(data.get("hourly_units", {}))
    surface_m = elevation + SURFACE_WIND_HEIGHT_M
    grid = f"grid point {data.get('latitude', lat)}, {data.get('longitude', lon)}"
    hours: list[ForecastHour] = []
    for i, when in enumerate(times):
        if when.date() != day:
            continue
        rows = _levels_at(hourly, i, levels, surface_m)
        if not rows:
            continue
        wind = build_wind(
            rows,
            altitude_unit="m",
            speed_unit="ms",
            source=(
                f"Open-Meteo forecast for {lat:.4f}, {lon:.4f} ({grid}, elevation "
                f"{elevation:g} m), {when:%Y-%m-%d %H:%MZ}, {len(rows)} levels"
            ),
            valid_from=when - timedelta(minutes=30),
            valid_to=when + timedelta(minutes=30),
            notes=[
                f"surface wind at {SURFACE_WIND_HEIGHT_M:g} m above the model's elevation "
                f"{elevation:g} m; pressure levels at their geopotential height"
            ],
        )
        hours.append(ForecastHour(when, wind))
    if not hours:
        raise PlanError.single(
            "date",
            f"the forecast has no wind for {day.isoformat()} (every value null or the day "
            "not in the answer): the date may be outside the forecast's range",
        )
    return hours


def _levels_at(
    hourly: dict[str, Any], i: int, levels: list[int], surface_m: float
) -> list[RawLevel]:
    def value(name: str) -> float | None:
        series = hourly.get(name)
        if not isinstance(series, list) or i >= len(series) or series[i] is None:
            return None
        raw = series[i]
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise ServiceUnavailable(
                f"the forecast answer has {raw!r} for {name} at hour {i}, not a number; "
                f"{MANUAL_PATHS}"
            )
        number = float(raw)
        return number if math.isfinite(number) else None  # NaN (json allows it) as a null

    rows: list[RawLevel] = []
    speed, direction = value("wind_speed_10m"), value("wind_direction_10m")
    if speed is not None and direction is not None:
        rows.append(RawLevel(round(surface_m, 1), direction % 360, speed, i + 1))
    seen = {r.altitude for r in rows}
    for p in levels:
        height = value(f"geopotential_height_{p}hPa")
        speed, direction = value(f"wind_speed_{p}hPa"), value(f"wind_direction_{p}hPa")
        if height is None or speed is None or direction is None or height <= surface_m:
            continue
        altitude = round(height, 1)
        if altitude in seen:
            continue
        seen.add(altitude)
        rows.append(RawLevel(altitude, direction % 360, speed, i + 1))
    return rows


def _hour(text: str) -> datetime:
    parsed = datetime.fromisoformat(text)
    return parsed.replace(tzinfo=UTC) if parsed.tzinfo is None else parsed.astimezone(UTC)


def _check_units(units: object) -> None:
    if not isinstance(units, dict):
        raise ServiceUnavailable(
            f"the forecast answer's hourly_units is not an object; {MANUAL_PATHS}"
        )
    for name, unit in units.items():
        if name.startswith("wind_speed") and unit not in ("m/s", "ms"):
            raise ServiceUnavailable(
                f"the forecast answered {name} in {unit!r}, not m/s as asked; {MANUAL_PATHS}"
            )


def _json(response: httpx.Response, host: str) -> dict[str, Any]:
    try:
        data = response.json()
    except ValueError as exc:
        raise ServiceUnavailable(
            f"the forecast service {host} answered HTTP {response.status_code} without JSON; "
            f"{MANUAL_PATHS}"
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
