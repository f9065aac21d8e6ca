"""The data pack page (``/assessments/{id}/datapack`` and its JSON twin ``.../datapack.json``):
the stored assessment's figures, zones, findings, wind, decisions and landings, in the
browser's units (app/web/unitsys.py; the twin keeps the stored SI), with the PDF and the
zones picture the server draws (app/services/datapack*.py). Its routes ride on
app/web/plan_pages.py's router; the saved-plan pages' 404 page is here too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response

from app.errors import NotFound
from app.quantities import utc_minutes
from app.services import datapack as datapack_service
from app.services import landings as landings_service
from app.services import plans as service
from app.store import AssessmentRow, Store
from app.web import forms, unitsys
from app.web.auth import render_form_page
from app.web.deps import StoreDep
from app.web.respond import respond, wants_json
from app.web.templating import render
from app.web.unitsys import Units

router = APIRouter(tags=["pages"])


def datapack_data(store: Store, assessment_id: str) -> dict[str, Any]:
    row = service.require_assessment(store, assessment_id)
    plan = service.require_plan(store, row.plan_id)
    record = service.record(store, plan)
    return {
        "plan": service.plan_summary(plan).model_dump(),
        "assessment": service.assessment_out(row).model_dump(),
        "decisions": [d.model_dump() for d in record.decisions if d.assessment_id == row.id],
        "landings": [
            x.model_dump()
            for x in landings_service.plan_landings(store, plan.id)
            if x.assessment_id == row.id
        ],
        # SI with the unit named (docs/api.md); the page writes them in its units.
        "figures": figures_si(row),
    }


def _number(value: Any, unit: str, digits: int = 0) -> str | None:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return f"{value:,.{digits}f} {unit}".strip()
    return None


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


# A figure's kind: how the page writes it in its units, and its SI unit in the JSON twin.
_SI_UNIT = {"height": "m", "distance": "m", "mass": "kg", "deg": "deg", "count": ""}


@dataclass(frozen=True)
class Figure:
    """One number (or word) of the data pack: ``value`` as stored (SI for a number),
    ``kind`` says how it is written (``text``, ``time``: a stored time or a (from, to) pair
    of them, ``height``, ``distance``, ``mass``, ``deg``, ``count``) and ``suffix`` what
    follows it ("AGL", "true")."""

    label: str
    value: Any
    kind: str = "text"
    suffix: str = ""
    digits: int = 0

    def shown(self, u: Units) -> str | None:
        """The page's words in ``u`` (None for an absent value)."""
        if self.kind == "text":
            return str(self.value) if self.value else None
        if self.kind == "time":
            return _times(self.value, utc_minutes)
        if not _is_number(self.value):
            return None
        if self.kind in ("deg", "count"):
            unit = f"{_SI_UNIT[self.kind]} {self.suffix}".strip()
            return _number(self.value, unit, self.digits)
        say: Callable[[Any], str] = getattr(u, self.kind)
        return f"{say(self.value)} {self.suffix}".strip()

    def twin(self) -> dict[str, Any] | None:
        """The JSON twin's entry: SI with its unit named (docs/api.md), None when absent."""
        if self.kind == "text":
            return {"label": self.label, "value": str(self.value)} if self.value else None
        if self.kind == "time":  # the stored ISO text
            value = _times(self.value, str)
            return {"label": self.label, "value": value} if value else None
        if not _is_number(self.value):
            return None
        unit = _SI_UNIT[self.kind]
        digits = self.digits if self.kind in ("deg", "count") else max(self.digits, 1)
        words = " ".join(p for p in (f"{self.value:,.{digits}f}", unit, self.suffix) if p)
        return {"label": self.label, "value": words, "si": float(self.value), "unit": unit}


def figure_list(row: AssessmentRow) -> list[Figure]:
    """The numbers a data pack prints, found in the stored answer and inputs (absent ones
    are left out by :meth:`Figure.shown` and :meth:`Figure.twin`, never invented)."""
    answer = row.answer
    plan = row.input
    drift = answer.get("drift") or {}
    ballistic = answer.get("ballistic") or {}
    mean = drift.get("mean_landing") or {}
    site, flight = plan.get("site", {}), plan.get("flight", {})
    rocket = plan.get("rocket", {})
    return [
        Figure("Site", site.get("name")),
        Figure("Site elevation", site.get("elevation_m"), "height", "AMSL"),
        Figure("Rocket", rocket.get("name")),
        Figure("Dry mass", rocket.get("dry_mass_kg"), "mass", digits=2),
        Figure("Apogee", flight.get("apogee_m_agl"), "height", "AGL"),
        Figure("Main deploys at", flight.get("main_deploy_m_agl"), "height", "AGL"),
        Figure("Launch angle", flight.get("launch_angle_deg"), "deg", digits=1),
        Figure("Launch time", row.launch_time, "time"),
        Figure("Wind source", row.wind_source),
        Figure("Wind valid", _validity(row), "time"),
        Figure("Monte Carlo samples", drift.get("samples"), "count"),
        Figure("Seed", str(row.seed)),
        Figure("Model version", row.model_version),
        Figure("Mean landing range", mean.get("range_m"), "distance"),
        Figure("Mean landing bearing", mean.get("bearing_deg"), "deg", "true"),
        Figure("Ballistic expected range", ballistic.get("expected_range_m"), "distance"),
        Figure("Ballistic maximum range", ballistic.get("max_range_m"), "distance"),
        Figure("Ballistic method", ballistic.get("method")),
        Figure("Model decision", (row.model_status or "").replace("_", " ").upper() or None),
        *_member_figures(drift),
    ]


def _figures(row: AssessmentRow, u: Units) -> list[dict[str, str]]:
    """The page's figures in ``u``."""
    shown = ((f.label, f.shown(u)) for f in figure_list(row))
    return [{"label": k, "value": v} for k, v in shown if v]


def figures_si(row: AssessmentRow) -> list[dict[str, Any]]:
    """The JSON twin's figures: SI, each number with its unit named (``si``, ``unit``)."""
    return [t for t in (f.twin() for f in figure_list(row)) if t is not None]


def _member_figures(drift: dict[str, Any]) -> list[Figure]:
    """A run with wind members (docs/ensembles.md): how many, their spread, disagreement."""
    members = drift.get("members")
    if not isinstance(members, list) or not members:
        return []
    labels = ", ".join(str(m.get("label")) for m in members[:10] if isinstance(m, dict))
    more = f" and {len(members) - 10} more" if len(members) > 10 else ""
    return [
        Figure("Wind members", f"{len(members)} ({labels}{more})"),
        Figure("Member spread", drift.get("member_spread_m"), "height"),
        Figure("Small-scale spread", drift.get("small_scale_spread_m"), "height"),
        Figure("Forecasts disagree", "yes" if drift.get("forecast_disagreement") else "no"),
    ]


def _times(value: Any, say: Callable[[Any], str]) -> str | None:
    """A time, or a (from, to) pair of them, in words by ``say`` ("?" stays "?")."""
    if not value:
        return None
    if isinstance(value, tuple):
        return " to ".join(v if v == "?" else say(v) for v in value)
    return say(value)


def _validity(row: AssessmentRow) -> tuple[str, str] | None:
    if row.valid_from is None and row.valid_to is None:
        return None
    return (row.valid_from or "?", row.valid_to or "?")


def _zones_table(answer: dict[str, Any], u: Units) -> list[dict[str, str]]:
    """The zones with their full sizes (a circle's radius, the ellipse's length x width and
    its centre) in ``u``."""
    zones = answer.get("zones") or {}
    rows = []
    for colour in ("green", "blue", "amber", "red"):
        zone = zones.get(colour)
        if not isinstance(zone, dict):
            continue
        ellipse = zone.get("ellipse") if isinstance(zone.get("ellipse"), dict) else None
        size = datapack_service.zone_size_words(zone, u)
        if ellipse is not None:
            size += (
                f", centre {u.height(ellipse.get('center_east_m'))} E "
                f"{u.height(ellipse.get('center_north_m'))} N"
            )
        inside = zone.get("fraction_of_landings_inside")
        rows.append(
            {
                "zone": colour,
                "size": size,
                "meaning": str(zone.get("meaning") or ""),
                "inside": (_number(100 * inside, "%", 1) if isinstance(inside, float) else None)
                or "",
            }
        )
    return rows


def _findings(answer: dict[str, Any]) -> list[dict[str, Any]]:
    decision = answer.get("decision") or {}
    findings = decision.get("findings") or []
    return [f for f in findings if isinstance(f, dict)]


def not_found_page(request: Request, exc: NotFound) -> Response:
    """A page's 404 is a page (its JSON twin keeps the API's JSON 404)."""
    if wants_json(request):
        raise exc
    context = {"title": "Not found", "message": str(exc), "errors": [], "status_code": 404}
    return render(request, "error.html", context, 404)


def page_or_404(request: Request, make: Callable[[], Response]) -> Response:
    """``make()``'s page, or the 404 page when what it shows does not exist (a JSON twin
    keeps the API's JSON 404)."""
    try:
        return make()
    except NotFound as exc:
        return not_found_page(request, exc)


@router.get("/assessments/{assessment_id}/datapack.json")
@router.get("/assessments/{assessment_id}/datapack", response_class=HTMLResponse)
def datapack_page(assessment_id: str, request: Request, store: StoreDep) -> Response:
    """The data pack in the browser's units; ``.json`` (or Accept: application/json) is its
    twin, SI."""
    return page_or_404(request, partial(_datapack_page, assessment_id, request, store))


def _datapack_page(assessment_id: str, request: Request, store: Store) -> Response:
    data = datapack_data(store, assessment_id)
    answer = data["assessment"]["answer"]
    u = unitsys.for_request(request)
    row = service.require_assessment(store, assessment_id)
    context = {
        "active": "plans",
        **data,
        "u": u,
        # The page's numbers in the browser's units (the JSON twin keeps the stored SI).
        "figures": _figures(row, u),
        "wind_rows": datapack_service.wind_table(row, u)[1],
        "zones": _zones_table(answer, u),
        "findings": _findings(answer),
        "warnings": (answer.get("drift") or {}).get("warnings") or [],
        # The condition of zones_kml itself: the answer was placed by lon/lat.
        "has_map": answer.get("frame") == "lonlat",
        # The page says the form's labels where a message names a plan path (the JSON keeps it).
        "form_words": forms.in_form_words,
    }
    page = partial(render_form_page, request, "datapack.html", context)
    return respond(request, data, page, twin=f"/assessments/{assessment_id}/datapack.json")
