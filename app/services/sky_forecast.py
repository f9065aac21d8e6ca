"""The sky per hour for one day from the Open-Meteo forecast API (issue 19).

One GET to ``settings.forecast_url`` asks for ``cloud_cover``, ``cloud_cover_low``,
``cloud_cover_mid`` (percent), ``visibility`` (m), ``wind_speed_10m`` and
``wind_gusts_10m`` (m/s with ``wind_speed_unit=ms``), ``timezone=UTC``, ``start_date =
end_date =`` the day. Each hour becomes the plan's ``weather`` block:

- ``cloud_cover_tenths`` = cloud_cover / 10;
- the forecast gives no cloud base, only the cover in bands (Open-Meteo: low clouds and
  fog up to about 3 km, mid 3 to 8 km, high above): with no low cloud the sky is said clear
  up to 3 km (``clear_below_m``), with no low or mid cloud up to 8 km; with low cloud the
  base is not known (the rules then leave the cloud to the RSO's judgement);
- ``visibility_m``, ``surface_wind_ms`` and ``gust_ms`` as given.

A variable missing from the answer (a model that lacks it) leaves the field None, said in
the hour's notes. Kept apart from app/services/forecast.py (the wind profile), which it
shares only the GET of app/services/openmeteo.py with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import UTC, date, datetime
from typing import Any

import httpx

from app.errors import ServiceUnavailable
from app.schemas.plan import Weather
from app.services import openmeteo

MANUAL = "type the sky or paste a METAR/TAF instead"
VARIABLES = (
    "cloud_cover",
    "cloud_cover_low",
    "cloud_cover_mid",
    "visibility",
    "wind_speed_10m",
    "wind_gusts_10m",
)
SKY_ONLY = tuple(v for v in VARIABLES if v != "wind_speed_10m")  # not also the wind's
LOW_CLOUD_TOP_M = 3_000.0
MID_CLOUD_TOP_M = 8_000.0
CLEAR_PERCENT = 0.0


@dataclass(frozen=True)
class SkyHour:
    time: datetime
    weather: Weather
    notes: tuple[str, ...]


def query(lat: float, lon: float, day: date) -> dict[str, str]:
    return openmeteo.day_query(lat, lon, day, VARIABLES)


def fetch_day(
    lat: float,
    lon: float,
    day: date,
    *,
    base_url: str,
    timeout_s: float = 10.0,
    transport: httpx.BaseTransport | None = None,
) -> list[SkyHour]:
    """Every forecast hour of ``day`` (UTC) at (lat, lon) as a weather block, oldest first."""
    data = openmeteo.get_json(base_url, query(lat, lon, day), timeout_s, transport, manual=MANUAL)
    return parse_response(data, day, lat=lat, lon=lon)


def parse_response(
    data: dict[str, Any], day: date, *, lat: float, lon: float, label: str = "Open-Meteo forecast"
) -> list[SkyHour]:
    """Open-Meteo's JSON answer into one weather block per hour of ``day`` (``label``
    starts each block's ``source``: the season's importer says historical forecast)."""
    hourly = data.get("hourly")
    if not isinstance(hourly, dict) or not isinstance(hourly.get("time"), list):
        raise ServiceUnavailable(f"the forecast answer lacks hourly.time; {MANUAL}")
    units = data.get("hourly_units") or {}
    for name, unit in units.items() if isinstance(units, dict) else []:
        if name in ("wind_speed_10m", "wind_gusts_10m") and unit not in ("m/s", "ms"):
            raise ServiceUnavailable(f"the forecast answered {name} in {unit!r}, not m/s")
        if name == "visibility" and unit != "m":
            raise ServiceUnavailable(f"the forecast answered visibility in {unit!r}, not m")
    missing = [v for v in VARIABLES if v not in hourly]
    out: list[SkyHour] = []
    for i, stamp in enumerate(hourly["time"]):
        when = _hour(stamp)
        if when.date() != day:
            continue
        values = {name: _value(hourly, name, i) for name in VARIABLES}
        notes = [f"the forecast has no {', '.join(missing)}"] if missing else []
        weather = _weather(values, when, lat, lon, notes, label)
        out.append(SkyHour(when, weather, tuple(notes)))
    return out


def _weather(
    v: dict[str, float | None],
    when: datetime,
    lat: float,
    lon: float,
    notes: list[str],
    label: str = "Open-Meteo forecast",
) -> Weather:
    cover = v["cloud_cover"]
    low, mid = v["cloud_cover_low"], v["cloud_cover_mid"]
    clear_below = None
    if low is not None and low <= CLEAR_PERCENT:
        clear_below = LOW_CLOUD_TOP_M
        if mid is not None and mid <= CLEAR_PERCENT:
            clear_below = MID_CLOUD_TOP_M
    elif low is not None:
        notes.append(f"low cloud {low:g} % (base somewhere under 3 km, not forecast)")
    wind, gust = v["wind_speed_10m"], v["wind_gusts_10m"]
    if wind is not None and gust is not None and gust < wind:
        gust = wind  # a model's gust below its mean wind: the wind is the peak
    return Weather(
        cloud_cover_tenths=None if cover is None else min(max(cover, 0.0), 100.0) / 10.0,
        cloud_base_m=None,
        clear_below_m=clear_below,
        visibility_m=None if v["visibility"] is None else max(v["visibility"], 0.0),
        surface_wind_ms=None if wind is None else min(max(wind, 0.0), 100.0),
        gust_ms=None if gust is None else min(max(gust, 0.0), 150.0),
        source=f"{label} for {lat:.4f}, {lon:.4f}, {when:%Y-%m-%d %H:%MZ}",
        time=when,
    )


def _value(hourly: dict[str, Any], name: str, i: int) -> float | None:
    series = hourly.get(name)
    if not isinstance(series, list) or i >= len(series) or series[i] is None:
        return None
    raw = series[i]
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ServiceUnavailable(f"the forecast answer has {raw!r} for {name}, not a number")
    number = float(raw)
    return number if math.isfinite(number) else None


def _hour(text: object) -> datetime:
    if not isinstance(text, str):
        raise ServiceUnavailable(f"the forecast answer has {text!r} for a time")
    try:
        parsed = datetime.fromisoformat(text)
    except ValueError as exc:
        raise ServiceUnavailable(f"the forecast answer has {text!r} for a time") from exc
    return parsed.replace(tzinfo=UTC) if parsed.tzinfo is None else parsed.astimezone(UTC)


def has_sky(weather: Weather) -> bool:
    """Whether a weather block says anything of the sky (an hour whose every sky value is
    null, outside the archive or the model's variables, says nothing)."""
    return any(
        value is not None
        for value in (
            weather.cloud_cover_tenths,
            weather.visibility_m,
            weather.gust_ms,
            weather.surface_wind_ms,
        )
    )
