"""Site features in, zones out: GeoJSON (RFC 7946).

Reading
-------
``plan.features`` is a GeoJSON FeatureCollection. Each feature's ``properties.kind`` is one of
``dwelling``, ``populated_area``, ``road`` (``class``: ``major`` | ``minor``; ``closed``:
true | false, default false), ``parcel`` (``permission``: ``granted`` | ``refused`` |
``unknown``; ``owner``: a name) or ``inaccessible`` (``terrain``: forest, water, mud
flats...). ``name`` (or the feature's ``id``) names it in findings and errors.

Coordinates are lon/lat (RFC 7946) by default. A site without coordinates gives its
features in local metres, east and north of the launch site, and says so with the
top-level foreign member ``"frame": "local_m"`` (RFC 7946 section 6.1 allows foreign
members; the old ``crs`` member is refused, as RFC 7946 removed it). ``"frame": "lonlat"``
is the default.

Nothing is dropped silently: every problem of every feature is reported, as a
:class:`~app.errors.PlanError` naming ``features.features.<index>`` and the feature's name.

Writing
-------
:func:`zones_feature_collection` writes the zones, the launch site, the mean landing point
and the landing scatter; exterior rings counter-clockwise, holes clockwise, closed rings,
[lon, lat] order (7 decimals, about 1 cm). Without site coordinates the output is in local
metres and says so (``frame: local_m`` at the top and in every feature's properties).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import mapping, shape
from shapely.geometry.base import BaseGeometry

from app.errors import FieldError, PlanError
from app.physics.decision import KINDS, SiteFeature
from app.physics.projection import SiteProjection

FRAMES = ("lonlat", "local_m")
GEOMETRY_TYPES = ("Point", "MultiPoint", "LineString", "MultiLineString", "Polygon", "MultiPolygon")
_POINTS = ("Point", "MultiPoint")
_LINES = ("LineString", "MultiLineString")
_AREAS = ("Polygon", "MultiPolygon")
ALLOWED_GEOMETRY = {
    "dwelling": _POINTS + _AREAS,
    "populated_area": _POINTS + _AREAS,
    "road": _LINES,
    "parcel": _AREAS,
    "inaccessible": _AREAS,
}
LOCAL_LIMIT_M = 1_000_000.0
PREFIX = "features"


class _Problems:
    """Collects the problems of one feature; ``field`` paths start at ``features``."""

    def __init__(self) -> None:
        self.errors: list[FieldError] = []

    def add(self, path: str, message: str) -> None:
        self.errors.append(FieldError(f"{PREFIX}.{path}" if path else PREFIX, message))


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _finite(value: float | int) -> bool:
    # JSON integers have no size limit: one too large for a float is not a coordinate.
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _frame(data: dict[str, Any], problems: _Problems) -> str:
    if "crs" in data:
        problems.add(
            "crs",
            'RFC 7946 has no crs member: give lon/lat, or local metres with "frame": "local_m"',
        )
    frame = data.get("frame", "lonlat")
    if frame not in FRAMES:
        problems.add("frame", f"{frame!r} is not one of {', '.join(FRAMES)}")
        return "lonlat"
    return str(frame)


def _check_position(pos: Any, frame: str) -> str | None:
    """Why ``pos`` is not a position, or None."""
    if not isinstance(pos, list | tuple) or len(pos) not in (2, 3):
        return f"{_short(pos)} is not a position [x, y] or [x, y, z]"
    if not all(_is_number(v) for v in pos):
        return f"{_short(pos)}: positions are numbers"
    if not all(_finite(v) for v in pos):
        return f"{_short(pos)}: positions must be finite numbers"
    x, y = float(pos[0]), float(pos[1])
    if frame == "lonlat":
        if not -180.0 <= x <= 180.0:
            return f"longitude {x:g} is out of range (-180 to 180; RFC 7946 order is [lon, lat])"
        if not -90.0 <= y <= 90.0:
            return f"latitude {y:g} is out of range (-90 to 90; RFC 7946 order is [lon, lat])"
    elif abs(x) > LOCAL_LIMIT_M or abs(y) > LOCAL_LIMIT_M:
        return f"[{x:g}, {y:g}] m is more than {LOCAL_LIMIT_M / 1000:,.0f} km from the site"
    return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _check_positions(seq: Any, frame: str, minimum: int, what: str) -> str | None:
    if not isinstance(seq, list | tuple):
        return f"{what} must be a list of positions"
    if len(seq) < minimum:
        return f"{what} has {len(seq)} positions; it needs at least {minimum}"
    for pos in seq:
        problem = _check_position(pos, frame)
        if problem:
            return problem
    return None


def _check_ring(ring: Any, frame: str, what: str) -> str | None:
    problem = _check_positions(ring, frame, 4, what)
    if problem:
        return problem
    if list(ring[0][:2]) != list(ring[-1][:2]):
        return f"{what} does not close (its first and last positions differ)"
    return None


def _check_coordinates(kind: str, coords: Any, frame: str) -> str | None:
    """Why the coordinates of a geometry of type ``kind`` are wrong, or None."""
    if kind == "Point":
        return _check_position(coords, frame)
    if kind in ("MultiPoint", "LineString"):
        return _check_positions(coords, frame, 1 if kind == "MultiPoint" else 2, kind)
    if kind == "Polygon":
        if not isinstance(coords, list | tuple) or not coords:
            return "a Polygon needs at least one ring"
        for i, ring in enumerate(coords):
            problem = _check_ring(ring, frame, "the outer ring" if i == 0 else f"hole {i}")
            if problem:
                return problem
        return None
    part_kind = kind.removeprefix("Multi")
    if not isinstance(coords, list | tuple) or not coords:
        return f"a {kind} needs at least one part"
    for i, part in enumerate(coords):
        problem = _check_coordinates(part_kind, part, frame)
        if problem:
            return f"part {i}: {problem}"
    return None


def _geometry(raw: Any, frame: str, where: str, label: str, problems: _Problems) -> Any:
    """A valid shapely geometry of the feature, or None with the problem recorded."""
    if not isinstance(raw, dict):
        problems.add(f"{where}.geometry", f"{label}: has no geometry (null or not an object)")
        return None
    kind = raw.get("type")
    if kind == "GeometryCollection":
        problems.add(
            f"{where}.geometry.type",
            f"{label}: a GeometryCollection is not supported; give each part as its own feature",
        )
        return None
    if kind not in GEOMETRY_TYPES:
        problems.add(
            f"{where}.geometry.type",
            f"{label}: {_short(kind)} is not a GeoJSON geometry type ({', '.join(GEOMETRY_TYPES)})",
        )
        return None
    problem = _check_coordinates(str(kind), raw.get("coordinates"), frame)
    if problem:
        problems.add(f"{where}.geometry.coordinates", f"{label}: {problem}")
        return None
    geometry = shape({"type": kind, "coordinates": raw["coordinates"]})
    if not geometry.is_valid:
        reason = shapely.is_valid_reason(geometry)
        problems.add(
            f"{where}.geometry.coordinates",
            f"{label}: the {kind} is not valid ({reason}); a ring must not cross itself",
        )
        return None
    return geometry


def _name(feature: dict[str, Any], properties: dict[str, Any], index: int) -> str:
    name = properties.get("name")
    if isinstance(name, str) and name.strip():
        return name.strip()
    if isinstance(feature.get("id"), str | int) and not isinstance(feature.get("id"), bool):
        return str(feature["id"])
    return f"feature {index}"


def _choice(
    props: dict[str, Any],
    key: str,
    allowed: Sequence[str],
    where: str,
    label: str,
    problems: _Problems,
) -> str | None:
    value = props.get(key)
    if value is None:
        problems.add(f"{where}.properties.{key}", f"{label}: missing (one of {', '.join(allowed)})")
        return None
    if value not in allowed:
        problems.add(
            f"{where}.properties.{key}",
            f"{label}: {_short(value)} is not one of {', '.join(allowed)}",
        )
        return None
    return str(value)


def _optional_text(
    props: dict[str, Any], key: str, where: str, label: str, problems: _Problems
) -> str | None:
    value = props.get(key)
    if value is None:
        return None
    if not isinstance(value, str):
        problems.add(f"{where}.properties.{key}", f"{label}: must be text")
        return None
    return value


def _feature(
    raw: Any, index: int, frame: str, problems: _Problems
) -> tuple[str, dict[str, Any], BaseGeometry] | None:
    where = f"features.{index}"
    if not isinstance(raw, dict) or raw.get("type") != "Feature":
        problems.add(
            where, f'feature {index}: not a GeoJSON Feature (an object with "type": "Feature")'
        )
        return None
    props = raw.get("properties")
    if not isinstance(props, dict):
        problems.add(f"{where}.properties", f"feature {index}: needs properties with a kind")
        props = {}
    name = _name(raw, props, index)
    label = f"feature {name!r}"
    n_before = len(problems.errors)
    kind = _choice(props, "kind", KINDS, where, label, problems)
    geometry = _geometry(raw.get("geometry"), frame, where, label, problems)
    attrs: dict[str, Any] = {"name": name}
    if kind == "road":
        attrs["road_class"] = _choice(props, "class", ("major", "minor"), where, label, problems)
        closed = props.get("closed", False)
        if not isinstance(closed, bool):
            problems.add(f"{where}.properties.closed", f"{label}: must be true or false")
        attrs["closed"] = closed is True
    elif kind == "parcel":
        attrs["permission"] = _choice(
            props, "permission", ("granted", "refused", "unknown"), where, label, problems
        )
        attrs["owner"] = _optional_text(props, "owner", where, label, problems)
    elif kind == "inaccessible":
        attrs["terrain"] = _optional_text(props, "terrain", where, label, problems)
    if kind is not None and geometry is not None:
        if geometry.geom_type not in ALLOWED_GEOMETRY[kind]:
            problems.add(
                f"{where}.geometry.type",
                f"{label}: a {kind} must be a "
                f"{' or '.join(ALLOWED_GEOMETRY[kind])}, not a {geometry.geom_type}",
            )
    if len(problems.errors) > n_before or kind is None or geometry is None:
        return None
    return kind, attrs, geometry


def parse_features(data: Any, projection: SiteProjection | None) -> list[SiteFeature]:
    """The site features of ``plan.features``, in local metres from the launch site.

    Parameters
    ----------
    data
        The FeatureCollection as parsed JSON.
    projection
        The site's projection; None when the site has no coordinates (then only
        ``"frame": "local_m"`` features can be placed).

    Raises
    ------
    PlanError
        Every problem found, each naming ``features.features.<index>`` and the feature.
    """
    problems = _Problems()
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        problems.add("type", 'must be a GeoJSON FeatureCollection ("type": "FeatureCollection")')
        raise PlanError(problems.errors)
    frame = _frame(data, problems)
    raw_features = data.get("features")
    if not isinstance(raw_features, list):
        problems.add("features", "must be a list of GeoJSON Features")
        raise PlanError(problems.errors)
    if frame == "lonlat" and projection is None and raw_features:
        problems.add(
            "frame",
            "the features are in lon/lat but the site has no lat and lon: "
            'give site.lat and site.lon, or give the features in metres with "frame": '
            '"local_m"',
        )
    parsed = [_feature(raw, i, frame, problems) for i, raw in enumerate(raw_features)]
    if problems.errors:
        raise PlanError(problems.errors)
    out: list[SiteFeature] = []
    for index, item in enumerate(parsed):
        assert item is not None
        kind, attrs, geometry = item
        if frame == "lonlat":
            assert projection is not None
            geometry = projection.geometry_to_local(shapely.force_2d(geometry))
        else:
            geometry = shapely.force_2d(geometry)
        distance_m = float(shapely.Point(0.0, 0.0).distance(geometry))
        if distance_m > LOCAL_LIMIT_M:
            # Most often [lat, lon] given for [lon, lat]: such a feature would check nothing.
            problems.add(
                f"features.{index}.geometry.coordinates",
                f"feature {attrs['name']!r}: is {distance_m / 1000:,.0f} km from the launch "
                "site (more than 1,000 km): are longitude and latitude swapped? RFC 7946 "
                "order is [lon, lat]",
            )
        out.append(SiteFeature(index=index, kind=kind, geometry=geometry, **attrs))
    if problems.errors:
        raise PlanError(problems.errors)
    return out


# -- writing -------------------------------------------------------------------------------


@dataclass(frozen=True)
class MapShape:
    """A geometry to write, in the output frame (lon/lat degrees or local metres)."""

    name: str
    geometry: BaseGeometry
    properties: dict[str, Any] = field(default_factory=dict)


def _rounded(value: Any, digits: int) -> Any:
    if isinstance(value, list | tuple):
        return [_rounded(v, digits) for v in value]
    return round(float(value), digits)


def geometry_json(geometry: BaseGeometry, frame: str) -> dict[str, Any]:
    """RFC 7946 geometry: exterior rings counter-clockwise, holes clockwise, rounded."""
    oriented = shapely.orient_polygons(geometry, exterior_cw=False)
    raw = mapping(oriented)
    digits = 7 if frame == "lonlat" else 2
    return {"type": raw["type"], "coordinates": _rounded(raw["coordinates"], digits)}


def zones_feature_collection(
    shapes: Sequence[MapShape],
    *,
    frame: str,
    landing_points: NDArray[np.float64] | None = None,
    properties: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """A FeatureCollection of ``shapes`` and the landing scatter (one MultiPoint feature).

    ``landing_points`` is (n, 2) in the output frame. ``properties`` go on every feature
    beside the frame.
    """
    common = {"frame": frame, **(properties or {})}
    features: list[dict[str, Any]] = []
    for item in shapes:
        features.append(
            {
                "type": "Feature",
                "geometry": geometry_json(item.geometry, frame),
                "properties": {"name": item.name, **item.properties, **common},
            }
        )
    if landing_points is not None and len(landing_points):
        scatter = shapely.multipoints(np.asarray(landing_points, dtype=float))
        features.append(
            {
                "type": "Feature",
                "geometry": geometry_json(scatter, frame),
                "properties": {
                    "name": "landing points",
                    "layer": "landing_points",
                    "samples": int(len(landing_points)),
                    **common,
                },
            }
        )
    out: dict[str, Any] = {"type": "FeatureCollection", "frame": frame, "features": features}
    if frame == "local_m":
        out["note"] = (
            "coordinates are metres east and north of the launch site (the site has no lat/lon),"
            " not RFC 7946 lon/lat"
        )
    return out
