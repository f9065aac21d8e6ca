"""Pages for saved plans: the list, a plan with its history, calibration (the printable data
pack is app/web/datapack_page.py, on this router).

Every page has a JSON twin built by the same function (``/plans`` and ``/plans.json``,
``/plans/{id}`` and ``/plans/{id}.json``, ``/assessments/{id}/datapack`` and
``.../datapack.json``). The page forms (save, import, assess, decide) post here, carry a
CSRF token and, with a token configured, need a login (app/web/auth.py).
"""

from __future__ import annotations

from functools import partial
from typing import Any

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from pydantic import ValidationError
from starlette.datastructures import FormData, UploadFile

from app import jsonsafe
from app.errors import FieldError, NotFound, PlanError, field_errors_from_pydantic, validate
from app.schemas.plan import Plan, Wind
from app.schemas.store import AssessmentIn, DecisionIn
from app.services import datapack_files as datapack_service
from app.services import descent_wind
from app.services import landings as landings_service
from app.services import plans as service
from app.services import wind as wind_service
from app.store import Conflict, PlanRow, Store
from app.web import datapack_page, datetimes, forms, unitsys
from app.web.auth import PageLogin, page_form, render_form_page
from app.web.datapack_page import page_or_404
from app.web.deps import RunnerDep, SettingsDep, StoreDep, check_sample_cap, motors_for, profiled
from app.web.respond import respond

router = APIRouter(tags=["pages"])
# The data pack page (app/web/datapack_page.py) rides on this router.
router.include_router(datapack_page.router)

WIND_FORMATS = {
    "json": "a wind block as JSON (as POST /api/v1/wind/parse gives)",
    "f214": "Met Office F214 text",
    "fb": "US winds aloft (FB) bulletin",
    "wyoming": "Wyoming sounding (text list)",
    "wyoming_csv": "Wyoming sounding (CSV)",
    "csv": "CSV wind profile",
    "track": "a descent track (GPX, NMEA, AltOS or plain CSV): the wind it drifted in",
}


# -- the data of each page (the JSON twin is exactly this) -------------------------------


def plans_data(store: Store) -> dict[str, Any]:
    return {"plans": [service.plan_summary(p).model_dump() for p in store.list_plans()]}


def plan_data(store: Store, plan_id: str) -> dict[str, Any]:
    row = service.require_plan(store, plan_id)
    record = service.record(store, row)
    # The decision in force on the latest assessment: a new decision there supersedes it.
    latest = record.assessments[-1].id if record.assessments else None
    heads = [d for d in record.decisions if d.assessment_id == latest and d.superseded_by is None]
    return {
        "plan": service.plan_out(row).model_dump(),
        "record": record.model_dump(),
        "latest_head": heads[-1].model_dump() if heads else None,
        "chain": service.verify(store, row).model_dump(),
        # Where the rockets came down, each scored against its assessment (issue 13).
        "landings": [x.model_dump() for x in landings_service.plan_landings(store, plan_id)],
    }


def _has_coordinates(plan: dict[str, Any]) -> bool:
    """Whether a saved plan's site has lat and lon: its assessments' KML (placed by longitude
    and latitude) answers 422 without them, so the plan page offers the link only then."""
    site = plan.get("site") or {}
    return site.get("lat") is not None and site.get("lon") is not None


# -- list and import ---------------------------------------------------------------------


def _plans_page(
    request: Request, store: Store, errors: list[FieldError] | None = None, status: int = 200
) -> Response:
    data = plans_data(store)
    context = {"active": "plans", **data, "errors": errors or []}
    page = partial(render_form_page, request, "plans.html", context, status)
    return respond(request, data, page, twin="/plans.json")


@router.get("/plans.json")
def plans_json(request: Request, store: StoreDep) -> Response:
    return _plans_page(request, store)


@router.get("/plans", response_class=HTMLResponse)
def plans_page(request: Request, store: StoreDep) -> Response:
    return _plans_page(request, store)


@router.post("/plans", response_class=HTMLResponse, dependencies=[PageLogin])
async def save_plan_form(request: Request, store: StoreDep) -> Response:
    """Save a plan from a page: a ``plan`` (or ``plan_json``) field with its JSON."""
    form = await page_form(request)
    try:
        plan = _plan_from_form(form)
        name = form_text(form, "name") or service.default_plan_name(plan)
        if len(name) > 200:  # as ?name= of POST /api/v1/plans: refused, never cut
            raise PlanError.single("name", f"at most 200 characters (this one has {len(name)})")
    except PlanError as exc:
        return _plans_page(request, store, exc.errors, 422)
    row = await run_in_threadpool(store.add_plan, name, service.plan_json(plan))
    return RedirectResponse(f"/plans/{row.id}", 303)


@router.post("/plans/import", response_class=HTMLResponse, dependencies=[PageLogin])
async def import_plan_form(request: Request, store: StoreDep, settings: SettingsDep) -> Response:
    form = await page_form(request)
    upload = form.get("file")
    try:
        if not isinstance(upload, UploadFile):
            raise PlanError.single("file", "choose an exported plan file (.json)")
        # Parsing and checking a file of megabytes takes a second: not on the event loop.
        known, accept_unknown = service.import_trust(store, settings)
        raw = await upload.read()
        doc = await run_in_threadpool(service.parse_export, raw, known, accept_unknown)
        row = await run_in_threadpool(store.import_plan, doc)
    except PlanError as exc:
        return _plans_page(request, store, exc.errors, 422)
    except Conflict as exc:
        return _plans_page(request, store, [FieldError("file", str(exc))], 422)
    return RedirectResponse(f"/plans/{row.id}", 303)


def form_text(form: FormData, key: str) -> str:
    value = form.get(key)
    return value.strip() if isinstance(value, str) else ""


def _plan_from_form(form: FormData) -> Plan:
    # "plan_json" is the hidden field the results page carries its plan in.
    text = form_text(form, "plan") or form_text(form, "plan_json")
    if not text:
        raise PlanError.single("plan", "no plan was sent")
    return validate(Plan, jsonsafe.loads(text, "plan"))


# -- one plan ----------------------------------------------------------------------------


def render_plan_page(
    request: Request,
    store: Store,
    plan_id: str,
    errors: list[FieldError] | None = None,
    status: int = 200,
    form: dict[str, str] | None = None,
) -> Response:
    data = plan_data(store, plan_id)
    context = {
        "active": "plans",
        **data,
        "landing_on": _landing_on(request, data, form),
        "errors": errors or [],
        "form": form or {},
        "wind_formats": WIND_FORMATS,
        "has_map": _has_coordinates(data["plan"]["plan"]),
    }
    page = partial(render_form_page, request, "plan.html", context, status)
    return respond(request, data, page, twin=f"/plans/{plan_id}.json")


def _landing_on(request: Request, data: dict[str, Any], form: dict[str, str] | None) -> str | None:
    """The assessment the landing form records on: ``?landing_on=`` (each assessment's row
    links to it) or the one a failed form posted to, else the latest; one not of this plan
    is a 404, never silently another."""
    ids = [a["id"] for a in data["record"]["assessments"]]
    chosen = (form or {}).get("landing_on") or request.query_params.get("landing_on")
    if chosen and chosen not in ids:
        raise NotFound(f"no assessment {chosen} in this plan to record a landing on (landing_on)")
    return chosen or (ids[-1] if ids else None)


@router.get("/plans/{plan_id}.json")
def plan_json(plan_id: str, request: Request, store: StoreDep) -> Response:
    return render_plan_page(request, store, plan_id)


@router.get("/plans/{plan_id}", response_class=HTMLResponse)
def plan_page(plan_id: str, request: Request, store: StoreDep) -> Response:
    return page_or_404(request, partial(render_plan_page, request, store, plan_id))


def _wind_from_form(form: FormData) -> Wind:
    fmt = form_text(form, "wind_format") or "json"
    text = form_text(form, "wind_text")
    if fmt not in WIND_FORMATS:
        raise PlanError.single("wind_format", f"{fmt!r} is not one of {', '.join(WIND_FORMATS)}")
    if not text:
        raise PlanError.single("wind_text", "paste the day's wind")
    if fmt == "track":
        try:
            return descent_wind.track_wind(text, "the pasted track").wind
        except PlanError as exc:
            errors = [FieldError("wind_text", e.message) for e in exc.errors]
            raise PlanError(errors) from exc
    if fmt != "json":
        return wind_service.parse(fmt, text, form_text(form, "station") or None)
    return validate(Wind, jsonsafe.loads(text, "wind_text", "wind"), "wind")


@router.post("/plans/{plan_id}/assessments", response_class=HTMLResponse, dependencies=[PageLogin])
async def assess_form(
    plan_id: str, request: Request, store: StoreDep, runner: RunnerDep, settings: SettingsDep
) -> Response:
    form = await page_form(request)
    saved: PlanRow = await run_in_threadpool(service.require_plan, store, plan_id)
    echo = {k: form_text(form, k) for k in ("wind_format", "wind_text", "station", "launch_time")}
    try:
        wind = _wind_from_form(form)
        launch = datetimes.iso_utc(form_text(form, "launch_time"), "launch_time")
        day = validate(AssessmentIn, {"wind": wind, "launch_time": launch})
        plan = profiled(request, service.assessment_input(saved.plan, day))
        check_sample_cap(plan, settings)
        motors = await run_in_threadpool(motors_for, store, plan)
        answer = await runner.run(service.run_input, plan, motors)
    except PlanError as exc:
        return render_plan_page(request, store, plan_id, exc.errors, 422, echo)
    row = await run_in_threadpool(
        store.add_assessment, plan_id, service.new_assessment(plan, answer)
    )
    return RedirectResponse(f"/plans/{plan_id}#assessment-{row.id}", 303)


@router.post(
    "/assessments/{assessment_id}/decisions", response_class=HTMLResponse, dependencies=[PageLogin]
)
async def decide_form(
    assessment_id: str, request: Request, store: StoreDep, settings: SettingsDep
) -> Response:
    form = await page_form(request)
    row = await run_in_threadpool(service.require_assessment, store, assessment_id)
    status = form_text(form, "status")
    name, role, note = form_text(form, "name"), form_text(form, "role"), form_text(form, "note")
    supersedes = form_text(form, "supersedes") or None
    # The PDF signed is the one the page offered: in the page's units (its hidden field).
    units = unitsys.chosen(request, settings.units, form_text(form, "units") or None)
    errors = []
    if status not in ("go", "no_go"):
        errors.append(FieldError("status", "choose go or no-go"))
    if not name:
        errors.append(FieldError("name", "the RSO's name is needed"))
    if not role:
        errors.append(FieldError("role", "the role is needed (for example RSO)"))
    decision: DecisionIn | None = None
    if not errors:
        # The API's own rules (lengths): the record keeps what was typed or refuses it.
        fields = {"status": status, "name": name, "role": role, "note": note}
        try:
            decision = DecisionIn.model_validate({**fields, "supersedes": supersedes})
        except ValidationError as exc:
            errors = field_errors_from_pydantic(exc)
    if decision is not None:
        try:
            # The data pack PDF is made and its SHA-256 kept with the decision.
            await run_in_threadpool(
                datapack_service.sign,
                store,
                assessment_id,
                decision,
                units,
                forms.in_form_words,
            )
        except Conflict as exc:
            errors.append(FieldError("supersedes", str(exc)))
    if errors:
        echo = {"status": status, "name": name, "role": role, "note": note}
        return render_plan_page(request, store, row.plan_id, errors, 422, echo)
    return RedirectResponse(f"/plans/{row.plan_id}#decisions", 303)
