"""POST /api/v1/assess and its exports (API.md): drift + ballistic + zones + decision.

The exports take the same plan body and answer with the zones as a file: GeoJSON
(``application/geo+json``, RFC 7946) or KML (``application/vnd.google-earth.kml+xml``).
"""

from __future__ import annotations

import json

from fastapi import APIRouter, Request
from fastapi.responses import Response

from app.schemas.assess import AssessAnswer
from app.schemas.plan import Plan
from app.services import assess as service
from app.services.ballistic import MotorLookup
from app.web.deps import RunnerDep, SettingsDep, check_sample_cap

router = APIRouter(prefix="/api/v1", tags=["assess"])

GEOJSON_MEDIA_TYPE = "application/geo+json"
KML_MEDIA_TYPE = "application/vnd.google-earth.kml+xml"


def _motors(request: Request) -> MotorLookup | None:
    """Uploaded motors (``motor.motor_id``) come from the app's store, when it has one."""
    store = getattr(request.app.state, "store", None)
    return store.get_motor if store is not None else None


def _geojson_text(plan: Plan, motors: MotorLookup | None) -> str:
    return json.dumps(service.zones_geojson(service.run(plan, motors=motors)))


def _kml_text(plan: Plan, motors: MotorLookup | None) -> str:
    return service.zones_kml(service.run(plan, motors=motors))


def _attachment(name: str) -> dict[str, str]:
    return {"Content-Disposition": f'attachment; filename="{name}"'}


@router.post("/assess", response_model=AssessAnswer)
async def assess(
    plan: Plan, request: Request, settings: SettingsDep, runner: RunnerDep
) -> AssessAnswer:
    """Drift, ballistic ranges, the four zones and the launch / no-launch decision."""
    check_sample_cap(plan, settings)
    return await runner.run(service.run, plan, motors=_motors(request))


@router.post(
    "/assess/zones.geojson",
    response_class=Response,
    responses={200: {"content": {GEOJSON_MEDIA_TYPE: {}}, "description": "RFC 7946 zones"}},
)
async def assess_zones_geojson(
    plan: Plan, request: Request, settings: SettingsDep, runner: RunnerDep
) -> Response:
    """The zones, launch site, mean landing point and landing scatter as GeoJSON."""
    check_sample_cap(plan, settings)
    text = await runner.run(_geojson_text, plan, _motors(request))
    return Response(text, media_type=GEOJSON_MEDIA_TYPE, headers=_attachment("zones.geojson"))


@router.post(
    "/assess/zones.kml",
    response_class=Response,
    responses={200: {"content": {KML_MEDIA_TYPE: {}}, "description": "KML for Google Earth"}},
)
async def assess_zones_kml(
    plan: Plan, request: Request, settings: SettingsDep, runner: RunnerDep
) -> Response:
    """The zones as KML for Google Earth (the site needs lat and lon)."""
    check_sample_cap(plan, settings)
    text = await runner.run(_kml_text, plan, _motors(request))
    return Response(text, media_type=KML_MEDIA_TYPE, headers=_attachment("zones.kml"))
