"""The site projection: exact distances and bearings from the site, centimetre round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyproj import Geod
from shapely.geometry import Polygon

from app.physics.errors import ModelInputError
from app.physics.projection import SiteProjection

GEOD = Geod(ellps="WGS84")


@pytest.mark.parametrize("lat, lon", [(51.45, -2.58), (0.0, 0.0), (-33.9, 151.2), (69.6, 19.0)])
def test_geodesic_30_km_lands_at_30_km_on_its_bearing(lat: float, lon: float) -> None:
    # An independent method: walk 30 km along the geodesic (pyproj.Geod) and project back.
    proj = SiteProjection(lat, lon)
    bearings = np.arange(0.0, 360.0, 22.5)
    lons, lats, _ = GEOD.fwd(np.full(16, lon), np.full(16, lat), bearings, np.full(16, 30_000.0))
    east, north = proj.to_local(lons, lats)
    rad = np.radians(bearings)
    assert np.max(np.abs(east - 30_000.0 * np.sin(rad))) < 0.01
    assert np.max(np.abs(north - 30_000.0 * np.cos(rad))) < 0.01


def test_site_is_the_origin() -> None:
    east, north = SiteProjection(51.45, -2.58).to_local(-2.58, 51.45)
    assert abs(float(east)) < 1e-6 and abs(float(north)) < 1e-6


@settings(max_examples=60, deadline=None)
@given(
    lat=st.floats(-80, 80),
    lon=st.floats(-179, 179),
    east=st.floats(-30_000, 30_000),
    north=st.floats(-30_000, 30_000),
)
def test_round_trip_within_a_centimetre(lat: float, lon: float, east: float, north: float) -> None:
    proj = SiteProjection(lat, lon)
    lo, la = proj.to_lonlat(east, north)
    e2, n2 = proj.to_local(lo, la)
    assert math.hypot(float(e2) - east, float(n2) - north) < 0.01


def test_geometry_round_trip() -> None:
    proj = SiteProjection(51.45, -2.58)
    square = Polygon([(-30_000, -30_000), (30_000, -30_000), (30_000, 30_000), (-30_000, 30_000)])
    back = proj.geometry_to_local(proj.geometry_to_lonlat(square))
    diffs = np.abs(np.asarray(back.exterior.coords) - np.asarray(square.exterior.coords))
    assert diffs.max() < 0.01
    # 30 km north of Bristol is about 0.27 degrees of latitude.
    lonlat = proj.geometry_to_lonlat(square)
    assert lonlat.bounds[3] == pytest.approx(51.45 + 30_000 / 111_250, abs=0.002)


@pytest.mark.parametrize("lat, lon", [(91.0, 0.0), (0.0, 181.0), (float("nan"), 0.0)])
def test_bad_site_is_refused(lat: float, lon: float) -> None:
    with pytest.raises(ModelInputError):
        SiteProjection(lat, lon)
