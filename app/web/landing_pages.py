"""Pages of issue 13: the plan page's landing form (on any of the plan's assessments) and
the calibration page with its save-profile form (docs/landings-and-calibration.md).

The forms carry the page's CSRF token and, with a token configured, need a login
(app/web/auth.py); a bad field is a 422 page naming it in the form's words.
"""

from __future__ import annotations

from functools import partial
from typing import Any

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.datastructures import UploadFile

from app import plots
from app.errors import FieldError, PlanError, validate
from app.schemas.landings import ErrorProfileIn, LandingIn
from app.services import calibration as calibration_service
from app.services import error_profiles
from app.services import landings as landings_service
from app.services import plans as service
from app.store import Store
from app.web import unitsys
from app.web.auth import page_form, render_form_page
from app.web.deps import SettingsDep, StoreDep
from app.web.plan_pages import form_text, render_plan_page
from app.web.respond import respond

router = APIRouter(tags=["pages"])

PROFILE_FIELDS = ("name", "k_random", "k_variability", "correlation_length_m", "site", "from", "to")


def _number_or_text(text: str) -> float | str:
    """A typed number as a float; anything else as typed, so the error names the field."""
    try:
        return float(text)
    except ValueError:
        return text


@router.post("/assessments/{assessment_id}/landing", response_class=HTMLResponse)
async def landing_form(
    assessment_id: str, request: Request, store: StoreDep, settings: SettingsDep
) -> Response:
    """The plan page's landing form: a GPS file, or lat/lon, or east/north (issue 13)."""
    form = await page_form(request)
    row = await run_in_threadpool(service.require_assessment, store, assessment_id)
    keys = ("lat", "lon", "east_m", "north_m", "source", "supersedes", "landing_note")
    echo = {k: form_text(form, k) for k in keys} | {"landing_on": assessment_id}
    upload = form.get("file")
    try:
        if isinstance(upload, UploadFile) and upload.filename:
            from app.web.api.wind import read_upload

            text = await read_upload(upload, settings.max_upload_bytes, "a GPS track file")
            await run_in_threadpool(
                landings_service.record_landing_file,
                store,
                assessment_id,
                text,
                upload.filename,
                echo["source"] or "gps",
                echo["landing_note"],
                echo["supersedes"] or None,
            )
        else:
            body: dict[str, Any] = {
                k: _number_or_text(echo[k]) for k in ("lat", "lon", "east_m", "north_m") if echo[k]
            }
            body |= {"source": echo["source"] or "observed", "note": echo["landing_note"]}
            if echo["supersedes"]:
                body["supersedes"] = echo["supersedes"]
            landing = validate(LandingIn, body)
            await run_in_threadpool(landings_service.record_landing, store, assessment_id, landing)
    except PlanError as exc:
        return render_plan_page(request, store, row.plan_id, exc.errors, 422, echo)
    return RedirectResponse(f"/plans/{row.plan_id}#landings", 303)


# -- calibration over flights (issue 13) -------------------------------------------------


def _calibration_page(
    request: Request,
    store: Store,
    query: dict[str, str],
    errors: list[FieldError] | None = None,
    status: int = 200,
    form: dict[str, str] | None = None,
) -> Response:
    start = calibration_service.parse_moment(query.get("from"), "from")
    end = calibration_service.parse_moment(query.get("to"), "to", end_of_day=True)
    result = calibration_service.calibration(store, query.get("site") or None, start, end)
    data = result.model_dump(mode="json", by_alias=True)
    units = unitsys.for_request(request)  # the figures speak the page's units
    figures = {
        "reliability": plots.reliability_figure(result),
        "site": plots.landings_site_figure(result, units),
        "misses": plots.misses_figure(result, units),
    }
    profiles = [error_profiles.profile_out(p).model_dump() for p in store.list_error_profiles()]
    context = {
        "active": "plans",
        "calibration": data,
        "figures": figures,
        "query": query,
        "profiles": profiles,
        "errors": errors or [],
        "form": form if form is not None else _prefilled(data, query),
    }
    page = partial(render_form_page, request, "calibration.html", context, status)
    return respond(request, data, page, twin="/api/v1/calibration")


def _prefilled(data: dict[str, Any], query: dict[str, str]) -> dict[str, str]:
    """The save-profile form's values: the fitted factors, the defaults for the ones the
    flights could not identify, and the page's filter."""
    fit = data.get("fit") or {}

    def value(key: str, default: float) -> str:
        found = fit.get(key)
        return f"{found:.4g}" if isinstance(found, int | float) else f"{default:g}"

    return {
        "name": "",
        "k_random": value("k_random", 1.0),
        "k_variability": value("k_variability", 1.0),
        "correlation_length_m": value("correlation_length_m", 1_000.0),
        **{k: query.get(k, "") for k in ("site", "from", "to")},
    }


@router.get("/calibration", response_class=HTMLResponse)
def calibration_page(request: Request, store: StoreDep) -> Response:
    """The reliability diagram and each flight's miss (GET /api/v1/calibration's data), the
    saved error profiles and a form that saves the fit as one."""
    return _calibration_page(request, store, dict(request.query_params))


@router.post("/calibration/profiles", response_class=HTMLResponse)
async def save_profile_form(request: Request, store: StoreDep) -> Response:
    """The calibration page's form: save the flights' fit (the factors as shown, or as the
    RSO typed them) as a named error profile, then show it in the list."""
    form = await page_form(request)
    echo = {k: form_text(form, k) for k in PROFILE_FIELDS}
    query = {k: echo[k] for k in ("site", "from", "to") if echo[k]}
    body: dict[str, Any] = {k: v for k, v in echo.items() if v}
    for key in ("k_random", "k_variability", "correlation_length_m"):
        if key in body:
            body[key] = _number_or_text(body[key])
    try:
        profile = validate(ErrorProfileIn, body)
        await run_in_threadpool(
            error_profiles.save_profile,
            store,
            profile.name,
            profile.site,
            profile.date_from,
            profile.date_to,
            profile.factors(),
        )
    except PlanError as exc:
        return _calibration_page(request, store, query, exc.errors, 422, echo)
    target = "/calibration"
    if query:
        from urllib.parse import urlencode

        target += "?" + urlencode(query)
    return RedirectResponse(f"{target}#profiles", 303)
