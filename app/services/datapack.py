"""The data pack's content, from a stored assessment: its key numbers, wind table, zone
sizes, findings and warnings in the chosen unit system (app/quantities.py), the site's
features in local metres, and the signed decision's digest. The drawing of the PDF and the
zones picture is app/services/datapack_pdf.py; the files of a stored assessment and the
decision that signs one, app/services/datapack_files.py.

The PDF is a function of the stored assessment, its plan's name, the unit system and the
program (no creation date is written into it): the same assessment in the same units gives
the same bytes, so the SHA-256 a signed decision stores (:func:`datapack_sha256`) can be
checked by downloading ``GET /api/v1/assessments/{id}/datapack.pdf?units=...`` again with the
same program (a new matplotlib can change the bytes; the record keeps the digest of what was
signed). A decision is signed on the PDF of the units the page offered
(:func:`app.services.datapack_files.sign`).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from app.quantities import Units, plain_words
from app.store import AssessmentRow
from app.units import ALTITUDE_TO_M, SPEED_TO_MS

US = Units("us")


@dataclass(frozen=True)
class Feature:
    kind: str
    name: str
    xy_m: np.ndarray  # (n, 2) east/north metres, NaN rows between parts


def datapack_sha256(pdf: bytes) -> str:
    """The hex SHA-256 of a data pack PDF (what a signed decision stores)."""
    return hashlib.sha256(pdf).hexdigest()


# -- the numbers ------------------------------------------------------------------------


def _num(value: Any, digits: int = 0) -> str | None:
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        return f"{value:,.{digits}f}"
    return None


def _float(value: Any) -> float | None:
    return float(value) if _num(value) is not None else None


def zone_size_words(zone: dict[str, Any], u: Units = US) -> str:
    """A zone's real size: a circle's radius, the ellipse's full length x width (twice the
    semi-axes) with its long axis's bearing (true), in ``u``."""
    size = u.zone_size(zone)
    if size == "–":
        return "see the zones file"
    return size if size.startswith("radius") else f"ellipse {size}"


def zone_size_short(zone: dict[str, Any], u: Units = US) -> str:
    """:func:`zone_size_words` for a narrow table ("radius 1.58 mi", "0.97 x 0.83 mi, 240°")."""
    if _float(zone.get("radius_m")) is not None:
        return f"radius {u.far(float(zone['radius_m']))}"
    ellipse = zone.get("ellipse") or {}
    if "semi_major_m" in ellipse:
        length = u.far(2 * float(ellipse["semi_major_m"])).split(" ")[0]
        width = u.far(2 * float(ellipse["semi_minor_m"]))
        axis = float(ellipse.get("major_axis_bearing_deg") or 0.0)
        return f"{length} x {width}, axis {axis:03.0f}°"
    return "see the zones file"


def key_numbers(row: AssessmentRow, u: Units = US) -> list[tuple[str, str]]:
    """The key numbers of page 1, from the stored input and answer (absent ones left out),
    in ``u``."""
    plan, answer = row.input, row.answer
    site, flight = plan.get("site") or {}, plan.get("flight") or {}
    drift = answer.get("drift") or {}
    mean = drift.get("mean_landing") or {}
    ballistic = answer.get("ballistic") or {}
    descent = drift.get("descent") or {}
    apogee = _float(flight.get("apogee_m_agl"))
    dwelling = _float(answer.get("nearest_dwelling_m"))
    if dwelling is None:
        dwelling = _float(site.get("distance_to_nearest_dwelling_m"))
    rows: list[tuple[str, str | None]] = [
        ("Site", site.get("name")),
        ("Apogee", f"{u.height(apogee)} AGL" if apogee is not None else None),
        ("Launch time", row.launch_time or "not given"),
        (
            "Mean landing",
            f"{u.distance(mean['range_m'])} at {mean['bearing_deg']:03.0f} deg true"
            if _num(mean.get("range_m")) and _num(mean.get("bearing_deg"))
            else None,
        ),
        ("Descent time", f"{descent['time_s']:,.0f} s" if _num(descent.get("time_s")) else None),
        (
            "Touchdown speed",
            u.speed(descent["touchdown_speed_ms"])
            if _num(descent.get("touchdown_speed_ms"))
            else None,
        ),
        (
            "Max ballistic range",
            u.distance(ballistic["max_range_m"]) if _num(ballistic.get("max_range_m")) else None,
        ),
        ("Nearest dwelling", u.distance(dwelling) if dwelling is not None else None),
        (
            "Samples, seed",
            f"{drift.get('samples', '?'):,} samples, seed {row.seed}"
            if isinstance(drift.get("samples"), int)
            else f"seed {row.seed}",
        ),
        ("Model", row.model_version.split()[0] if row.model_version else None),
    ]
    return [(k, v) for k, v in rows if v]


def wind_table(row: AssessmentRow, u: Units = US) -> tuple[list[str], list[list[str]]]:
    """The day's wind in ``u`` (altitude ft or m, speed kt or m/s), for the table of page 1."""
    wind = row.wind or {}
    to_m = ALTITUDE_TO_M.get(wind.get("altitude_unit", "ft"), 1.0)
    to_ms = SPEED_TO_MS.get(wind.get("speed_unit", "kt"), 1.0)
    head = [
        f"altitude ({u.height_unit})",
        f"{wind.get('direction', 'from')} (deg)",
        f"speed ({u.wind_unit})",
    ]
    body = []
    for level in wind.get("levels") or []:
        direction = "VRB" if level.get("variable") else f"{float(level['direction_deg']):03.0f}"
        altitude = u.height_number(float(level["altitude"]) * to_m)
        body.append([altitude, direction, u.wind_number(float(level["speed"]) * to_ms)])
    return head, body


def wind_levels_si(row: AssessmentRow) -> list[tuple[float, float, float]]:
    """The day's wind levels that have a direction, lowest first, as (altitude m, speed
    m/s, direction deg as the wind gives it): the picture's wind arrows."""
    wind = row.wind or {}
    to_m = ALTITUDE_TO_M.get(wind.get("altitude_unit", "ft"), 1.0)
    to_ms = SPEED_TO_MS.get(wind.get("speed_unit", "kt"), 1.0)
    levels = [
        (float(lv["altitude"]) * to_m, float(lv["speed"]) * to_ms, float(lv["direction_deg"]))
        for lv in wind.get("levels") or []
        if not lv.get("variable")
    ]
    return sorted(levels)


Labels = Callable[[str], str] | None


def findings_text(answer: dict[str, Any], u: Units = US, labels: Labels = None) -> list[str]:
    """Each finding of the decision for paper: its severity, its words in ``u`` (a safety
    code's id left out: its rule's words say it; plan paths by ``labels``)."""
    decision = answer.get("decision") or {}
    out = []
    for f in decision.get("findings") or []:
        if isinstance(f, dict):
            severity = str(f.get("severity", "")).replace("_", " ")
            words = plain_words(str(f.get("message", "")), u, labels)
            out.append(f"[{severity}] {words}".strip())
    return out


def warnings_text(answer: dict[str, Any], u: Units = US, labels: Labels = None) -> list[str]:
    return [plain_words(w, u, labels) for w in dict.fromkeys(answer.get("warnings") or [])]


def inputs_text(plan: dict[str, Any]) -> list[str]:
    """The stored inputs, as stored (SI: the record's own words)."""
    lines = []
    for part in ("site", "rocket", "flight", "atmosphere", "simulation"):
        block = plan.get(part) or {}
        if isinstance(block, dict):
            items = ", ".join(
                f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}"
                for k, v in block.items()
                if not isinstance(v, dict | list)
            )
            lines.append(f"{part}: {items}")
    return lines


# -- the geometry ----------------------------------------------------------------------


def _ring(geometry: dict[str, Any]) -> np.ndarray | None:
    kind, coords = geometry.get("type"), geometry.get("coordinates")
    if not coords:
        return None
    polygons = [coords] if kind == "Polygon" else coords if kind == "MultiPolygon" else []
    if not polygons:
        return None
    return np.asarray(polygons[0][0], dtype=np.float64)


def zone_outline_m(zone: dict[str, Any]) -> np.ndarray | None:
    """A zone's outline in east/north metres: its local geometry, its ellipse or its circle."""
    ring = _ring(zone.get("geometry_local") or {})
    if ring is not None:
        return ring
    t = np.linspace(0.0, 2.0 * np.pi, 241)
    ellipse = zone.get("ellipse")
    if ellipse:
        a, b = float(ellipse["semi_major_m"]), float(ellipse["semi_minor_m"])
        theta = np.radians(float(ellipse["major_axis_bearing_deg"]))
        along, across = a * np.cos(t), b * np.sin(t)
        # A bearing counts clockwise from north: the major axis points (sin, cos).
        east = float(ellipse["center_east_m"]) + along * np.sin(theta) + across * np.cos(theta)
        north = float(ellipse["center_north_m"]) + along * np.cos(theta) - across * np.sin(theta)
        return np.column_stack([east, north])
    if zone.get("radius_m") is not None:
        r = float(zone["radius_m"])
        ce, cn = float(zone.get("center_east_m") or 0.0), float(zone.get("center_north_m") or 0.0)
        return np.column_stack([ce + r * np.sin(t), cn + r * np.cos(t)])
    return None


def site_features(plan: dict[str, Any]) -> list[Feature]:
    """The stored plan's site features in local metres (none when it has none)."""
    data = plan.get("features")
    if not data or not data.get("features"):
        return []
    from app.formats.geojson import parse_features
    from app.physics.projection import SiteProjection

    site = plan.get("site") or {}
    projection = (
        SiteProjection(float(site["lat"]), float(site["lon"]))
        if site.get("lat") is not None and site.get("lon") is not None
        else None
    )
    out = []
    for f in parse_features(data, projection):
        blocks: list[np.ndarray] = []
        for part in shapely.get_parts(f.geometry):
            ring = part.exterior if part.geom_type == "Polygon" else part
            blocks += [shapely.get_coordinates(ring), np.full((1, 2), np.nan)]
        xy = np.concatenate(blocks[:-1]) if blocks else np.empty((0, 2))
        out.append(Feature(f.kind, f.name or f.kind, xy))
    return out


def close_up_limits_m(row: AssessmentRow) -> tuple[float, float, float, float] | None:
    """East/north metre limits around the landing area (landing points and the green zone)."""
    drift = row.answer.get("drift") or {}
    blocks = [np.asarray(drift.get("landing_points") or [], dtype=np.float64).reshape(-1, 2)]
    green = (row.answer.get("zones") or {}).get("green")
    if isinstance(green, dict):
        ring = zone_outline_m(green)
        if ring is not None:
            blocks.append(ring)
    xy = np.concatenate(blocks)
    if not len(xy):
        return None
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    pad = 0.15 * float(max(hi - lo)) + 50.0
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad
