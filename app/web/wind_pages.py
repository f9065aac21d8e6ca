"""The wind pages: paste or upload a profile and see it read back as a table; the launch
window across a day as a timeline.

Each page's data is built by one function and served as HTML or, with
``Accept: application/json``, as JSON (the same dict). The forms post here with the CSRF
token of app.web.auth; they change nothing on the server, so no login is asked for.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from datetime import date as Date
from datetime import datetime
from typing import Any

import numpy as np
from fastapi import APIRouter, Request
from fastapi.responses import Response
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import FormData, UploadFile

from app import jsonsafe, plots
from app.config import Settings
from app.errors import FieldError, PlanError, ServiceUnavailable, error_body, validate
from app.schemas.plan import Plan, Wind
from app.schemas.window import WindowAnswer
from app.services import wind as wind_service
from app.services import window as window_service
from app.store import Store
from app.units import MPH
from app.web import datetimes, unitsys
from app.web.api.wind import ForecastAnswer, forecast_transport, read_upload
from app.web.api.window import assess_hours, forecast_hours, sky_hours
from app.web.auth import page_form, render_form_page
from app.web.deps import RunnerDep, SettingsDep, StoreDep, check_sample_cap, motor_lookup, profiled
from app.web.respond import respond, wants_json
from app.web.results import features_local
from app.web.unitsys import Units

router = APIRouter(tags=["pages"])

STATUS_COLOURS = {"go": "#1a7f37", "judgement": "#b35900", "no_go": "#c62828"}
STATUS_WORDS = {"go": "GO", "judgement": "RSO judgement", "no_go": "NO GO"}


# -- data of the pages (the JSON twin is exactly this) -------------------------------------


def wind_table(wind: Wind) -> list[dict[str, Any]]:
    """The parsed profile as rows for the page's table, highest level first."""
    return [
        {
            "altitude": lv.altitude,
            "direction_deg": lv.direction_deg,
            "speed": lv.speed,
            "variable": lv.variable,
            "temperature_c": lv.temperature_c,
            "sigma_speed": lv.sigma_speed,
        }
        for lv in sorted(wind.levels, key=lambda lv: lv.altitude, reverse=True)
    ]


def parse_page_data(wind: Wind | None = None) -> dict[str, Any]:
    data: dict[str, Any] = {"formats": wind_service.FORMATS, "wind": None}
    if wind is not None:
        data["wind"] = wind.model_dump(mode="json")
        data["table"] = wind_table(wind)
    return data


def window_figures(
    answer: WindowAnswer, features: Sequence[plots.FeatureLocal] = (), units: Units | None = None
) -> dict[str, Any]:
    """Plotly figure dicts: the surface wind against its limit, and the landings and green
    zones of each hour on the zones plot (east / north of the launch site), over the site's
    features (``results.features_local``), so the RSO sees which hours' green zone stays
    inside the land with permission. In ``units`` (the page's; metric without one): the
    surface wind in mph or m/s, the plot in mi or km."""
    u = units or Units("metric")
    scale = plots.scale_for(u)
    wind_si = MPH if u.us else 1.0  # m/s in one unit of the surface wind shown
    word = u.surface_wind_unit
    times = [h.time.strftime("%H:%M") for h in answer.hours]
    speeds = [
        None
        if h.surface_wind.speed_mph is None
        else round(h.surface_wind.speed_mph * MPH / wind_si, 2)
        for h in answer.hours
    ]
    limit = answer.surface_wind_limit_mph * MPH / wind_si
    limit_words = u.surface_wind(answer.surface_wind_limit_mph * MPH, 0 if u.us else 1)
    colours = [STATUS_COLOURS[h.status] for h in answer.hours]
    timeline = {
        "data": [
            {
                "type": "bar",
                "x": times,
                "y": speeds,
                "marker": {"color": colours},
                "name": f"surface wind ({word})",
                "text": [STATUS_WORDS[h.status] for h in answer.hours],
                "hovertemplate": f"%{{x}} UTC: %{{y:.1f}} {word}, %{{text}}<extra></extra>",
            },
            {
                "type": "scatter",
                "mode": "lines",
                "x": times,
                "y": [round(limit, 2)] * len(times),
                "line": {"color": "#c62828", "dash": "dash"},
                "name": f"{limit_words} limit",
            },
        ],
        "layout": {
            "title": {"text": "Surface wind and status per hour (UTC)"},
            "xaxis": {"title": {"text": "hour (UTC)"}, "type": "category"},
            "yaxis": {"title": {"text": f"surface wind ({word})"}, "rangemode": "tozero"},
            # under the axis title (it sat on "hour (UTC)" on a phone)
            "legend": dict(plots.LEGEND_BELOW),
            "margin": {"t": 50, "r": 20, "b": LEGEND_MARGIN_PX, "l": 60},
        },
        "config": dict(plots.CONFIG),
    }
    traces: list[dict[str, Any]] = []  # the day's own traces; the features go under them
    for hour in answer.hours:
        if hour.green is None:
            continue
        ring = hour.green.geometry_local.get("coordinates", [[]])[0]
        traces.append(
            {
                "type": "scatter",
                "mode": "lines",
                "x": [round(p[0] / scale.far_si, 4) for p in ring],
                "y": [round(p[1] / scale.far_si, 4) for p in ring],
                "line": {"color": STATUS_COLOURS[hour.status], "width": 1},
                "name": f"green {hour.time:%H:%M}",
                "legendgroup": "green",
                "showlegend": False,
                "hoverinfo": "name",
            }
        )
    landed = [h for h in answer.hours if h.mean_landing is not None]
    traces.append(
        {
            "type": "scatter",
            "mode": "lines+markers+text",
            "x": [round(h.mean_landing.east_m / scale.far_si, 4) for h in landed if h.mean_landing],
            "y": [
                round(h.mean_landing.north_m / scale.far_si, 4) for h in landed if h.mean_landing
            ],
            "text": hour_labels(
                [(h.mean_landing.east_m, h.mean_landing.north_m) for h in landed if h.mean_landing],
                [f"{h.time:%H}" for h in landed],
            ),
            "textposition": "top center",
            "marker": {"color": [STATUS_COLOURS[h.status] for h in landed], "size": 9},
            "line": {"color": "#555", "width": 1},
            "name": "mean landing point by hour (UTC)",
        }
    )
    traces.extend(member_tracks(answer, scale, u))
    traces.append(
        {
            "type": "scatter",
            "mode": "markers",
            "x": [0],
            "y": [0],
            "marker": {"symbol": "star", "size": 14, "color": "#000"},
            "name": "launch site",
        }
    )
    x_range, y_range = _frame(traces)
    zones = {
        "data": plots.feature_traces_local(features, scale) + traces,
        "layout": {
            "title": {"text": "Green zone and mean landing point through the day"},
            # framed on the site and the day's green zones (features may reach far out:
            # zoom out to see them all)
            "xaxis": {"title": {"text": f"{scale.far} east"}, "zeroline": True, "range": x_range},
            "yaxis": {
                "title": {"text": f"{scale.far} north"},
                "scaleanchor": "x",
                "zeroline": True,
                "range": y_range,
            },
            "legend": dict(plots.LEGEND_BELOW),
            "margin": {"t": 50, "r": 20, "b": LEGEND_MARGIN_PX + 40, "l": 60},
            "annotations": plots.site_marks(features, scale),  # nearest features, north
        },
        "config": dict(plots.CONFIG),
    }
    return {"timeline": timeline, "window_zones": zones}


LEGEND_MARGIN_PX = 110  # the tick labels, the axis title and one or two legend rows


def hour_labels(points_m: list[tuple[float, float]], hours: list[str]) -> list[str]:
    """The hour labels of the day's mean landing points, each point's hours said once: the
    hours whose points lie within 1 % of the day's spread of an earlier point are written
    with it ("10, 11, 12") and their own label left empty, so a calm day's points do not
    stack their labels on one spot."""
    if not points_m:
        return []
    xy = np.asarray(points_m, dtype=float)
    spread = float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 0.0
    near = max(spread * 0.01, 1.0)  # metres
    labels = [""] * len(hours)
    owner: list[int] = []
    for i, point in enumerate(xy):
        first = next((j for j in owner if np.hypot(*(point - xy[j])) <= near), None)
        if first is None:
            owner.append(i)
            labels[i] = hours[i]
        else:
            labels[first] += f", {hours[i]}"
    return labels


TRACK_COLOURS = ("#1f77b4", "#9467bd", "#e377c2", "#17becf", "#bcbd22", "#8c564b", "#7f7f7f")


def member_tracks(
    answer: WindowAnswer, scale: plots.Scale = plots.METRIC, units: Units | None = None
) -> list[dict[str, Any]]:
    """One landing track per model (member group) across the hours: its mean landing at
    each hour (east / north in ``scale``'s far unit, km by default), labelled with the hour
    and the group's spread in ``units``; none without members."""
    u = units or Units("metric")
    names: dict[str, None] = {}
    for hour in answer.hours:
        for g in hour.member_groups or []:
            names.setdefault(g.group, None)
    far = scale.far_si
    tracks = []
    for i, name in enumerate(names):
        points = [
            (hour, g)
            for hour in answer.hours
            for g in hour.member_groups or []
            if g.group == name and g.mean_landing is not None
        ]
        tracks.append(
            {
                "type": "scatter",
                "mode": "lines+markers",
                "x": [round(g.mean_landing.east_m / far, 4) for _, g in points if g.mean_landing],
                "y": [round(g.mean_landing.north_m / far, 4) for _, g in points if g.mean_landing],
                "text": [
                    f"{h.time:%H:%M} UTC, {g.members} members, spread {u.height(g.spread_m)}"
                    for h, g in points
                ],
                "hovertemplate": f"{name}: %{{text}}<extra></extra>",
                "marker": {"size": 6, "symbol": "diamond"},
                "line": {"color": TRACK_COLOURS[i % len(TRACK_COLOURS)], "width": 2},
                "name": f"{name} (mean landing by hour)",
                "legendgroup": "members",
            }
        )
    return tracks


def _frame(traces: Sequence[Mapping[str, Any]]) -> tuple[list[float], list[float]]:
    """Axis ranges (the traces' far unit) around the given traces and the site, padded by
    a quarter (at least 0.5 of the unit)."""
    xs = [0.0] + [float(x) for t in traces for x in t.get("x", []) if x is not None]
    ys = [0.0] + [float(y) for t in traces for y in t.get("y", []) if y is not None]
    pad = max(0.5, 0.25 * max(max(xs) - min(xs), max(ys) - min(ys)))
    return [min(xs) - pad, max(xs) + pad], [min(ys) - pad, max(ys) + pad]


def window_page_data(
    answer: WindowAnswer, plan: Plan, units: Units | None = None
) -> dict[str, Any]:
    return {
        "window": answer.model_dump(mode="json"),
        "figures": window_figures(answer, features_local(plan), units),
        "warnings": window_warnings(answer),
    }


def window_warnings(answer: WindowAnswer) -> dict[str, Any]:
    """The hours' warnings for the page: those every hour has said once (``every_hour``),
    the rest on their hour's row (``by_hour``, aligned with ``hours``). The answer itself
    keeps each hour's full list, as a direct assess of that hour gives it."""
    hours = answer.hours
    every = [w for w in dict.fromkeys(hours[0].warnings) if all(w in h.warnings for h in hours)]
    return {
        "every_hour": every,
        "by_hour": [[w for w in dict.fromkeys(h.warnings) if w not in every] for h in hours],
    }


# -- helpers -------------------------------------------------------------------------------


def _text(form: FormData, key: str) -> str:
    value = form.get(key)
    return value.strip() if isinstance(value, str) else ""


async def _upload_text(form: FormData, max_bytes: int) -> str | None:
    """The form's ``file``, read as /api/v1/wind/parse/upload reads it (None: no file)."""
    upload = form.get("file")
    if not isinstance(upload, UploadFile) or not upload.filename:
        return None
    return await read_upload(upload, max_bytes)


def _date(form: FormData, key: str) -> Date | None:
    return datetimes.parse_day(_text(form, key), key)


def _units(request: Request, form: FormData, settings: Settings) -> Units:
    """The page's unit system after a POST: the footer's switch just pressed (its ``units``
    field), else the browser's cookie, else RSO_UNITS."""
    choice = form.get("units")
    return unitsys.chosen(request, settings.units, choice if isinstance(choice, str) else None)


def _kept(response: Response, form: FormData, units: Units) -> Response:
    """Keep a switch just pressed for the browser's next pages (as GET /units/{system})."""
    if form.get("units") in unitsys.SYSTEMS:
        unitsys.remember(response, units)
    return response


def render_wind_page(
    request: Request,
    name: str,
    data: dict[str, Any],
    form: dict[str, str],
    errors: list[FieldError] | None = None,
    units: Units | None = None,
) -> Response:
    status = 422 if errors else 200
    context = {
        **data,
        **({"u": units} if units is not None else {}),
        "form": form,
        "errors": [e.as_dict() for e in errors or []],
        "error_fields": {e.field for e in errors or []},
        "error_roots": {e.field.split(".")[0] for e in errors or []},
        "active": "window" if name == "wind_window.html" else "wind",  # the menu's entry
        "status_words": STATUS_WORDS,
    }
    twin = error_body(errors) if errors else data
    return respond(request, twin, lambda: render_form_page(request, name, context, status), status)


# -- wind: paste or upload, read back as a table -------------------------------------------


@router.get("/wind", response_class=Response)
def wind_page(request: Request) -> Response:
    return render_wind_page(request, "wind_parse.html", parse_page_data(), {"format": "f214"})


def _saved_plans(store: Store, limit: int = 10) -> list[dict[str, str]]:
    """The newest saved plans, for the "assess with this wind" buttons."""
    rows = sorted(store.list_plans(), key=lambda r: r.created_at, reverse=True)[:limit]
    return [{"id": r.id, "name": r.name} for r in rows]


@router.post("/wind", response_class=Response)
async def wind_parse_form(request: Request, settings: SettingsDep, store: StoreDep) -> Response:
    form = await page_form(request, login=False)
    echo = {k: _text(form, k) for k in ("format", "text", "station", "date")}
    try:
        uploaded = await _upload_text(form, settings.max_upload_bytes)
        text = uploaded if uploaded is not None else _text(form, "text")
        if uploaded is not None:
            echo["text"] = uploaded
        wind = wind_service.parse(
            echo["format"] or "f214",
            text,
            echo["station"] or None,
            reference_date=_date(form, "date"),
        )
    except PlanError as exc:
        return render_wind_page(request, "wind_parse.html", parse_page_data(), echo, exc.errors)
    data = parse_page_data(wind)
    if not wants_json(request):
        data["saved_plans"] = await run_in_threadpool(_saved_plans, store)
    units = _units(request, form, settings)
    return _kept(render_wind_page(request, "wind_parse.html", data, echo, units=units), form, units)


# -- the sky: a METAR or TAF read back (issue 19) -------------------------------------------


@router.post("/wind/metar", response_class=Response)
async def metar_form(request: Request, settings: SettingsDep) -> Response:
    """A pasted METAR (or TAF at a time) read to the weather block's fields, as
    POST /api/v1/weather/metar answers; an unreadable group is marked on the paste box."""
    from app.services import sky as sky_service

    form = await page_form(request, login=False)
    echo = {k: _text(form, k) for k in ("metar_text", "metar_time")}
    echo["format"] = "f214"
    try:
        when = datetimes.parse_utc(echo["metar_time"], "time")
        if not echo["metar_text"]:
            raise PlanError.single("text", "paste a METAR or a TAF")
        weather = sky_service.read_text(echo["metar_text"], when)
    except PlanError as exc:
        errors = [FieldError(f"metar_{e.field}", e.message) for e in exc.errors]
        return render_wind_page(request, "wind_parse.html", parse_page_data(), echo, errors)
    data = {**parse_page_data(), "sky": weather.model_dump(mode="json")}
    units = _units(request, form, settings)
    return _kept(render_wind_page(request, "wind_parse.html", data, echo, units=units), form, units)


# -- the launch window ---------------------------------------------------------------------


@router.get("/window", response_class=Response)
def window_page(request: Request) -> Response:
    return render_wind_page(request, "wind_window.html", {"window": None}, {"source": "forecast"})


def _plan_from(form: FormData) -> Plan:
    text = _text(form, "plan")
    if not text:
        raise PlanError.single("plan", "paste the plan (JSON, as rsoplan example prints)")
    # This text reaches no body guard: jsonsafe refuses what the guard refuses.
    return validate(Plan, jsonsafe.loads(text, "plan", "plan"), "plan")


@router.post("/window", response_class=Response)
async def window_form(request: Request, settings: SettingsDep, runner: RunnerDep) -> Response:
    form = await page_form(request, login=False)
    echo = {k: _text(form, k) for k in ("plan", "source", "date", "hours", "models", "ensemble")}
    try:
        plan = profiled(request, _plan_from(form))
        check_sample_cap(plan, settings)
        skies = {}
        if echo["source"] == "hours":
            hours = _hours_from(echo["hours"])
        else:
            day = _date(form, "date")
            hours = await _forecast_hours(
                request,
                plan,
                day,
                settings,
                models=_models(echo["models"]),
                ensemble=echo["ensemble"] or None,
            )
            skies = await sky_hours(plan, day, settings, forecast_transport(request))
        window_service.check_hours(hours)
        results = await assess_hours(runner, plan, hours, motor_lookup(request, plan), skies)
        answer = window_service.combine(plan, results)
    except PlanError as exc:
        return render_wind_page(request, "wind_window.html", {"window": None}, echo, exc.errors)
    except ServiceUnavailable as exc:
        error = FieldError("service", str(exc))
        return render_wind_page(request, "wind_window.html", {"window": None}, echo, [error])
    units = _units(request, form, settings)
    data = window_page_data(answer, plan, units)
    return _kept(
        render_wind_page(request, "wind_window.html", data, echo, units=units), form, units
    )


def _hours_from(text: str) -> list[tuple[datetime, Wind]]:
    if not text:
        raise PlanError.single("hours", "paste the hours (the JSON /api/v1/wind/forecast gives)")
    jsonsafe.loads(text, "hours", "hours")  # refuses what the API's body guard refuses
    parsed = validate(ForecastAnswer, text, "hours", json_text=True)
    return [(h.time, h.wind) for h in parsed.hours]


def _models(text: str) -> list[str] | None:
    """The form's models: names separated by commas or spaces (None: the default model)."""
    names = [n for n in text.replace(",", " ").split() if n]
    return names or None


async def _forecast_hours(
    request: Request,
    plan: Plan,
    day: Date | None,
    settings: Settings,
    *,
    models: list[str] | None = None,
    ensemble: str | None = None,
) -> list[tuple[datetime, Wind]]:
    if day is None:
        raise PlanError.single("date", "give the day of the launch (YYYY-MM-DD, UTC)")
    return await forecast_hours(
        plan, day, settings, forecast_transport(request), models=models, ensemble=ensemble
    )
