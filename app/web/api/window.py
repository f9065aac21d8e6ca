"""POST /api/v1/window (docs/api.md): the decision and green zone for each hour of a day."""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from datetime import date, datetime
from functools import partial
from typing import Any, TypeVar

import httpx
from fastapi import APIRouter, Request
from starlette.concurrency import run_in_threadpool

from app.config import Settings
from app.errors import PlanError
from app.schemas.plan import Plan, Weather, Wind
from app.schemas.window import WindowAnswer, WindowHour, WindowRequest
from app.services import window as service
from app.services.ballistic import MotorLookup
from app.web.api.wind import UNREACHABLE, TransportDep
from app.web.deps import RunnerDep, SettingsDep, check_sample_cap, motor_lookup, profiled
from app.web.runner import ClientRunner

router = APIRouter(prefix="/api/v1", tags=["window"])
T = TypeVar("T")


@router.post("/window", response_model=WindowAnswer, responses=UNREACHABLE)
async def launch_window(
    body: WindowRequest,
    request: Request,
    settings: SettingsDep,
    runner: RunnerDep,
    transport: TransportDep,
) -> WindowAnswer:
    """The plan with ``hours`` ([{time, wind}], as /wind/forecast answers) or a ``date``
    (the site's forecast is fetched): per hour the status, green zone, mean landing point
    and the surface wind against the 20 mph limit."""
    plan = profiled(request, body.plan())
    check_sample_cap(plan, settings)
    hours = await window_hours(body, plan, settings, transport)
    service.check_hours(hours)
    if body.hours is None:
        skies = await sky_hours(plan, body.date, settings, transport)
    else:  # hours given with their own sky (an archive line's weather)
        skies = {h.time: h.weather for h in body.hours if h.weather is not None}
    results = await assess_hours(runner, plan, hours, motor_lookup(request, plan), skies)
    return service.combine(plan, results)


async def assess_hours(
    runner: ClientRunner,
    plan: Plan,
    hours: list[tuple[datetime, Wind]],
    motors: MotorLookup | None,
    skies: dict[datetime, Weather] | None = None,
) -> list[WindowHour]:
    """One runner job per hour, as many at once as the runner has workers: each job stays
    inside the request timeout, and other users' runs interleave with a long window.
    ``motors`` looks up an uploaded motor (``motor.motor_id``): ``deps.motor_lookup``."""
    slots = asyncio.Semaphore(max(1, runner.workers))

    async def one(when: datetime, wind: Wind) -> WindowHour:
        async with slots:
            weather = (skies or {}).get(when)
            return await runner.run(
                service.assess_hour, plan, when, wind, motors=motors, weather=weather
            )

    return list(await asyncio.gather(*(one(when, wind) for when, wind in hours)))


async def window_hours(
    body: WindowRequest, plan: Plan, settings: Settings, transport: httpx.BaseTransport | None
) -> list[tuple[datetime, Wind]]:
    """The hours given, or the forecast of the day fetched for the site."""
    if body.hours is not None and body.date is not None:
        raise PlanError.single("date", "give hours or a date, not both")
    if body.hours is not None:
        if body.models is not None or body.ensemble is not None:
            field = "models" if body.models is not None else "ensemble"
            raise PlanError.single(field, "only with a date (the hours given carry their wind)")
        return [(h.time, h.wind) for h in body.hours]
    if body.date is None:
        raise PlanError.single(
            "hours", "give hours ([{time, wind}] as /api/v1/wind/forecast answers) or a date"
        )
    return await forecast_hours(
        plan, body.date, settings, transport, models=body.models, ensemble=body.ensemble
    )


async def forecast_hours(
    plan: Plan,
    day: date,
    settings: Settings,
    transport: httpx.BaseTransport | None,
    *,
    models: list[str] | None = None,
    ensemble: str | None = None,
) -> list[tuple[datetime, Wind]]:
    """The site's forecast of ``day`` from ``settings.forecast_url`` (off the event loop);
    ``models`` or ``ensemble`` (``settings.ensemble_url``) give each hour members."""
    extra = {"models": models, "ensemble": ensemble, "ensemble_url": settings.ensemble_url}
    return await _fetched(service.forecast_hours, plan, day, settings, transport, **extra)


async def sky_hours(
    plan: Plan, day: date | None, settings: Settings, transport: httpx.BaseTransport | None
) -> dict[datetime, Weather]:
    """The site's forecast sky per hour of ``day`` (issue 19; {} when the plan has its own
    weather block or no day is given), off the event loop."""
    if day is None:
        return {}
    return await _fetched(service.sky_hours, plan, day, settings, transport)


async def _fetched(
    fetch: Callable[..., T],
    plan: Plan,
    day: date,
    settings: Settings,
    transport: httpx.BaseTransport | None,
    **extra: Any,
) -> T:
    """``fetch(plan, day, ...)`` (a forecast reader of app/services/window) with the
    forecast service's address and timeout, off the event loop."""
    call = partial(
        fetch,
        plan,
        day,
        base_url=settings.forecast_url,
        timeout_s=settings.forecast_timeout_s,
        transport=transport,
        **extra,
    )
    return await run_in_threadpool(call)
