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
:class:`ServiceUnavailable` saying so and that the manual paths still work (the GET is
app/services/openmeteo.py's, shared with the sky and the season's importer).

Members (docs/ensembles.md):

- ``fetch_day(..., models=[...])`` asks the forecast API for several models in one request
  (``models=ecmwf_ifs025,gfs_seamless``); the answer suffixes every hourly variable with
  ``_<model>`` (``wind_speed_850hPa_gfs_seamless``). Each hour's Wind has the first model
  with data as its levels and every model as a member (label and group = the model);
- ``fetch_day(..., ensemble=...)`` (or ``fetch_ensemble_day``) asks the ensemble API
  (``settings.ensemble_url``, https://ensemble-api.open-meteo.com/v1/ensemble) for one
  ensemble model (``gfs05`` = NCEP GEFS 0.5 deg, control + 30 members; ``ecmwf_ifs025`` =
  ECMWF IFS 0.25 deg, control + 50) on its pressure levels (1000 to 50 hPa); the control
  is the unsuffixed variable and member k ``..._memberKK`` (``wind_speed_850hPa_member01``;
  ``..._memberKK_<model>`` is read too). Each hour's Wind has the control as its levels and
  the control and every member as members (group = the model).

A member whose values are all null at an hour is left out of that hour (said in notes).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, date, datetime, timedelta
from typing import Any, NotRequired, TypedDict, Unpack

import httpx

from app.errors import PlanError, ServiceUnavailable
from app.formats.wind_common import RawLevel, build_wind, member_levels
from app.schemas.plan import MAX_WIND_MEMBERS, Wind
from app.services.openmeteo import MANUAL_PATHS, day_query, get_json

PRESSURE_LEVELS_HPA: tuple[int, ...] = (
    1000, 975, 950, 925, 900, 850, 800, 700, 600, 500, 400, 300, 250, 200, 150, 100, 70, 50, 30
)  # fmt: skip
SURFACE_WIND_HEIGHT_M = 10.0
# The ensemble API's pressure levels (GEFS 0.5 deg and ECMWF IFS 0.25 deg ensembles).
ENSEMBLE_LEVELS_HPA: tuple[int, ...] = (
    1000, 925, 850, 700, 600, 500, 400, 300, 250, 200, 150, 100, 50
)  # fmt: skip
MAX_MODELS = 8
MODEL_NAME = re.compile(r"^[a-z][a-z0-9_]{1,63}$")


class DayOptions(TypedDict):
    """The keyword options of :func:`fetch_day` that :func:`fetch_ensemble_day` passes on."""

    base_url: str
    timeout_s: NotRequired[float]
    top_m_amsl: NotRequired[float | None]
    elevation_m: NotRequired[float | None]
    transport: NotRequired[httpx.BaseTransport | None]


@dataclass(frozen=True)
class Ensemble:
    api_model: str
    members: int
    title: str


ENSEMBLES: dict[str, Ensemble] = {
    "gfs05": Ensemble("ncep_gefs05", 31, "NCEP GEFS (GFS ensemble) 0.5 deg"),
    "ecmwf_ifs025": Ensemble("ecmwf_ifs025_ensemble", 51, "ECMWF IFS ensemble 0.25 deg"),
}
# The API's own names are accepted too.
ENSEMBLE_ALIASES = {e.api_model: name for name, e in ENSEMBLES.items()}


@dataclass(frozen=True)
class ForecastHour:
    time: datetime
    wind: Wind


def isa_height_m(pressure_hpa: float) -> float:
    """ISA pressure altitude (m) of a pressure level: 44330.8 * (1 - (p/1013.25)^0.190263)."""
    return 44_330.8 * (1.0 - (pressure_hpa / 1013.25) ** 0.190263)


def levels_for(
    top_m_amsl: float | None, available: Sequence[int] = PRESSURE_LEVELS_HPA
) -> list[int]:
    """1000 hPa up to the first level whose ISA height reaches ``top_m_amsl`` (all if None)."""
    if top_m_amsl is None:
        return list(available)
    chosen: list[int] = []
    for level in available:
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
    params = day_query(lat, lon, day, hourly_variables(levels))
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
    models: Sequence[str] | None = None,
    ensemble: str | None = None,
) -> list[ForecastHour]:
    """Every forecast hour of ``day`` (UTC) at (lat, lon) as a Wind, oldest first.

    ``models``: several forecast models in one request, each a member of every hour's
    Wind; ``ensemble``: ``base_url`` is the ensemble API and the hours are its control and
    members (module docstring). Not both."""
    _check_position(lat, lon)
    if ensemble is not None:
        if models is not None:
            raise PlanError.single("ensemble", "give models or an ensemble, not both")
        _, chosen = ensemble_of(ensemble)
        levels = levels_for(top_m_amsl, ENSEMBLE_LEVELS_HPA)
        params = query(lat, lon, day, levels, elevation_m)
        params["models"] = chosen.api_model
        data = get_json(base_url, params, timeout_s, transport, what="ensemble forecast")
        return parse_ensemble_response(data, day, lat=lat, lon=lon, levels=levels, ensemble=chosen)
    levels = levels_for(top_m_amsl)
    params = query(lat, lon, day, levels, elevation_m)
    if models is not None:
        models = check_models(models)
        params["models"] = ",".join(models)
    data = get_json(base_url, params, timeout_s, transport)
    if models is not None:
        return parse_models_response(data, day, lat=lat, lon=lon, levels=levels, models=models)
    return parse_response(data, day, lat=lat, lon=lon, levels=levels)


def check_models(models: Sequence[str]) -> list[str]:
    """The ``models`` asked for: 1 to MAX_MODELS Open-Meteo model names, none twice."""
    if not models:
        raise PlanError.single("models", "give at least one model (e.g. gfs_seamless)")
    if len(models) > MAX_MODELS:
        raise PlanError.single("models", f"{len(models)} models: at most {MAX_MODELS}")
    seen: set[str] = set()
    for i, name in enumerate(models):
        if not MODEL_NAME.match(name):
            raise PlanError.single(
                f"models.{i}", f"{name!r} is not an Open-Meteo model name (e.g. ecmwf_ifs025)"
            )
        if name in seen:
            raise PlanError.single(f"models.{i}", f"{name!r} is given twice")
        seen.add(name)
    return list(models)


def ensemble_of(name: str) -> tuple[str, Ensemble]:
    """The ensemble by our name (``gfs05``, ``ecmwf_ifs025``) or the API's model name."""
    key = ENSEMBLE_ALIASES.get(name, name)
    if key not in ENSEMBLES:
        known = ", ".join(f"{k} ({e.title})" for k, e in ENSEMBLES.items())
        raise PlanError.single("ensemble", f"{name!r} is not a known ensemble: one of {known}")
    return key, ENSEMBLES[key]


def fetch_ensemble_day(
    lat: float, lon: float, day: date, ensemble: str, **options: Unpack[DayOptions]
) -> list[ForecastHour]:
    """Every hour of ``day`` (UTC) from the ensemble API at ``base_url``: the control as the
    levels and the control and each member as the Wind's members (``fetch_day`` with
    ``ensemble``)."""
    return fetch_day(lat, lon, day, ensemble=ensemble, **options)


def _check_position(lat: float, lon: float) -> None:
    if not -90 <= lat <= 90:
        raise PlanError.single("lat", f"{lat:g} is not a latitude (-90 to 90)")
    if not -180 <= lon <= 180:
        raise PlanError.single("lon", f"{lon:g} is not a longitude (-180 to 180)")


@dataclass(frozen=True)
class _Header:
    """What every hour of an answer shares: the hourly block, the grid point's elevation,
    the surface level's height (m AMSL), the place said in each source, and the indices
    and times of the day's hours."""

    hourly: dict[str, Any]
    elevation: float
    surface_m: float
    where: str
    day_hours: list[tuple[int, datetime]]


def _header(data: dict[str, Any], day: date, lat: float, lon: float, what: str) -> _Header:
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
    grid = f"grid point {data.get('latitude', lat)}, {data.get('longitude', lon)}"
    return _Header(
        hourly,
        elevation,
        elevation + SURFACE_WIND_HEIGHT_M,
        f"{what} for {lat:.4f}, {lon:.4f} ({grid}, elevation {elevation:g} m)",
        [(i, when) for i, when in enumerate(times) if when.date() == day],
    )


def _surface(elevation: float) -> str:
    return (
        f"surface wind at {SURFACE_WIND_HEIGHT_M:g} m above the model's elevation "
        f"{elevation:g} m; pressure levels at their geopotential height"
    )


def _hour_wind(
    rows: list[RawLevel], when: datetime, where: str, count: str, notes: list[str]
) -> Wind:
    """One forecast hour's Wind (m AMSL, m/s), valid for the hour +/- 30 min; its source
    says ``where``, the hour and ``count``."""
    return build_wind(
        rows,
        altitude_unit="m",
        speed_unit="ms",
        source=f"{where}, {when:%Y-%m-%d %H:%MZ}, {count}",
        valid_from=when - timedelta(minutes=30),
        valid_to=when + timedelta(minutes=30),
        notes=notes,
    )


def parse_response(
    data: dict[str, Any], day: date, *, lat: float, lon: float, levels: list[int]
) -> list[ForecastHour]:
    """Open-Meteo's JSON answer into one Wind per hour of ``day``."""
    head = _header(data, day, lat, lon, "Open-Meteo forecast")
    hours: list[ForecastHour] = []
    for i, when in head.day_hours:
        rows = _levels_at(head.hourly, i, levels, head.surface_m)
        if not rows:
            continue
        notes = [_surface(head.elevation)]
        wind = _hour_wind(rows, when, head.where, f"{len(rows)} levels", notes)
        hours.append(ForecastHour(when, wind))
    if not hours:
        raise PlanError.single(
            "date",
            f"the forecast has no wind for {day.isoformat()} (every value null or the day "
            "not in the answer): the date may be outside the forecast's range",
        )
    return hours


def parse_models_response(
    data: dict[str, Any],
    day: date,
    *,
    lat: float,
    lon: float,
    levels: list[int],
    models: list[str],
) -> list[ForecastHour]:
    """A multi-model answer (variables suffixed ``_<model>``): one member per model."""
    # One model alone is answered unsuffixed, as without ``models``.
    groups = [(m, m, f"_{m}" if len(models) > 1 else "") for m in models]
    return _member_hours(
        data, day, lat=lat, lon=lon, levels=levels, groups=groups, what="Open-Meteo models"
    )


def parse_ensemble_response(
    data: dict[str, Any],
    day: date,
    *,
    lat: float,
    lon: float,
    levels: list[int],
    ensemble: Ensemble,
) -> list[ForecastHour]:
    """An ensemble answer: the control unsuffixed, member k ``_memberKK`` (or with the
    model's suffix after it); one member each, the control first."""
    hourly = data.get("hourly")
    if not isinstance(hourly, dict):
        raise ServiceUnavailable(f"the ensemble answer has no hourly block; {MANUAL_PATHS}")
    model = ensemble.api_model
    tail = "" if any(_is_plain_member(k) for k in hourly) else f"_{model}"
    numbers = sorted(
        {
            int(match.group(1))
            for k in hourly
            if (match := re.match(rf"^wind_speed_\w+?_member(\d+){re.escape(tail)}$", k))
        }
    )
    if len(numbers) + 1 > MAX_WIND_MEMBERS:  # far beyond any ensemble the API serves
        numbers = numbers[: MAX_WIND_MEMBERS - 1]
    # The control is the unsuffixed variable; an answer that names it member00 is read too.
    control = f"_member00{tail}" if 0 in numbers else tail
    groups = [(f"{model} control", model, control)]
    groups += [
        (f"{model} member{k:02d}", model, f"_member{k:02d}{tail}") for k in numbers if k != 0
    ]
    hours = _member_hours(
        data, day, lat=lat, lon=lon, levels=levels, groups=groups, what=ensemble.title
    )
    if len(groups) != ensemble.members:
        note = (
            f"the ensemble answer has {len(groups)} members (control included), not the "
            f"{ensemble.members} expected of {ensemble.title}"
        )
        hours = [ForecastHour(h.time, _with_notes(h.wind, [*h.wind.notes, note])) for h in hours]
    return hours


def _is_plain_member(key: str) -> bool:
    return re.match(r"^wind_speed_\w+?_member\d+$", key) is not None


def _with_notes(wind: Wind, notes: list[str]) -> Wind:
    data = wind.model_dump()
    data["notes"] = notes[:50]
    return Wind.model_validate(data)


def _member_hours(
    data: dict[str, Any],
    day: date,
    *,
    lat: float,
    lon: float,
    levels: list[int],
    groups: list[tuple[str, str, str]],
    what: str,
) -> list[ForecastHour]:
    """One Wind per hour of ``day``: the first member with data as the levels, every
    member with data (``(label, group, suffix)``) as a member."""
    head = _header(data, day, lat, lon, what)
    hours: list[ForecastHour] = []
    for i, when in head.day_hours:
        found = [
            (label, group, rows)
            for label, group, suffix in groups
            if (rows := _levels_at(head.hourly, i, levels, head.surface_m, suffix))
        ]
        if not found:
            continue
        missing = [label for label, _, _ in groups if label not in {f[0] for f in found}]
        notes = [
            _surface(head.elevation),
            f"{len(found)} members ({what}); the levels are {found[0][0]}'s",
        ]
        if missing:
            notes.append(
                f"no data this hour for {len(missing)} members: {', '.join(missing[:10])}"
                + (" ..." if len(missing) > 10 else "")
            )
        control = found[0][2]
        wind = _hour_wind(control, when, head.where, f"{len(found)} members", notes)
        payload = wind.model_dump()
        payload["members"] = [
            {"label": label, "group": group, "levels": member_levels(rows)}
            for label, group, rows in found
        ]
        hours.append(ForecastHour(when, Wind.model_validate(payload)))
    if not hours:
        raise PlanError.single(
            "date",
            f"the {what} answer has no wind for {day.isoformat()} (every value null or the "
            "day not in the answer): the date may be outside the forecast's range",
        )
    return hours


def _levels_at(
    hourly: dict[str, Any], i: int, levels: list[int], surface_m: float, suffix: str = ""
) -> list[RawLevel]:
    def value(base: str) -> float | None:
        name = base + suffix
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
