"""Site features from GeoJSON: every kind placed in local metres, every bad feature named."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pyproj import Geod
from shapely.geometry import Point, shape

from app.errors import PlanError
from app.formats.geojson import MapShape, parse_features, zones_feature_collection
from app.physics.projection import SiteProjection

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "geo"
SITE = SiteProjection(51.45, -2.58)
SCHEMA = json.loads((FIXTURES / "geojson.schema.json").read_text())


def _collection() -> dict[str, Any]:
    data: dict[str, Any] = json.loads((FIXTURES / "site_features.geojson").read_text())
    return data


def _errors(data: Any, projection: SiteProjection | None = SITE) -> list[tuple[str, str]]:
    with pytest.raises(PlanError) as info:
        parse_features(data, projection)
    return [(e.field, e.message) for e in info.value.errors]


def test_every_kind_is_read_and_placed() -> None:
    features = parse_features(_collection(), SITE)
    assert [f.kind for f in features] == [
        "dwelling",
        "populated_area",
        "road",
        "road",
        "parcel",
        "inaccessible",
    ]
    farm, hamlet, a38, lanes, field, wood = features
    assert farm.name == "Home Farm"
    # 0.018 deg north of the site along its meridian: compare with the geodesic distance
    _, _, metres = Geod(ellps="WGS84").inv(-2.58, 51.45, -2.58, 51.468)
    assert isinstance(farm.geometry, Point)
    assert farm.geometry.x == pytest.approx(0.0, abs=0.01)
    assert farm.geometry.y == pytest.approx(metres, abs=0.01)
    assert a38.road_class == "major" and a38.closed is False
    assert lanes.road_class == "minor" and lanes.closed is True
    assert lanes.geometry.geom_type == "MultiLineString"
    assert field.permission == "granted" and field.owner == "J. Smith"
    assert field.geometry.contains(Point(0, 0))
    assert wood.terrain == "forest"
    assert hamlet.geometry.area == pytest.approx(1390 * 1112, rel=0.01)


def test_local_metres_for_a_site_without_coordinates() -> None:
    data = {
        "type": "FeatureCollection",
        "frame": "local_m",
        "features": [
            {
                "type": "Feature",
                "geometry": {"type": "Point", "coordinates": [1200.0, -300.0]},
                "properties": {"kind": "dwelling", "name": "Keeper's cottage"},
            },
        ],
    }
    (cottage,) = parse_features(data, None)
    assert (cottage.geometry.x, cottage.geometry.y) == (1200.0, -300.0)
    # the same metres with a projection stay metres
    (same,) = parse_features(data, SITE)
    assert same.geometry.equals(cottage.geometry)


def test_lonlat_features_need_site_coordinates() -> None:
    errors = _errors(_collection(), None)
    assert errors[0][0] == "features.frame"
    assert "site.lat" in errors[0][1]


def test_not_a_feature_collection() -> None:
    assert _errors({"type": "Feature"})[0][0] == "features.type"
    assert _errors([])[0][0] == "features.type"
    assert _errors({"type": "FeatureCollection", "features": {}})[0][0] == "features.features"


def _broken(index: int, change: Any) -> dict[str, Any]:
    data = _collection()
    change(data["features"][index])
    return data


CASES = [
    # (index, change, field suffix, words in the message)
    (0, lambda f: f["properties"].update(kind="house"), "properties.kind", "'house' is not one"),
    (0, lambda f: f["properties"].pop("kind"), "properties.kind", "missing"),
    (4, lambda f: f["geometry"]["coordinates"][0].pop(), "geometry.coordinates", "does not close"),
    (
        4,
        lambda f: f["geometry"].update(
            coordinates=[
                [[-2.62, 51.44], [-2.54, 51.47], [-2.54, 51.44], [-2.62, 51.47], [-2.62, 51.44]]
            ]
        ),
        "geometry.coordinates",
        "Self-intersection",
    ),
    (
        0,
        lambda f: f["geometry"].update(coordinates=[51.468, -200.0]),
        "geometry.coordinates",
        "out of range",
    ),
    (
        0,
        lambda f: f["geometry"].update(coordinates=[-2.58, 95.0]),
        "geometry.coordinates",
        "latitude 95",
    ),
    (
        0,
        lambda f: f["geometry"].update(coordinates=[-2.58, "51"]),
        "geometry.coordinates",
        "numbers",
    ),
    (4, lambda f: f["properties"].pop("permission"), "properties.permission", "missing"),
    (4, lambda f: f["properties"].update(permission="maybe"), "properties.permission", "maybe"),
    (2, lambda f: f["properties"].pop("class"), "properties.class", "missing"),
    (2, lambda f: f["properties"].update(closed="no"), "properties.closed", "true or false"),
    (2, lambda f: f["geometry"].update(type="Polygon"), "geometry.coordinates", ""),
    (2, lambda f: f.update(geometry=None), "geometry", "no geometry"),
    (
        4,
        lambda f: f.update(geometry={"type": "Point", "coordinates": [-2.58, 51.45]}),
        "geometry.type",
        "a parcel must be a Polygon or MultiPolygon",
    ),
    (
        0,
        lambda f: f["geometry"].update(type="GeometryCollection"),
        "geometry.type",
        "not supported",
    ),
    (0, lambda f: f["geometry"].update(type="Circle"), "geometry.type", "not a GeoJSON geometry"),
    (0, lambda f: f.update(type="Thing"), "", "not a GeoJSON Feature"),
    (3, lambda f: f["geometry"]["coordinates"][1].pop(), "geometry.coordinates", "part 1"),
]


@pytest.mark.parametrize("index, change, suffix, words", CASES)
def test_bad_feature_is_named(index: int, change: Any, suffix: str, words: str) -> None:
    data = _broken(index, change)
    name = data["features"][index].get("properties", {}).get("name")
    errors = _errors(data)
    assert len(errors) == 1, errors
    field, message = errors[0]
    assert field == f"features.features.{index}" + (f".{suffix}" if suffix else "")
    assert words in message
    if name and suffix:
        assert name in message


def test_every_problem_is_reported_and_none_dropped() -> None:
    data = _collection()
    data["features"][0]["properties"]["kind"] = "house"
    data["features"][4]["properties"].pop("permission")
    data["features"].append({"type": "Feature", "geometry": None, "properties": {"kind": "road"}})
    fields = [f for f, _ in _errors(data)]
    assert fields == [
        "features.features.0.properties.kind",
        "features.features.4.properties.permission",
        "features.features.6.geometry",
        "features.features.6.properties.class",
    ]


def test_name_falls_back_to_id_then_index() -> None:
    data = _collection()
    data["features"][0]["properties"].pop("name")
    data["features"][0]["properties"]["kind"] = "shed"
    data["features"][1]["properties"].pop("name")
    data["features"][1]["properties"]["kind"] = "shed"
    messages = [m for _, m in _errors(data)]
    assert "'farm-1'" in messages[0] and "'feature 1'" in messages[1]


def test_crs_member_is_refused() -> None:
    data = _collection()
    data["crs"] = {"type": "name", "properties": {"name": "EPSG:27700"}}
    assert _errors(data)[0][0] == "features.crs"


def test_writer_output_is_rfc7946() -> None:
    ring = shapely.Polygon([(0, 0), (0, 0.01), (0.01, 0.01), (0.01, 0)])  # clockwise
    shapes = [MapShape("red", ring, {"zone": "red"}), MapShape("site", Point(-2.58, 51.45))]
    scatter = np.array([[-2.58, 51.46], [-2.57, 51.47]])
    out = zones_feature_collection(shapes, frame="lonlat", landing_points=scatter)
    jsonschema.validate(json.loads(json.dumps(out)), SCHEMA)
    polygon = out["features"][0]["geometry"]
    coords = polygon["coordinates"][0]
    assert coords[0] == coords[-1]
    assert shapely.LinearRing(coords).is_ccw  # turned counter-clockwise
    assert shape(polygon).equals(ring)
    assert out["features"][2]["geometry"]["type"] == "MultiPoint"
    assert out["features"][2]["properties"]["samples"] == 2


def test_writer_in_local_metres_says_so() -> None:
    out = zones_feature_collection([MapShape("site", Point(0, 0))], frame="local_m")
    assert out["frame"] == "local_m" and "metres" in out["note"]
    assert out["features"][0]["properties"]["frame"] == "local_m"


def test_fixture_is_untouched_by_parsing() -> None:
    data = _collection()
    before = copy.deepcopy(data)
    parse_features(data, SITE)
    assert data == before


_JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**400), 10**400)
    | st.floats()
    | st.text(max_size=5),
    lambda children: (
        st.lists(children, max_size=5)
        | st.dictionaries(
            st.sampled_from(["type", "coordinates", "kind", "name"]), children, max_size=4
        )
    ),
    max_leaves=30,
)
_GEOMETRY = st.fixed_dictionaries(
    {
        "type": st.sampled_from(["Point", "LineString", "Polygon", "MultiPolygon", "Nope"]),
        "coordinates": _JSON,
    }
)
_FEATURE = st.fixed_dictionaries(
    {
        "type": st.just("Feature"),
        "geometry": _GEOMETRY | _JSON,
        "properties": st.fixed_dictionaries(
            {
                "kind": st.sampled_from(["dwelling", "road", "parcel", "inaccessible", "x"]),
                "name": _JSON,
                "class": st.sampled_from(["major", "minor"]),
                "permission": st.sampled_from(["granted", "refused", "unknown"]),
                "closed": _JSON,
                "owner": _JSON,
            }
        )
        | _JSON,
    }
)


@settings(max_examples=80, deadline=None)
@given(features=st.lists(_FEATURE, max_size=4), frame=st.sampled_from(["lonlat", "local_m", 7]))
def test_any_input_is_read_or_refused_by_name(features: list[Any], frame: Any) -> None:
    # Hostile input: either parsed, or a PlanError naming the features; never another error.
    data = {"type": "FeatureCollection", "frame": frame, "features": features}
    try:
        parsed = parse_features(data, SITE)
    except PlanError as exc:
        assert exc.errors and all(e.field.startswith("features") for e in exc.errors)
    else:
        assert len(parsed) == len(features)


def test_huge_integer_coordinate_is_refused() -> None:
    data = _collection()
    data["features"][0]["geometry"]["coordinates"] = [10**400, 0]
    assert "finite" in _errors(data)[0][1]


def test_swapped_lon_lat_is_refused() -> None:
    data = _collection()
    data["features"][0]["geometry"]["coordinates"] = [51.468, -2.58]  # [lat, lon]
    ((field, message),) = _errors(data)
    assert field == "features.features.0.geometry.coordinates"
    assert "Home Farm" in message and "swapped" in message
