"""The launch day's pages: save the results as a record, and the day's flights.

- ``POST /results/save``: the results page's Save form (a name and the plan it shows, in
  its hidden ``plan_json``) -> a saved plan whose first record is this assessment (the
  plan run again through the same service and seed, so the stored answer is the server's,
  never one a page sent), then the plan page at its sign-off form.
- ``GET /today`` (JSON twin ``/today.json``): the day's flights (plans with an assessment
  made that UTC day or a launch time on it), each with its latest assessment, the decision
  in force, its time and the RSO who recorded it. ``?day=YYYY-MM-DD`` picks another day.
- ``POST /api/v1/tiles`` (an MBTiles upload), ``GET /api/v1/tiles`` and
  ``GET /tiles/{z}/{x}/{y}.{png|jpg}``: the map view's offline background (app/services/tiles.py).
"""

from __future__ import annotations

from datetime import UTC, date, datetime
from functools import partial
from typing import Any

from fastapi import APIRouter, Request, UploadFile
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, RedirectResponse, Response

from app import jsonsafe
from app.errors import NotFound, PlanError, validate
from app.schemas.plan import Plan
from app.services import plans as service
from app.services import tiles as tiles_service
from app.store import Store
from app.web import datetimes
from app.web.auth import ApiWrite, page_form, render_form_page
from app.web.deps import RunnerDep, SettingsDep, StoreDep, check_sample_cap, motors_for
from app.web.respond import respond
from app.web.templating import render
from app.web.unitsys import router as units_router

router = APIRouter(tags=["pages"])
# The footer's unit switch (GET /units/{system}) rides on this router.
router.include_router(units_router)


def _text(value: object) -> str:
    return value.strip() if isinstance(value, str) else ""


def _results_plan(form: Any, missing: str) -> Plan:
    """The plan a results page's form carries (its hidden plan_json), validated."""
    text = _text(form.get("plan_json"))
    if not text:
        raise PlanError.single("plan_json", missing)
    return validate(Plan, jsonsafe.loads(text, "plan_json"))


def _refused(request: Request, title: str, message: str, exc: PlanError) -> Response:
    """The error page (422) for a results form that was refused, its fields named."""
    context = {"title": title, "message": message, "errors": exc.errors, "status_code": 422}
    return render(request, "error.html", context, 422)


@router.post("/results/save", response_class=HTMLResponse, include_in_schema=False)
async def save_results(
    request: Request, store: StoreDep, runner: RunnerDep, settings: SettingsDep
) -> Response:
    form = await page_form(request)
    try:
        plan = _results_plan(form, "no plan was sent: save from a results page")
        name = _text(form.get("name")) or service.default_plan_name(plan)
        if len(name) > 200:
            raise PlanError.single("name", f"at most 200 characters (this one has {len(name)})")
        check_sample_cap(plan, settings)
    except PlanError as exc:
        message = "Nothing was written. Go back to the results and try again."
        return _refused(request, "The plan was not saved", message, exc)
    answer: dict[str, Any] | None = None
    if plan.wind is not None:
        motors = await run_in_threadpool(motors_for, store, plan)
        answer = await runner.run(service.run_input, plan, motors)
    row = await run_in_threadpool(store.add_plan, name, service.plan_json(plan))
    if answer is None:  # no wind: nothing was assessed, the plan waits for the day's wind
        return RedirectResponse(f"/plans/{row.id}", 303)
    assessment = await run_in_threadpool(
        store.add_assessment, row.id, service.new_assessment(plan, answer)
    )
    return RedirectResponse(f"/plans/{row.id}?saved={assessment.id}#sign", 303)


# -- the day's flights -------------------------------------------------------------------


def _day(value: str | None) -> date:
    day = datetimes.parse_day(value or "", "day")
    return datetime.now(UTC).date() if day is None else day


def today_data(store: Store, day: date) -> dict[str, Any]:
    """The flights of ``day`` (UTC), the latest assessment first."""
    key = day.isoformat()
    flights: list[dict[str, Any]] = []
    for plan in store.list_plans():
        assessments = [
            a
            for a in store.list_assessments(plan.id)
            if (a.created_at or "")[:10] == key or (a.launch_time or "")[:10] == key
        ]
        if not assessments:
            continue
        latest = assessments[-1]
        decisions = [d for d in store.list_decisions(plan.id) if d.assessment_id == latest.id]
        in_force = service.current_decision(decisions)
        flights.append(
            {
                "plan_id": plan.id,
                "plan_name": plan.name,
                "site": (plan.plan.get("site") or {}).get("name"),
                "assessment_id": latest.id,
                "assessed_at": latest.created_at,
                "launch_time": latest.launch_time,
                "model_status": latest.model_status,
                "decision": None
                if in_force is None
                else {
                    "id": in_force.id,
                    "status": in_force.status,
                    "recorded_at": in_force.recorded_at,
                    "name": in_force.name,
                    "role": in_force.role,
                    "datapack_sha256": in_force.datapack_sha256,
                },
            }
        )
    flights.sort(key=lambda f: f["launch_time"] or f["assessed_at"] or "", reverse=True)
    return {"day": key, "flights": flights}


def _today(request: Request, store: Store) -> Response:
    try:
        day = _day(request.query_params.get("day"))
    except PlanError as exc:
        context = {"title": "No such day", "message": "", "errors": exc.errors, "status_code": 422}
        if "json" in request.url.path:
            raise
        return render(request, "error.html", context, 422)
    data = today_data(store, day)
    context = {"active": "today", **data}
    page = partial(render_form_page, request, "today.html", context)
    return respond(request, data, page, twin="/today.json")


@router.get("/today.json", include_in_schema=False)
def today_json(request: Request, store: StoreDep) -> Response:
    return _today(request, store)


@router.get("/today", response_class=HTMLResponse, include_in_schema=False)
def today_page(request: Request, store: StoreDep) -> Response:
    return _today(request, store)


# -- offline map tiles ---------------------------------------------------------------------


@router.post("/api/v1/tiles", status_code=201, dependencies=[ApiWrite], tags=["tiles"])
async def upload_tiles(file: UploadFile, settings: SettingsDep) -> dict[str, Any]:
    """An MBTiles file (multipart ``file``) becomes the map view's offline background,
    stored beside the database (the one there before is replaced)."""
    # Copied in chunks from the parser's spooled file (the body limit, RSO_MAX_TILES_BYTES,
    # capped the request as it streamed in; the copy counts again): never whole in memory.
    info = await run_in_threadpool(
        tiles_service.save_upload, settings.db_path, file.file, settings.max_tiles_bytes
    )
    return info.as_dict()


@router.get("/api/v1/tiles", tags=["tiles"])
def tiles_info(settings: SettingsDep) -> dict[str, Any]:
    """The offline tiles there are (``{"tiles": null}`` when none was uploaded)."""
    info = tiles_service.current_info(settings.db_path)
    return {"tiles": None if info is None else info.as_dict()}


@router.get("/tiles/{z}/{x}/{y}.{ext}", include_in_schema=False)
def tile(z: int, x: int, y: int, ext: str, settings: SettingsDep) -> Response:
    """One XYZ tile of the uploaded MBTiles file (404 when there is none)."""
    if ext not in ("png", "jpg", "jpeg", "webp"):
        raise NotFound(f"no tile format {ext!r}")
    data = tiles_service.get_tile(settings.db_path, z, x, y)
    if data is None:
        raise NotFound(f"no offline tile {z}/{x}/{y}")
    return Response(
        data,
        media_type=tiles_service.FORMATS.get(ext, "application/octet-stream"),
        headers={"Cache-Control": "max-age=3600"},
    )


# -- the launch window from the results ----------------------------------------------------


@router.post("/window/from-results", response_class=HTMLResponse, include_in_schema=False)
async def window_from_results(request: Request) -> Response:
    """The launch-window page with the results page's plan already in its plan box (one
    click from the results; nothing runs until the RSO picks the hours and submits)."""
    from app.web.wind_pages import render_wind_page as wind_page

    form = await page_form(request, login=False)
    try:
        plan = _results_plan(form, "no plan was sent: open this from a results page")
    except PlanError as exc:
        message = "The launch window starts from a results page's plan: nothing was run."
        return _refused(request, "No plan for the window", message, exc)
    pretty = plan.model_dump_json(indent=2, exclude_none=True)
    return wind_page(
        request, "wind_window.html", {"window": None}, {"source": "forecast", "plan": pretty}
    )
