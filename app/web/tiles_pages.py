"""Preparing the offline map (docs/launch-day.md, "Preparing the tiles at home").

- ``POST /api/v1/tiles/prepare`` (a write): 202 and the job (poll GET /api/v1/jobs/{id}).
- ``GET /tiles/prepare?assessment=ID`` (or ``?plan=ID``, ``?bounds=W,S,E,N``): the page
  that says what will be fetched (area, zooms, count, source, time at the polite rate);
  ``POST /tiles/prepare`` starts it and opens ``GET /tiles/jobs/{id}``, the job's page with
  its progress bar (static/job_progress.js polls the job), and its cancel button.
"""

from __future__ import annotations

from typing import Any
from urllib.parse import urlsplit

from fastapi import APIRouter, Request, Response
from fastapi.responses import HTMLResponse, RedirectResponse
from starlette.concurrency import run_in_threadpool

from app.config import Settings
from app.errors import FieldError, NotFound, PlanError
from app.schemas.season import JobOut
from app.schemas.tiles import MAX_ZOOM, TilesPrepareRequest
from app.services import tiles as tiles_service
from app.services.tiles_area import DEFAULT_MARGIN_M, Target, target_for
from app.store import Store
from app.units import FT
from app.web.api.season import job_out
from app.web.auth import ApiWrite, page_form, render_form_page
from app.web.deps import SettingsDep, StoreDep
from app.web.job_pages import cancel_and_return
from app.web.tile_jobs import TileJobs

router = APIRouter()


def _jobs(request: Request) -> TileJobs:
    jobs: TileJobs = request.app.state.tile_jobs
    return jobs


@router.post("/api/v1/tiles/prepare", status_code=202, dependencies=[ApiWrite], tags=["tiles"])
async def prepare_tiles(
    body: TilesPrepareRequest, request: Request, store: StoreDep, settings: SettingsDep
) -> JobOut:
    """Fetch the tiles over an assessment's zones from RSO_TILE_URL into the offline map,
    as a job: 202 with the job (its progress in tiles at GET /api/v1/jobs/{id})."""
    target = await run_in_threadpool(
        lambda: target_for(
            store,
            settings.tile_max_count,
            assessment_id=body.assessment_id,
            plan_id=body.plan_id,
            bounds=body.bounds,
            minzoom=body.minzoom,
            maxzoom=body.maxzoom,
            margin_m=body.margin_m,
        )
    )
    job_id = await run_in_threadpool(_jobs(request).start, store, target)
    row = store.get_job(job_id)
    assert row is not None
    return job_out(row)


# -- the pages ------------------------------------------------------------------------------


def _source(settings: Settings) -> dict[str, Any]:
    """The tile server as the page shows it: its host only (a URL may carry a key)."""
    url = settings.tile_url
    host = urlsplit(url).netloc if url else None
    return {
        "host": host,
        "attribution": settings.tile_attribution,
        "rate": settings.tile_rate,
        "cap": settings.tile_max_count,
    }


def _int_field(form: Any, name: str) -> int | None:
    text = str(form.get(name) or "").strip()
    if not text:
        return None
    if not text.isdigit():
        raise PlanError.single(name, f"{text!r}: a whole zoom from 0 to {MAX_ZOOM}")
    return int(text)


# The page's margin is typed in its unit (``margin`` with the hidden ``length_unit``: ft on
# a US page); ``margin_m`` (a link's query, a script) is metres.
LENGTH_UNITS = {"ft": FT, "m": 1.0}
MAX_MARGIN_M = 100_000.0  # tiles_area's bound


def _margin(form: Any) -> float:
    typed = str(form.get("margin") or "").strip()
    field, unit = "margin", str(form.get("length_unit") or "m")
    if not typed:
        typed, field, unit = str(form.get("margin_m") or "").strip(), "margin_m", "m"
    if not typed:
        return DEFAULT_MARGIN_M
    if unit not in LENGTH_UNITS:
        raise PlanError.single("length_unit", f"{unit!r}: ft or m")
    try:
        value = float(typed.replace(",", ""))
    except ValueError:
        raise PlanError.single(field, f"{typed!r}: a distance in {unit}") from None
    margin_m = value * LENGTH_UNITS[unit]
    if not 0.0 <= margin_m <= MAX_MARGIN_M:
        most = MAX_MARGIN_M / LENGTH_UNITS[unit]
        raise PlanError.single(field, f"{typed} {unit}: between 0 and {most:,.0f} {unit}")
    return margin_m


def _bounds(text: str | None) -> list[float] | None:
    if not text:
        return None
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise PlanError.single("bounds", f"{text!r}: west,south,east,north in degrees") from None


# The service names the API's fields; the page says where the area comes from.
_NO_AREA = (
    "no flight chosen: open this page from a saved plan (its Prepare offline map button), "
    "the map then covers that plan's latest zones"
)


def _target_from(settings: Settings, store: Store, values: Any) -> Target:
    if not any(values.get(k) for k in ("assessment", "plan", "bounds")):
        raise PlanError.single("plan", _NO_AREA)
    return target_for(
        store,
        settings.tile_max_count,
        assessment_id=str(values.get("assessment") or "") or None,
        plan_id=str(values.get("plan") or "") or None,
        bounds=_bounds(str(values.get("bounds") or "") or None),
        minzoom=_int_field(values, "minzoom"),
        maxzoom=_int_field(values, "maxzoom"),
        margin_m=_margin(values),
    )


def _page(
    request: Request,
    settings: Settings,
    values: Any,
    target: Target | None,
    errors: list[FieldError],
    status: int = 200,
) -> HTMLResponse:
    origin = {k: str(values.get(k) or "") for k in ("assessment", "plan", "bounds")}
    context = {
        "origin": origin,
        "form": {
            k: str(values.get(k) or "")
            for k in ("minzoom", "maxzoom", "margin", "margin_m", "length_unit")
        },
        "default_margin_m": DEFAULT_MARGIN_M,
        "target": target,
        "seconds": None if target is None else target.tile_set.count / settings.tile_rate,
        "source": _source(settings),
        "current": tiles_service.current_info(settings.db_path),
        "running": _jobs(request).running(),
        "errors": errors,
        "active": "plans",
    }
    return render_form_page(request, "tiles_prepare.html", context, status)


@router.get("/tiles/prepare", response_class=HTMLResponse, include_in_schema=False)
def prepare_page(request: Request, store: StoreDep, settings: SettingsDep) -> Response:
    values = request.query_params
    try:
        target = _target_from(settings, store, values)
    except PlanError as exc:
        return _page(request, settings, values, None, exc.errors, 422)
    return _page(request, settings, values, target, [])


@router.post("/tiles/prepare", response_class=HTMLResponse, include_in_schema=False)
async def prepare_submit(request: Request, store: StoreDep, settings: SettingsDep) -> Response:
    form = await page_form(request)
    target: Target | None = None
    try:
        target = await run_in_threadpool(_target_from, settings, store, form)
        job_id = await run_in_threadpool(_jobs(request).start, store, target)
    except PlanError as exc:
        return _page(request, settings, form, target, exc.errors, 422)
    return RedirectResponse(f"/tiles/jobs/{job_id}", 303)


@router.get("/tiles/jobs/{job_id}", response_class=HTMLResponse, include_in_schema=False)
def tiles_job_page(request: Request, job_id: str, store: StoreDep) -> Response:
    row = store.get_job(job_id)
    if row is None or row.kind != "tiles":
        raise NotFound(f"no offline-map job {job_id}")
    context = {"job": row, "active": "plans"}
    return render_form_page(request, "tiles_job.html", context)


@router.post("/tiles/jobs/{job_id}/cancel", response_class=HTMLResponse, include_in_schema=False)
async def tiles_job_cancel(request: Request, job_id: str, store: StoreDep) -> Response:
    return await cancel_and_return(request, store, job_id, f"/tiles/jobs/{job_id}")
