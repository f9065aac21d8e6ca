"""JSON routes for saved rockets, sites and plans, stage-2 assessments and the decision
record (docs/api.md). Writes need the token when one is set (app/web/auth.py); reads are open.

Sync routes run in FastAPI's thread pool, each store call on its own connection; the
assessment runs on the simulation runner like ``POST /api/v1/assess``.
"""

from __future__ import annotations

from typing import Annotated, Literal, TypeVar

from fastapi import APIRouter, Query, Request, Response
from fastapi.concurrency import run_in_threadpool

from app.errors import NotFound, PlanError
from app.schemas.assess import AssessAnswer
from app.schemas.plan import Plan, Rocket
from app.schemas.store import (
    AssessmentIn,
    AssessmentOut,
    ChainOut,
    DecisionIn,
    DecisionOut,
    PlanOut,
    PlanSummary,
    RecordOut,
    RerunOut,
    RocketOut,
    SiteIn,
    SiteOut,
)
from app.services import assess, datapack_files, error_profiles
from app.services import datapack as datapack_service
from app.services import plans as service
from app.store import AssessmentRow, Conflict, RocketRow, SiteRow, Store, canonical_json
from app.web import forms
from app.web.auth import ApiWrite
from app.web.deps import RunnerDep, SettingsDep, StoreDep, check_sample_cap, motors_for
from app.web.unitsys import Units

T = TypeVar("T")
router = APIRouter(prefix="/api/v1", tags=["plans"])


def _rocket_out(row: RocketRow) -> RocketOut:
    return RocketOut(id=row.id, name=row.name, created_at=row.created_at, rocket=row.rocket)


def _site_out(row: SiteRow) -> SiteOut:
    return SiteOut(
        id=row.id, name=row.name, created_at=row.created_at, site=row.site, features=row.features
    )


# -- rockets and sites -------------------------------------------------------------------


@router.post("/rockets", status_code=201, dependencies=[ApiWrite])
def create_rocket(rocket: Rocket, store: StoreDep) -> RocketOut:
    data = rocket.model_dump(mode="json", exclude_none=True)
    return _rocket_out(store.add_rocket(rocket.name or "rocket", data))


@router.get("/rockets")
def list_rockets(store: StoreDep) -> list[RocketOut]:
    return [_rocket_out(r) for r in store.list_rockets()]


def _found(row: T | None, what: str, row_id: str) -> T:
    if row is None:
        raise NotFound(f"no saved {what} {row_id}")
    return row


@router.get("/rockets/{rocket_id}")
def read_rocket(rocket_id: str, store: StoreDep) -> RocketOut:
    return _rocket_out(_found(store.get_rocket(rocket_id), "rocket", rocket_id))


@router.post("/sites", status_code=201, dependencies=[ApiWrite])
def create_site(body: SiteIn, store: StoreDep) -> SiteOut:
    site = body.site.model_dump(mode="json", exclude_none=True)
    return _site_out(store.add_site(body.site.name, site, body.features))


@router.get("/sites")
def list_sites(store: StoreDep) -> list[SiteOut]:
    return [_site_out(s) for s in store.list_sites()]


@router.get("/sites/{site_id}")
def read_site(site_id: str, store: StoreDep) -> SiteOut:
    return _site_out(_found(store.get_site(site_id), "site", site_id))


# -- plans -------------------------------------------------------------------------------


@router.post("/plans", status_code=201, dependencies=[ApiWrite])
def create_plan(
    plan: Plan,
    store: StoreDep,
    name: str | None = Query(default=None, min_length=1, max_length=200),
) -> PlanOut:
    """Save a plan (stage 1). ``?name=`` names it; by default "<rocket> at <site>"."""
    row = store.add_plan(name or service.default_plan_name(plan), service.plan_json(plan))
    return service.plan_out(row)


@router.get("/plans")
def list_plans(store: StoreDep) -> list[PlanSummary]:
    return [service.plan_summary(p) for p in store.list_plans()]


@router.get("/plans/{plan_id}")
def read_plan(plan_id: str, store: StoreDep) -> PlanOut:
    return service.plan_out(service.require_plan(store, plan_id))


@router.get("/plans/{plan_id}/record")
def read_record(plan_id: str, store: StoreDep) -> RecordOut:
    return service.record(store, service.require_plan(store, plan_id))


@router.get("/plans/{plan_id}/verify")
def verify_plan(plan_id: str, store: StoreDep) -> ChainOut:
    """Whether the plan's hash chain holds: every record row as it was written, none added
    or removed behind the record's back (docs/security.md)."""
    return service.verify(store, service.require_plan(store, plan_id))


@router.get("/plans/{plan_id}/export")
def export_plan(plan_id: str, store: StoreDep) -> Response:
    body = service.export_plan(store, plan_id)
    headers = {"Content-Disposition": f'attachment; filename="rso-plan-{plan_id}.json"'}
    return Response(canonical_json(body), media_type="application/json", headers=headers)


@router.post("/plans/import", status_code=201, dependencies=[ApiWrite])
async def import_plan(request: Request, store: StoreDep, settings: SettingsDep) -> PlanOut:
    """One export document in; all of it is written in one transaction, or nothing."""
    content_type = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if content_type != "application/json":
        raise PlanError.single("content-type", "send the export as application/json")
    raw = await request.body()
    if len(raw) > settings.max_upload_bytes:
        raise PlanError.single(
            "body", f"{len(raw)} bytes is above this server's limit of {settings.max_upload_bytes}"
        )
    # Parsing and checking a file of megabytes takes a second: not on the event loop.
    known, accept_unknown = service.import_trust(store, settings)
    doc = await run_in_threadpool(service.parse_export, raw, known, accept_unknown)
    try:
        row = await run_in_threadpool(store.import_plan, doc)
    except Conflict as exc:
        raise PlanError.single("motors", str(exc)) from exc
    return service.plan_out(row)


# -- stage 2 and decisions ---------------------------------------------------------------


@router.post("/plans/{plan_id}/assessments", status_code=201, dependencies=[ApiWrite])
async def create_assessment(
    plan_id: str,
    body: AssessmentIn,
    store: StoreDep,
    runner: RunnerDep,
    settings: SettingsDep,
) -> AssessmentOut:
    """The saved plan with the day's wind, run through the assess model and kept."""
    saved = await run_in_threadpool(service.require_plan, store, plan_id)
    plan = service.assessment_input(saved.plan, body)
    plan = await run_in_threadpool(error_profiles.apply_error_profile, store, plan)
    check_sample_cap(plan, settings)
    motors = await run_in_threadpool(motors_for, store, plan)
    answer = await runner.run(service.run_input, plan, motors)
    row = await run_in_threadpool(
        store.add_assessment, plan_id, service.new_assessment(plan, answer)
    )
    return service.assessment_out(row)


@router.get("/assessments/{assessment_id}")
def read_assessment(assessment_id: str, store: StoreDep) -> AssessmentOut:
    return service.assessment_out(service.require_assessment(store, assessment_id))


@router.get("/assessments/{assessment_id}/rerun")
async def rerun_assessment(assessment_id: str, store: StoreDep, runner: RunnerDep) -> RerunOut:
    """Run the stored input again with its seed: is the answer the same, byte for byte?"""
    row = await run_in_threadpool(service.require_assessment, store, assessment_id)
    motors = await run_in_threadpool(motors_for, store, row.input)
    identical, _fresh = await runner.run(service.rerun, row, motors)
    stamp = service.model_stamp()
    return RerunOut(
        assessment_id=row.id,
        identical=identical,
        stored_model_version=row.model_version,
        model_version=stamp,
        changed=service.stamp_changes(row.model_version, stamp),
    )


UnitsQuery = Annotated[
    Literal["us", "metric"] | None,
    Query(description="the data pack's unit system (default: the server's RSO_UNITS)"),
]


def _pack_units(units: str | None, settings: SettingsDep) -> Units:
    return Units(units or settings.units)  # type: ignore[arg-type]


@router.post("/assessments/{assessment_id}/decisions", status_code=201, dependencies=[ApiWrite])
def record_decision(
    assessment_id: str,
    body: DecisionIn,
    store: StoreDep,
    settings: SettingsDep,
    units: UnitsQuery = None,
) -> DecisionOut:
    """Append a go / no-go. A change of mind is a new decision naming the one it supersedes.
    The decision keeps the SHA-256 of the assessment's data pack PDF (``datapack_sha256``):
    the PDF in ``?units=`` (default RSO_UNITS), as ``GET .../datapack.pdf?units=`` gives it."""
    try:
        # The data pack PDF is made and its SHA-256 stored with the decision.
        row = datapack_files.sign(
            store,
            assessment_id,
            body,
            units=_pack_units(units, settings),
            labels=forms.in_form_words,
        )
    except LookupError as exc:
        raise NotFound(f"no assessment {assessment_id}") from exc
    except Conflict as exc:
        raise PlanError.single("supersedes", str(exc)) from exc
    return service.decision_out(row)


@router.get(
    "/assessments/{assessment_id}/datapack.pdf",
    response_class=Response,
    responses={200: {"content": {"application/pdf": {}}}},
)
def datapack_pdf(
    assessment_id: str, store: StoreDep, settings: SettingsDep, units: UnitsQuery = None
) -> Response:
    """The data pack of a stored assessment as a PDF (one A4 page that says it all, then
    details), its numbers in ``?units=us|metric`` (default RSO_UNITS). The same assessment
    in the same units gives the same bytes: compare their SHA-256 with a decision's
    ``datapack_sha256``."""
    # The form's labels for plan paths, as the pages say them (the sign-off uses the same).
    pdf = datapack_files.pdf_for(
        store, assessment_id, _pack_units(units, settings), forms.in_form_words
    )
    return Response(
        pdf,
        media_type="application/pdf",
        headers={
            "Content-Disposition": f'inline; filename="datapack-{assessment_id[:8]}.pdf"',
            "X-Content-SHA256": datapack_service.datapack_sha256(pdf),
        },
    )


@router.get(
    "/assessments/{assessment_id}/zones.png",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}},
)
def zones_picture(
    assessment_id: str, store: StoreDep, settings: SettingsDep, units: UnitsQuery = None
) -> Response:
    """The zones picture of the data pack (zones, landing scatter, named site features,
    north arrow, wind arrows aloft), drawn by the server; axes and labels in ``?units=``."""
    picture = datapack_files.png_for(store, assessment_id, _pack_units(units, settings))
    return Response(picture, media_type="image/png")


# -- zones -------------------------------------------------------------------------------


def _answer(row: AssessmentRow) -> AssessAnswer:
    return AssessAnswer.model_validate(row.answer)


def _latest(store: Store, plan_id: str) -> AssessmentRow:
    service.require_plan(store, plan_id)
    row = store.latest_assessment(plan_id)
    if row is None:
        raise NotFound(f"plan {plan_id} has no assessment yet (POST .../assessments first)")
    return row


def _geojson(row: AssessmentRow) -> Response:
    body = canonical_json(assess.zones_geojson(_answer(row)))
    return Response(body, media_type="application/geo+json")


def _kml(row: AssessmentRow) -> Response:
    kml = assess.zones_kml(_answer(row))
    return Response(kml, media_type="application/vnd.google-earth.kml+xml")


@router.get("/plans/{plan_id}/zones.geojson")
def plan_zones_geojson(plan_id: str, store: StoreDep) -> Response:
    """The zones of the plan's latest assessment."""
    return _geojson(_latest(store, plan_id))


@router.get("/plans/{plan_id}/zones.kml")
def plan_zones_kml(plan_id: str, store: StoreDep) -> Response:
    return _kml(_latest(store, plan_id))


@router.get("/assessments/{assessment_id}/zones.geojson")
def assessment_zones_geojson(assessment_id: str, store: StoreDep) -> Response:
    return _geojson(service.require_assessment(store, assessment_id))


@router.get("/assessments/{assessment_id}/zones.kml")
def assessment_zones_kml(assessment_id: str, store: StoreDep) -> Response:
    return _kml(service.require_assessment(store, assessment_id))
