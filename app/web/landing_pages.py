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
from app.quantities import Units
from app.schemas.landings import ErrorProfileIn, LandingIn
from app.services import calibration as calibration_service
from app.services import error_profiles
from app.services import landings as landings_service
from app.services import plans as service
from app.store import Store
from app.units import FT
from app.web import unitsys
from app.web.auth import page_form, render_form_page
from app.web.deps import SettingsDep, StoreDep
from app.web.plan_pages import form_text, render_plan_page
from app.web.respond import respond

router = APIRouter(tags=["pages"])

PROFILE_FIELDS = (
    "name",
    "k_random",
    "k_variability",
    "correlation_length",
    "length_unit",
    "site",
    "from",
    "to",
)
# The save-profile form's correlation length is typed in the page's unit (its hidden
# length_unit says which: the page may have switched systems since the form was drawn);
# the profile keeps metres. A post with correlation_length_m (a script) is in metres.
LENGTH_UNITS = {"ft": FT, "m": 1.0}
MAX_CORRELATION_LENGTH_M = 100_000.0  # ErrorProfileIn's bound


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
    keys = ("lat", "lon", "east", "north", "length_unit", "source", "supersedes", "landing_note")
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
            body: dict[str, Any] = {k: _number_or_text(echo[k]) for k in ("lat", "lon") if echo[k]}
            for name in ("east", "north"):
                # typed in the form's unit (ft on a US page), or a script's metres
                metres = typed_length_m(
                    name, echo[name], echo["length_unit"], form_text(form, f"{name}_m"), signed=True
                )
                if metres is not None:
                    body[f"{name}_m"] = metres
            body |= {"source": echo["source"] or "observed", "note": echo["landing_note"]}
            if echo["supersedes"]:
                body["supersedes"] = echo["supersedes"]
            landing = validate(LandingIn, body)
            await run_in_threadpool(landings_service.record_landing, store, assessment_id, landing)
    except PlanError as exc:
        errors = [_in_form_words(e) for e in exc.errors]
        return render_plan_page(request, store, row.plan_id, errors, 422, echo)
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
        "form": form if form is not None else _prefilled(data, query, units),
    }
    page = partial(render_form_page, request, "calibration.html", context, status)
    return respond(request, data, page, twin="/api/v1/calibration")


def _prefilled(data: dict[str, Any], query: dict[str, str], units: Units) -> dict[str, str]:
    """The save-profile form's values: the fitted factors, the defaults for the ones the
    flights could not identify (the length in the page's unit), and the page's filter."""
    fit = data.get("fit") or {}

    def value(key: str, default: float, scale: float = 1.0) -> str:
        found = fit.get(key)
        if isinstance(found, int | float):
            return f"{found / scale:.4g}"
        return f"{default / scale:.4g}"

    unit = units.height_unit
    return {
        "name": "",
        "k_random": value("k_random", 1.0),
        "k_variability": value("k_variability", 1.0),
        "correlation_length": value("correlation_length_m", 1_000.0, LENGTH_UNITS[unit]),
        "length_unit": unit,
        **{k: query.get(k, "") for k in ("site", "from", "to")},
    }


@router.get("/calibration", response_class=HTMLResponse)
def calibration_page(request: Request, store: StoreDep) -> Response:
    """The reliability diagram and each flight's miss (GET /api/v1/calibration's data), the
    saved error profiles and a form that saves the fit as one."""
    return _calibration_page(request, store, dict(request.query_params))


def _correlation_length_m(echo: dict[str, str], metres: str) -> float | None:
    """The save-profile form's correlation length in metres (see :func:`typed_length_m`)."""
    return typed_length_m(
        "correlation_length", echo["correlation_length"], echo["length_unit"], metres
    )


def typed_length_m(
    field: str, text: str, unit: str, metres: str = "", *, signed: bool = False
) -> float | None:
    """A length typed on a page, in metres: ``text`` in the form's ``unit`` (ft or m, its
    hidden length_unit), else ``metres`` as a script posts it (field ``<field>_m``); None
    when neither is given. A bad value names the field in the unit it was typed in;
    ``signed`` takes any finite length (east/north of the pad), else more than 0 and at
    most :data:`MAX_CORRELATION_LENGTH_M`."""
    unit = unit or "m"
    if not text:
        if not metres:
            return None
        text, unit, field = metres, "m", f"{field}_m"
    if unit not in LENGTH_UNITS:
        _fail("length_unit", f"{unit!r}: ft or m")
    if not _is_number(text):
        _fail(field, f"{text!r}: a length in {unit}")
    length_m = float(text.replace(",", "")) * LENGTH_UNITS[unit]
    if not signed and not 0 < length_m <= MAX_CORRELATION_LENGTH_M:
        most = MAX_CORRELATION_LENGTH_M / LENGTH_UNITS[unit]
        _fail(field, f"{text} {unit}: more than 0 and at most {most:,.0f} {unit}")
    return length_m


def _in_form_words(error: FieldError) -> FieldError:
    """The landing's east_m/north_m named as the form's fields (east, north)."""
    if error.field in ("east_m", "north_m"):
        return FieldError(error.field[:-2], error.message)
    return error


def _is_number(text: str) -> bool:
    try:
        value = float(text.replace(",", ""))
    except ValueError:
        return False
    return value == value and abs(value) != float("inf")


def _fail(field: str, message: str) -> None:
    raise PlanError.single(field, message)


@router.post("/calibration/profiles", response_class=HTMLResponse)
async def save_profile_form(request: Request, store: StoreDep) -> Response:
    """The calibration page's form: save the flights' fit (the factors as shown, or as the
    RSO typed them) as a named error profile, then show it in the list."""
    form = await page_form(request)
    echo = {k: form_text(form, k) for k in PROFILE_FIELDS}
    query = {k: echo[k] for k in ("site", "from", "to") if echo[k]}
    body: dict[str, Any] = {
        k: v for k, v in echo.items() if v and k not in ("correlation_length", "length_unit")
    }
    for key in ("k_random", "k_variability"):
        if key in body:
            body[key] = _number_or_text(body[key])
    try:
        length_m = _correlation_length_m(echo, form_text(form, "correlation_length_m"))
        if length_m is not None:
            body["correlation_length_m"] = length_m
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
