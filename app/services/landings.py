"""Recorded landings and their scores (docs/landings-and-calibration.md sections 1, 2).

The glue between the store (app/store.py: landings, append-only), the track readers
(app/formats/tracks.py) and the score (app/physics/landings.py, from each assessment's
compact prediction in app/services/calibration.py). The calibration over flights is
app/services/calibration.py, the error profiles app/services/error_profiles.py and the wind
from a descent track app/services/descent_wind.py.
"""

from __future__ import annotations

from typing import Any

from app.errors import NotFound, PlanError
from app.formats import tracks
from app.physics.projection import SiteProjection
from app.schemas.landings import LandingIn, LandingOut, LandingScore
from app.services.calibration import basis, iso, score_basis, site_of
from app.store import AssessmentRow, Conflict, LandingRow, Store


def _projection(assessment: AssessmentRow) -> SiteProjection | None:
    site = site_of(assessment)
    lat, lon = site.get("lat"), site.get("lon")
    if lat is None or lon is None:
        return None
    return SiteProjection(float(lat), float(lon))


def _place(
    assessment: AssessmentRow,
    lat: float | None,
    lon: float | None,
    east_m: float | None,
    north_m: float | None,
    field: str,
) -> tuple[float, float, float | None, float | None]:
    """East/north from the site and lat/lon (when the site has coordinates)."""
    projection = _projection(assessment)
    if lat is not None and lon is not None:
        if projection is None:
            raise PlanError.single(
                field,
                "the plan's site has no lat/lon, so a latitude and longitude cannot be placed "
                "on it: record the landing as east_m/north_m from the launch site",
            )
        e, n = projection.to_local(lon, lat)
        return float(e), float(n), lat, lon
    assert east_m is not None and north_m is not None
    if projection is None:
        return east_m, north_m, None, None
    lo, la = projection.to_lonlat(east_m, north_m)
    return east_m, north_m, float(la), float(lo)


def _new_row(
    assessment_id: str,
    place: tuple[float, float, float | None, float | None],
    landed_at: str | None,
    source: str,
    note: str,
    supersedes: str | None,
    file: dict[str, Any] | None = None,
) -> LandingRow:
    """A landing to append (the store gives its id and time): ``place`` is :func:`_place`'s
    east, north, lat, lon."""
    east, north, lat, lon = place
    return LandingRow(
        id="",
        assessment_id=assessment_id,
        east_m=east,
        north_m=north,
        lat=lat,
        lon=lon,
        landed_at=landed_at,
        source=source,
        note=note,
        file=file,
        supersedes=supersedes,
        recorded_at="",
    )


def _add(store: Store, row: LandingRow) -> LandingRow:
    try:
        return store.add_landing(row)
    except LookupError as exc:
        raise NotFound(f"no assessment {row.assessment_id}") from exc
    except Conflict as exc:
        raise PlanError.single("supersedes", str(exc)) from exc


def require_assessment(store: Store, assessment_id: str) -> AssessmentRow:
    row = store.get_assessment(assessment_id)
    if row is None:
        raise NotFound(f"no assessment {assessment_id}")
    return row


def record_landing(store: Store, assessment_id: str, body: LandingIn) -> LandingOut:
    """Append a landing given by position (POST .../landing)."""
    assessment = require_assessment(store, assessment_id)
    place = _place(assessment, body.lat, body.lon, body.east_m, body.north_m, "lat")
    row = _new_row(assessment_id, place, iso(body.time), body.source, body.note, body.supersedes)
    return landing_out(_add(store, row), assessment)


def record_landing_file(
    store: Store,
    assessment_id: str,
    text: str,
    filename: str,
    source: str,
    note: str,
    supersedes: str | None,
) -> LandingOut:
    """Append the landing a GPS file gives: its last valid fix on the ground."""
    if source not in ("gps", "observed", "tracker"):
        raise PlanError.single("source", f"{source!r} is not one of gps, observed, tracker")
    assessment = require_assessment(store, assessment_id)
    track = tracks.read_track(text, filename)
    found = tracks.landing_fix(track)
    fix = found.fix
    place = _place(assessment, fix.lat_deg, fix.lon_deg, None, None, "file")
    file = {
        "name": filename,
        "format": track.format,
        "fix": found.how,
        "alt_m": fix.alt_m,
        "fixes": len(track.fixes),
        "notes": list(track.notes),
    }
    row = _new_row(assessment_id, place, iso(fix.when), source, note, supersedes, file)
    return landing_out(_add(store, row), assessment)


# -- scores ------------------------------------------------------------------------------


def score(assessment: AssessmentRow, east_m: float, north_m: float) -> LandingScore | None:
    """The score of a landing against an assessment's prediction (None: it ran no drift),
    from its compact prediction (app/services/calibration.py)."""
    found = basis(assessment)
    return None if found is None else score_basis(found, east_m, north_m)


def landing_out(
    row: LandingRow,
    assessment: AssessmentRow,
    superseded_by: str | None = None,
) -> LandingOut:
    """The landing with its score."""
    s = score(assessment, row.east_m, row.north_m)
    return LandingOut(
        id=row.id,
        assessment_id=row.assessment_id,
        plan_id=assessment.plan_id,
        east_m=row.east_m,
        north_m=row.north_m,
        lat=row.lat,
        lon=row.lon,
        time=row.landed_at,
        source=row.source,  # type: ignore[arg-type]
        note=row.note,
        file=row.file,
        supersedes=row.supersedes,
        recorded_at=row.recorded_at,
        superseded_by=superseded_by,
        in_force=superseded_by is None,
        score=s,
        score_note=None if s is not None else "the assessment ran no drift: nothing to score",
    )


def plan_landings(store: Store, plan_id: str) -> list[LandingOut]:
    """The plan's landings in record order, each scored, the superseded ones marked."""
    rows = store.list_landings(plan_id)
    assessments = {a.id: a for a in store.list_assessments(plan_id)}
    superseded_by = {r.supersedes: r.id for r in rows if r.supersedes is not None}
    return [landing_out(r, assessments[r.assessment_id], superseded_by.get(r.id)) for r in rows]
