"""The launch-window planner: the plan assessed with each hour's wind across a day.

For every hour (a ``{time, wind}`` pair, as the forecast gives them) the plan is run
through the assess service with that wind and ``flight.launch_time`` at that hour, and
``flight.surface_wind_ms`` set to the hour's surface wind (so the ballistic rules see the
day's wind, not a fixed one). The hour's status is the assess decision, made ``no_go`` when
the surface wind is over the 20 mph limit of the safety codes (NAR / UKRA: no launch in
surface winds above 20 mph). The surface wind is the profile's lowest level when it lies
within ``SURFACE_LEVEL_MAX_M_AGL`` of the site (a forecast's 10 m wind); a profile that
starts higher (an FB bulletin starts at 3,000 ft) falls back to the plan's own
``flight.surface_wind_ms``, and without that the hour says the surface wind is unknown.
With wind members (docs/ensembles.md) an hour whose surface wind is within the limit but
some members' surface winds are over it gets a ``surface_wind_members`` finding (RSO
judgement), and a go hour becomes judgement.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from datetime import date, datetime
from typing import Any

import httpx

from app.errors import FieldError, PlanError
from app.schemas.assess import FindingOut, SiteOut
from app.schemas.drift import DriftAnswer, Landing
from app.schemas.plan import Plan, Weather, Wind
from app.schemas.window import MemberGroup, SurfaceWind, WindowAnswer, WindowHour
from app.services import assess as assess_service
from app.services import forecast, sky_forecast
from app.services.ballistic import MotorLookup
from app.services.convert import apogee_of
from app.services.flight import with_flown_apogee
from app.units import ALTITUDE_TO_M, SPEED_TO_MS

SURFACE_WIND_LIMIT_MPH = 20.0
MPH_MS = SPEED_TO_MS["mph"]
SURFACE_LEVEL_MAX_M_AGL = 100.0
PLAN_SURFACE_WIND_MAX_MS = 100.0  # the plan's bound on flight.surface_wind_ms
MAX_HOURS = 48
FORECAST_TOP_MARGIN_M = 500.0


def run(
    plan: Plan,
    hours: Sequence[tuple[datetime, Wind]],
    *,
    motors: MotorLookup | None = None,
    skies: Mapping[datetime, Weather] | None = None,
) -> WindowAnswer:
    """Assess ``plan`` at each of ``hours`` and put the answers on one timeline.

    ``motors`` looks up an uploaded motor's .eng text by id, as for the assess service;
    ``skies`` gives an hour its forecast sky (:func:`sky_hours`) when the plan has none."""
    check_hours(hours)
    results = [
        assess_hour(plan, when, wind, motors=motors, weather=(skies or {}).get(when))
        for when, wind in hours
    ]
    return combine(plan, results)


def sky_hours(
    plan: Plan,
    day: date,
    *,
    base_url: str,
    timeout_s: float,
    transport: httpx.BaseTransport | None = None,
) -> dict[datetime, Weather]:
    """The site's forecast sky per hour of ``day`` (issue 19), for a plan without its own
    ``weather`` block: an hour can then be no go for cloud, visibility or gusts. A plan
    with a weather block (typed, a METAR, a TAF read at each hour) keeps it: {}."""
    if plan.weather is not None or plan.site.lat is None or plan.site.lon is None:
        return {}
    fetched = sky_forecast.fetch_day(
        plan.site.lat,
        plan.site.lon,
        day,
        base_url=base_url,
        timeout_s=timeout_s,
        transport=transport,
    )
    return {h.time: h.weather for h in fetched}


def forecast_hours(
    plan: Plan,
    day: date,
    *,
    base_url: str,
    timeout_s: float,
    transport: httpx.BaseTransport | None = None,
    motors: MotorLookup | None = None,
    models: Sequence[str] | None = None,
    ensemble: str | None = None,
    ensemble_url: str | None = None,
) -> list[tuple[datetime, Wind]]:
    """The site's forecast for ``day``, levels up to the apogee (plus a margin).

    ``models``: several forecast models (one member each); ``ensemble``: the ensemble API
    at ``ensemble_url`` (its control and members)."""
    if plan.site.lat is None or plan.site.lon is None:
        raise PlanError.single("site.lat", "needed (with site.lon) to fetch the day's forecast")
    if models is not None and ensemble is not None:
        raise PlanError.single("ensemble", "give models or an ensemble, not both")
    top = plan.site.elevation_m + apogee_of(with_flown_apogee(plan, motors)) + FORECAST_TOP_MARGIN_M
    if ensemble is not None and ensemble_url is None:
        raise PlanError.single("ensemble", "no ensemble service is configured")
    fetched = forecast.fetch_day(
        plan.site.lat,
        plan.site.lon,
        day,
        base_url=base_url if ensemble_url is None or ensemble is None else ensemble_url,
        timeout_s=timeout_s,
        top_m_amsl=top,
        elevation_m=plan.site.elevation_m,
        transport=transport,
        models=models,
        ensemble=ensemble,
    )
    return [(h.time, h.wind) for h in fetched]


def check_hours(hours: Sequence[tuple[datetime, Wind]]) -> None:
    if not hours:
        raise PlanError.single("hours", "no hour to assess: give hours or a date")
    if len(hours) > MAX_HOURS:
        raise PlanError.single("hours", f"{len(hours)} hours: at most {MAX_HOURS} in one window")
    seen: set[datetime] = set()
    for i, (when, _wind) in enumerate(hours):
        if when in seen:
            raise PlanError.single(f"hours.{i}.time", f"{when.isoformat()} is given twice")
        seen.add(when)


def hour_plan(
    plan: Plan,
    when: datetime,
    wind: Wind,
    surface_ms: float | None,
    weather: Weather | None = None,
) -> Plan:
    """The plan as it would be flown at ``when`` with ``wind`` (and the hour's sky)."""
    flight: dict[str, Any] = {"launch_time": when}
    if surface_ms is not None:
        flight["surface_wind_ms"] = min(surface_ms, PLAN_SURFACE_WIND_MAX_MS)
    data = plan.model_dump()
    data["wind"] = wind.model_dump()
    data["flight"].update(flight)
    if weather is not None and plan.weather is None:
        data["weather"] = weather.model_dump()
    return Plan.model_validate(data)


def surface_wind(plan: Plan, wind: Wind) -> SurfaceWind:
    """The hour's surface wind: the lowest level near the ground, else the plan's own."""
    to_m = ALTITUDE_TO_M[wind.altitude_unit]
    lowest = min(wind.levels, key=lambda lv: lv.altitude)
    agl = lowest.altitude * to_m - plan.site.elevation_m
    speed_ms: float | None = None
    source = "none"
    level_agl: float | None = None
    if agl <= SURFACE_LEVEL_MAX_M_AGL:
        speed_ms = lowest.speed * SPEED_TO_MS[wind.speed_unit]
        source, level_agl = "profile", agl
    elif plan.flight.surface_wind_ms is not None:
        speed_ms, source = plan.flight.surface_wind_ms, "plan"
    mph = None if speed_ms is None else speed_ms / MPH_MS
    return SurfaceWind(
        speed_ms=speed_ms,
        speed_mph=mph,
        limit_mph=SURFACE_WIND_LIMIT_MPH,
        within_limit=None if mph is None else mph <= SURFACE_WIND_LIMIT_MPH,
        level_m_agl=level_agl,
        source=source,  # type: ignore[arg-type]
    )


def members_over_limit(plan: Plan, wind: Wind) -> list[tuple[str, float]]:
    """The wind members whose own surface level (within ``SURFACE_LEVEL_MAX_M_AGL`` of the
    site) is over the 20 mph limit: ``(label, mph)``; none without members."""
    out = []
    to_m, to_ms = ALTITUDE_TO_M[wind.altitude_unit], SPEED_TO_MS[wind.speed_unit]
    for member in wind.members or []:
        lowest = min(member.levels, key=lambda lv: lv.altitude)
        if lowest.altitude * to_m - plan.site.elevation_m > SURFACE_LEVEL_MAX_M_AGL:
            continue
        mph = lowest.speed * to_ms / MPH_MS
        if mph > SURFACE_WIND_LIMIT_MPH:
            out.append((member.label, mph))
    return out


def assess_hour(
    plan: Plan,
    when: datetime,
    wind: Wind,
    *,
    motors: MotorLookup | None = None,
    weather: Weather | None = None,
    green_zone: bool = True,
) -> WindowHour:
    """One hour of the window (the unit of work the web runs on its runner); ``weather``
    is the hour's forecast sky, used when the plan has no weather block.

    The hour is the assess service's :func:`~app.services.assess.evaluate` (the same
    decision as the day's assessment) without writing its zones as GeoJSON: only the green
    zone, which the window shows, and not even that with ``green_zone=False`` (the season,
    which keeps the status, the causes and the mean landing)."""
    surface = surface_wind(plan, wind)
    try:
        done = assess_service.evaluate(
            hour_plan(plan, when, wind, surface.speed_ms, weather), motors=motors
        )
    except PlanError as exc:
        raise PlanError(
            [FieldError(e.field, f"{when:%Y-%m-%d %H:%MZ}: {e.message}") for e in exc.errors]
        ) from exc
    findings = done.findings_out()
    warnings = list(done.warnings)
    drift = done.drift_run.answer if done.drift_run is not None else None
    if surface.speed_ms is not None and surface.speed_ms > PLAN_SURFACE_WIND_MAX_MS:
        warnings.append(
            f"surface wind {surface.speed_ms:.1f} m/s is above the plan's bound of "
            f"{PLAN_SURFACE_WIND_MAX_MS:g} m/s for flight.surface_wind_ms: the hour was "
            f"assessed with {PLAN_SURFACE_WIND_MAX_MS:g} m/s (it is no go on the surface wind)"
        )
    status = done.decision.status
    # The assess decision has its own 20 mph finding (on the hour's gust when the sky has
    # one, issue 19); this one is for a decision that does not.
    said = any(f.rule == "surface_wind" and f.severity == "no_go" for f in findings)
    if surface.within_limit is False:
        status = "no_go"
    if surface.within_limit is False and not said:
        findings.append(
            FindingOut(
                rule="surface_wind",
                zone=None,
                feature=None,
                severity="no_go",
                probability=None,
                message=(
                    f"surface wind {surface.speed_mph:.1f} mph is above the "
                    f"{SURFACE_WIND_LIMIT_MPH:g} mph limit"
                ),
            )
        )
    elif surface.within_limit is None:
        warnings.append(
            "surface wind unknown: the profile has no level near the ground and the plan "
            "gives no flight.surface_wind_ms; check it against the 20 mph limit by hand"
        )
    members_over = members_over_limit(plan, wind) if surface.within_limit else []
    if members_over:
        worst_label, worst_mph = max(members_over, key=lambda m: m[1])
        count = len(wind.members or [])
        findings.append(
            FindingOut(
                rule="surface_wind_members",
                zone=None,
                feature=None,
                severity="judgement",
                probability=len(members_over) / max(count, 1),
                message=(
                    f"surface wind within the {SURFACE_WIND_LIMIT_MPH:g} mph limit, but "
                    f"{len(members_over)} of {count} wind members are over it (up to "
                    f"{worst_mph:.1f} mph, {worst_label}): RSO judgement"
                ),
            )
        )
        if status == "go":
            status = "judgement"
    return WindowHour(
        time=when,
        status=status,
        assess_status=done.decision.status,
        surface_wind=surface,
        mean_landing=drift.mean_landing if drift is not None else None,
        green=done.green_out() if green_zone else None,
        findings=findings,
        wind_source=wind.source,
        wind_valid_from=wind.valid_from,
        wind_valid_to=wind.valid_to,
        warnings=warnings,
        sky=done.sky.sky.weather if done.sky.sky is not None else None,
        member_groups=member_groups(drift),
        member_spread_m=drift.member_spread_m if drift is not None else None,
    )


def member_groups(drift: DriftAnswer | None) -> list[MemberGroup] | None:
    """Each model's (a member's ``group``, else its label) share, mean landing and the
    spread of its members' means about it; None without members."""
    if drift is None or drift.members is None:
        return None
    order: dict[str, list[int]] = {}
    groups = [m.group or m.label for m in drift.members]
    for i, name in enumerate(groups):
        order.setdefault(name, []).append(i)
    out = []
    for name, index in order.items():
        drawn = [drift.members[i] for i in index if drift.members[i].mean_landing is not None]
        share = sum(m.share for m in drawn)
        mean = None
        spread = 0.0
        if drawn and share > 0:
            e = sum(m.share * m.mean_landing.east_m for m in drawn if m.mean_landing) / share
            n = sum(m.share * m.mean_landing.north_m for m in drawn if m.mean_landing) / share
            mean = _landing(e, n)
            var = sum(
                m.share * ((m.mean_landing.east_m - e) ** 2 + (m.mean_landing.north_m - n) ** 2)
                for m in drawn
                if m.mean_landing
            )
            spread = (var / share) ** 0.5 if len(drawn) > 1 else 0.0
        out.append(
            MemberGroup(
                group=name, members=len(index), share=share, mean_landing=mean, spread_m=spread
            )
        )
    return out


def _landing(east: float, north: float) -> Landing:
    return Landing(
        east_m=east,
        north_m=north,
        range_m=math.hypot(east, north),
        bearing_deg=math.degrees(math.atan2(east, north)) % 360.0,
    )


def combine(plan: Plan, hours: list[WindowHour]) -> WindowAnswer:
    site = SiteOut(
        name=plan.site.name, lat=plan.site.lat, lon=plan.site.lon, elevation_m=plan.site.elevation_m
    )
    go = [h.time for h in hours if h.status == "go"]
    return WindowAnswer(
        site=site,
        surface_wind_limit_mph=SURFACE_WIND_LIMIT_MPH,
        hours=hours,
        go_hours=go,
        summary=summary_text(hours),
    )


def summary_text(hours: Sequence[WindowHour]) -> str:
    counts = {s: sum(h.status == s for h in hours) for s in ("go", "judgement", "no_go")}
    go = [h.time for h in hours if h.status == "go"]
    text = (
        f"{len(hours)} hours: {counts['go']} go, {counts['judgement']} RSO judgement, "
        f"{counts['no_go']} no go"
    )
    if go:
        text += f"; go hours {', '.join(f'{t:%H:%M}' for t in go)} UTC"
    return text


def summary(answer: WindowAnswer) -> str:
    """A few lines for the CLI: one per hour."""
    lines = [answer.summary]
    for h in answer.hours:
        wind = "?" if h.surface_wind.speed_mph is None else f"{h.surface_wind.speed_mph:.1f} mph"
        landing = (
            "-"
            if h.mean_landing is None
            else f"{h.mean_landing.range_m:.0f} m at {h.mean_landing.bearing_deg:.0f} deg"
        )
        lines.append(
            f"{h.time:%Y-%m-%d %H:%MZ}  {h.status:9}  surface {wind:>9}  landing {landing}"
        )
    return "\n".join(lines)
