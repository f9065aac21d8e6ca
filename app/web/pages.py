"""HTML pages (Jinja). Every page has a JSON twin built by the same function.

- ``GET /``: the plan form, filled with the built-in example; JSON twin (``Accept:
  application/json`` or ``/index.json``): that plan.
- ``POST /assess``: the form -> the results page; JSON twin ``POST /assess.json`` (or
  ``Accept: application/json``): exactly the answer of ``POST /api/v1/assess`` for the plan.
- ``POST /assess/zones.geojson`` and ``/assess/zones.kml``: the zones of the plan the results
  page shows (its plan travels in a hidden field), for GIS and Google Earth.
- ``POST /assess/map``: the opt-in map view, the one page allowed to fetch map tiles; JSON
  twin (``Accept``): the assess answer.
- ``POST /edit``: the form refilled from a plan (the results page's "Change this plan");
  JSON twin (``Accept``): that plan.
"""

from __future__ import annotations

import asyncio
import functools
import logging
from typing import Any

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from starlette.datastructures import FormData, UploadFile

from app import jsonsafe
from app.errors import FieldError, PlanError, error_body, validate
from app.examples import example_plan
from app.paths import plotly_js, static_dir
from app.schemas.plan import Plan
from app.services import assess as assess_service
from app.services import ork as ork_service
from app.services import tiles as tiles_service
from app.services import wind as wind_service
from app.web import forms, unitsys
from app.web.api.assess import zones_response, zones_text
from app.web.auth import page_form, render_form_page
from app.web.deps import RunnerDep, SettingsDep, check_sample_cap, motor_lookup, profiled
from app.web.middleware import CONTENT_SECURITY_POLICY
from app.web.respond import respond, wants_json
from app.web.results import STATUS_WORDS, Results, build_results
from app.web.runner import Busy, TimedOut
from app.web.templating import render
from app.web.vendor import maplibre_style, plotly_css

log = logging.getLogger("rso_planner")
router = APIRouter(tags=["pages"])

# The map view draws OpenStreetMap tiles: only that page may reach that one host, and only
# after the RSO asked for it. Its policy is the app's 'self'-only one (every other page keeps
# that) with the tile host added to images and connections.
TILE_HOST = "https://tile.openstreetmap.org"
MAP_PAGE_CSP = "; ".join(
    f"{directive} {TILE_HOST}" if directive.startswith(("img-src ", "connect-src ")) else directive
    for directive in CONTENT_SECURITY_POLICY.split("; ")
)


def render_plan_form(
    request: Request,
    state: forms.FormState,
    status_code: int = 200,
    example: dict[str, Any] | None = None,
) -> HTMLResponse:
    error_names = set(state.errors)
    context = {
        # the form speaks the system its numbers are typed in (its hidden ``form_units`` field)
        "u": unitsys.Units(forms.system_of(state.values)),
        "active": "form",
        "example": example,
        "form": state,
        "groups": {
            "site": forms.SITE,
            "rocket": forms.ROCKET,
            "flight": forms.FLIGHT,
            "motor": forms.MOTOR,
            "wind": forms.WIND_CHOICES,
            "atmosphere": forms.ATMOSPHERE,
            "simulation": forms.SIMULATION,
            "waiver": forms.WAIVER,
            "weather": forms.WEATHER,
            "shape": forms.SHAPE,
            "dispersion": forms.DISPERSION,
            "failures": forms.FAILURES,
        },
        "chute_ways": forms.CHUTE_WAYS,
        "shape_lengths": forms.SHAPE_LENGTHS,
        "wind_formats": wind_service.FORMATS,
        "speed_label": forms.SPEED_LABELS.get(state.value("wind_speed_unit"), "kt"),
        "label": forms.field_label,
        "extras_names": forms.extras_words(state.values),
        "extra_motor": forms.extras_of(state.values).get("motor") or {},
        "open_atmosphere": any(n.startswith("atm_") for n in error_names),
        "open_simulation": any(n.startswith(("sim_", "zones_")) for n in error_names),
        "open_sky": any(n.startswith(("waiver_", "weather_")) for n in error_names)
        or any(state.value(f.name) for f in forms.WAIVER + forms.WEATHER if f.kind != "select"),
    }
    return render_form_page(request, "index.html", context, status_code)


@functools.cache
def _example_answer() -> dict[str, Any]:
    """The assess answer of the built-in example, computed once per process.

    The example is fixed and seeded, so its answer never changes; the first page shows it
    without waiting for a press of Assess. It runs outside the bounded simulation runner so
    that the form still opens while every simulation slot is busy.
    """
    answer = assess_service.run(Plan.model_validate(example_plan()))
    data: dict[str, Any] = answer.model_dump(mode="json")
    return data


async def _form_twin() -> dict[str, Any]:
    return {"plan": example_plan(), "answer": await asyncio.to_thread(_example_answer)}


@router.get("/", response_class=HTMLResponse, include_in_schema=False)
async def form_page(request: Request) -> Response:
    """The plan form, opened on the built-in example, with the example's own answer."""
    twin = await _form_twin()

    def page() -> Response:
        decision = twin["answer"]["decision"]
        words, meaning = STATUS_WORDS[decision["status"]]
        example = {"decision": decision, "words": words, "meaning": meaning}
        state = forms.form_from_plan(twin["plan"], unitsys.for_request(request).system)
        return render_plan_form(request, state, example=example)

    return respond(request, twin, page, twin="/index.json")


@router.get("/index.json", include_in_schema=False)
async def form_page_json(request: Request) -> Response:
    return await form_page(request)


UPLOADS = {"features_file": "features", "motor_file": "motor"}
UPLOAD_KINDS = {"features_file": "GeoJSON", "motor_file": "a RASP .eng motor"}


async def read_form(
    form: FormData,
) -> tuple[dict[str, str], dict[str, str], list[FieldError]]:
    """The typed values, the uploaded files' text by field, and upload errors."""
    values = {k: v for k, v in form.multi_items() if isinstance(v, str)}
    uploads: dict[str, str] = {}
    errors: list[FieldError] = []
    for name, plan_field in UPLOADS.items():
        upload = form.get(name)
        if not isinstance(upload, UploadFile) or not upload.filename:
            continue
        raw = await upload.read()
        if not raw:
            continue
        try:
            uploads[name] = jsonsafe.decode_upload(raw, plan_field, UPLOAD_KINDS[name])
        except PlanError as exc:
            errors.extend(exc.errors)
    return values, uploads, errors


class _Invalid(Exception):
    def __init__(self, state: forms.FormState, errors: list[FieldError]) -> None:
        self.state = state
        self.errors = errors


async def _plan_from_request(request: Request) -> tuple[Plan, dict[str, str]]:
    """The plan of a submitted form, or of a results page's hidden ``plan_json`` field."""
    # The page's CSRF token: no other web page can make this laptop compute.
    form = await page_form(request, login=False)
    text = form.get("plan_json")
    if isinstance(text, str):
        plan = plan_from_json_text(text)
        system = unitsys.for_request(request).system
        return plan, forms.form_from_plan(plan.model_dump(mode="json"), system).values
    values, uploads, upload_errors = await read_form(form)
    try:
        plan, _state = forms.plan_from_form(
            values, uploads.get("features_file"), uploads.get("motor_file")
        )
    except forms.FormInvalid as exc:
        errors = exc.errors + upload_errors
        state = forms.state_with_errors(values, exc.state.wind_rows, errors)
        raise _Invalid(state, errors) from exc
    if upload_errors:
        rows = forms.wind_rows_in(values)
        raise _Invalid(forms.state_with_errors(values, rows, upload_errors), upload_errors)
    return plan, values


def plan_from_json_text(text: str) -> Plan:
    """A plan from JSON text (the results page carries its plan this way)."""
    if not text.strip():
        raise PlanError.single("plan_json", "missing: submit the plan from the results page")
    return validate(Plan, jsonsafe.loads(text, "plan_json"))


def render_error_page(
    request: Request, status_code: int, title: str, message: str | list[FieldError]
) -> HTMLResponse:
    errors = message if isinstance(message, list) else []
    text = "The request cannot be answered:" if errors else message
    context = {"title": title, "message": text, "errors": errors, "status_code": status_code}
    return render(request, "error.html", context, status_code)


async def _results(
    request: Request, plan: Plan, settings: SettingsDep, runner: RunnerDep, with_map: bool = False
) -> Results:
    plan = profiled(request, plan)
    check_sample_cap(plan, settings)
    # The figures speak the page's unit system (the same choice as the page's, below).
    choice = (await request.form()).get("units")
    units = unitsys.chosen(request, settings.units, choice if isinstance(choice, str) else None)
    return await runner.run(
        build_results, plan, motor_lookup(request, plan), with_map=with_map, units=units
    )


async def _assess(request: Request, settings: SettingsDep, runner: RunnerDep) -> Response:
    values: dict[str, str] | None = None
    try:
        plan, values = await _plan_from_request(request)
        results = await _results(request, plan, settings, runner)
    except _Invalid as exc:
        state = exc.state
        return respond(
            request, error_body(exc.errors), lambda: render_plan_form(request, state, 422), 422
        )
    except PlanError as exc:
        errors = exc.errors
        if values is None:  # a hidden plan_json that is no plan: there is no form to mark
            return respond(
                request,
                error_body(errors),
                lambda: render_error_page(request, 422, "No plan to assess", errors),
                422,
            )
        marked = forms.state_for_plan_error(values, exc)
        return respond(
            request, error_body(errors), lambda: render_plan_form(request, marked, 422), 422
        )
    except Busy:
        if wants_json(request):
            raise
        return render_error_page(request, 503, "Busy", "The server is busy; try again in a moment.")
    except TimedOut as exc:
        if wants_json(request):
            raise
        return render_error_page(request, 504, "Too slow", f"{exc}. Try fewer samples.")
    # The unit system of the page (the answer stays SI): a switch just pressed on the
    # results page (its ``units`` field), else the browser's cookie, else RSO_UNITS.
    choice = (await request.form()).get("units")
    units = unitsys.chosen(request, settings.units, choice if isinstance(choice, str) else None)

    def page() -> Response:
        # render_form_page: the results page's Save form carries a CSRF token.
        context = {**results.context(), "u": units, "unit_systems": unitsys.SYSTEMS}
        # what the form itself says (a motor position typed with no thrust curve)
        context["warnings"] = [*forms.form_warnings(values, plan), *context["warnings"]]
        response = render_form_page(request, "results.html", context, 200)
        if choice in unitsys.SYSTEMS:
            unitsys.remember(response, units)
        return response

    return respond(request, results.answer, page, twin="/assess.json")


@router.post("/assess", response_class=HTMLResponse, include_in_schema=False)
async def assess_page(request: Request, settings: SettingsDep, runner: RunnerDep) -> Response:
    return await _assess(request, settings, runner)


@router.post("/assess.json", include_in_schema=False)
async def assess_page_json(request: Request, settings: SettingsDep, runner: RunnerDep) -> Response:
    return await _assess(request, settings, runner)


async def _plan_from_hidden_field(request: Request) -> Plan:
    """The plan a results page carries in its hidden ``plan_json`` field."""
    form = await page_form(request, login=False)
    text = form.get("plan_json")
    return plan_from_json_text(text if isinstance(text, str) else "")


_WIND_TEXT_FIELDS = {
    "text": "wind_text",
    "station": "wind_text_station",
    "format": "wind_text_format",
}


@router.post("/form/wind", response_class=HTMLResponse, include_in_schema=False)
async def form_read_wind(request: Request, runner: RunnerDep) -> Response:
    """Read a pasted (or uploaded, ``wind_file``) wind text (F214, FB, sounding, CSV, a
    JSON wind block with members) into the form's wind table; members ride unseen in
    ``plan_extras`` (docs/ensembles.md).

    The rest of the form comes back as typed; nothing is assessed. JSON twin (``Accept``):
    the ``wind`` block, as ``POST /api/v1/wind/parse`` answers.
    """
    form = await page_form(request, login=False)
    values, _uploads, _errors = await read_form(form)
    rows = forms.wind_rows_in(values)
    moment = forms.parse_time(values.get("flight_launch_time", ""))
    try:
        text = values.get("wind_text", "")
        upload = form.get("wind_file")
        if isinstance(upload, UploadFile) and upload.filename:
            raw = await upload.read()
            if raw:
                text = jsonsafe.decode_upload(raw, "text", "a wind file: F214, FB, CSV, JSON")
        wind = await runner.run(
            wind_service.parse,
            values.get("wind_text_format") or "f214",
            text,
            values.get("wind_text_station") or None,
            reference_date=moment.date() if moment else None,
        )
    except PlanError as exc:
        state = forms.state_with_errors(values, rows, [])
        for err in exc.errors:
            name = _WIND_TEXT_FIELDS.get(err.field.split(".")[0], "wind_text")
            state.add_error(name, err.message)
        return respond(
            request, error_body(exc.errors), lambda: render_plan_form(request, state, 422), 422
        )

    def page() -> Response:
        state = forms.with_wind(values, wind.model_dump(mode="json", exclude_none=True))
        state.notes = [f"Read {len(wind.levels)} levels into the table: check them, then Assess."]
        state.notes += list(getattr(wind, "notes", []) or [])
        return render_plan_form(request, state)

    return respond(request, wind.model_dump(mode="json"), page)


_ORK_FIELDS = {"file": "ork_file", "configuration": "ork_configuration"}


@router.post("/form/ork", response_class=HTMLResponse, include_in_schema=False)
async def form_read_ork(request: Request, settings: SettingsDep) -> Response:
    """Read an OpenRocket file into the form: every field the file gives is filled and
    marked, the notes listed; the rest of the form comes back as typed. Nothing is
    assessed or stored. JSON twin (``Accept``): the answer of ``POST /api/v1/ork/parse``."""
    form = await page_form(request, login=False)
    values, _uploads, _errors = await read_form(form)
    rows = forms.wind_rows_in(values)
    upload = form.get("ork_file")
    status = 422
    try:
        if not isinstance(upload, UploadFile) or not upload.filename:
            raise PlanError.single("file", "choose an OpenRocket .ork file to read")
        data = await upload.read(settings.max_upload_bytes + 1)
        if len(data) > settings.max_upload_bytes:
            raise PlanError.single(
                "file", f"larger than this server's limit of {settings.max_upload_bytes} bytes"
            )
        configuration = (values.get("ork_configuration") or "").strip() or None
        try:
            answer = await asyncio.to_thread(ork_service.read, data, upload.filename, configuration)
        except ork_service.OrkTooLarge as exc:
            status = 413
            raise PlanError.single("file", str(exc)) from exc
    except PlanError as exc:
        if wants_json(request):
            return JSONResponse(error_body(exc.errors), status)
        state = forms.state_with_errors(values, rows, [])
        for err in exc.errors:
            state.add_error(_ORK_FIELDS.get(err.field, "ork_file"), err.message)
        return render_plan_form(request, state, status)
    if wants_json(request):
        return JSONResponse(answer.model_dump(mode="json"))
    state = forms.with_ork(values, answer.plan, answer.not_in_plan)
    state.values["ork_configuration"] = configuration or ""
    state.ork_notes = [
        f"Read {answer.source.file_name} (OpenRocket file version {answer.document.version}): "
        f"{len(state.from_file)} fields filled, marked 'from the file'. Check them, then Assess."
    ]
    if len(answer.configurations) > 1:
        names = ", ".join(
            f"{c.name}{' (read)' if c.selected else ''}" for c in answer.configurations
        )
        state.ork_notes.append(f"Motor configurations in the file: {names}.")
    if "wind" in answer.plan:
        state.ork_notes.append(
            "The file's simulation wind is not put in the wind table: give the day's wind."
        )
    state.ork_notes += answer.notes
    return render_plan_form(request, state)


@router.post("/edit", response_class=HTMLResponse, include_in_schema=False)
async def edit_page(request: Request) -> Response:
    """The form refilled from the plan of a results page."""
    try:
        plan = await _plan_from_hidden_field(request)
    except PlanError as exc:
        if wants_json(request):
            raise
        return render_error_page(request, 422, "No plan to edit", exc.errors)
    data = {"plan": plan.model_dump(mode="json", exclude_none=True)}
    return respond(
        request,
        data,
        lambda: render_plan_form(
            request,
            forms.form_from_plan(plan.model_dump(mode="json"), unitsys.for_request(request).system),
        ),
    )


@router.post("/assess/zones.{fmt}", include_in_schema=False)
async def zones_file(
    fmt: str, request: Request, settings: SettingsDep, runner: RunnerDep
) -> Response:
    if fmt not in ("geojson", "kml"):
        raise PlanError.single("format", "geojson or kml")
    try:
        plan = profiled(request, await _plan_from_hidden_field(request))
        check_sample_cap(plan, settings)
        text = await runner.run(zones_text, plan, fmt, motor_lookup(request, plan))
    except PlanError as exc:
        return render_error_page(request, 422, f"No zones file ({fmt})", exc.errors)
    return zones_response(text, fmt)


@router.post("/assess/map", response_class=HTMLResponse, include_in_schema=False)
async def map_page(request: Request, settings: SettingsDep, runner: RunnerDep) -> Response:
    try:
        plan = await _plan_from_hidden_field(request)
        results = await _results(request, plan, settings, runner, with_map=True)
    except PlanError as exc:
        if wants_json(request):
            raise
        return render_error_page(request, 422, "No map", exc.errors)

    # Uploaded offline tiles (app/services/tiles.py) are drawn instead of OpenStreetMap's.
    offline = tiles_service.current_info(settings.db_path)

    def page() -> Response:
        context = {**results.context(), "offline_tiles": offline.as_dict() if offline else None}
        response = render_form_page(request, "map.html", context, 200)
        response.headers["Content-Security-Policy"] = MAP_PAGE_CSP
        return response

    return respond(request, results.answer, page)


@router.get("/static/vendor/plotly.min.js", include_in_schema=False)
def plotly_bundle() -> FileResponse:
    """plotly.js from the installed plotly package: no copy in the repository, no CDN."""
    return FileResponse(
        plotly_js(),
        media_type="text/javascript",
        headers={"Cache-Control": "public, max-age=86400"},
    )


@router.get("/static/vendor/plotly.css", include_in_schema=False)
def plotly_stylesheet() -> Response:
    """plotly.js's base styles as a stylesheet (its own <style> injection breaks the CSP)."""
    return Response(
        plotly_css(), media_type="text/css", headers={"Cache-Control": "public, max-age=86400"}
    )


@router.get("/static/vendor/maplibre.css", include_in_schema=False)
def maplibre_stylesheet() -> Response:
    """The map library's styles from the same bundle (plotly.js would inject them inline)."""
    return Response(
        maplibre_style()[1],
        media_type="text/css",
        headers={"Cache-Control": "public, max-age=86400"},
    )


def mount_static(app: FastAPI) -> None:
    """Serve static/ at /static (after the routers, so the plotly route above wins)."""
    app.mount("/static", StaticFiles(directory=str(static_dir())), name="static")
