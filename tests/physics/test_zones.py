"""Zones: polygons that hold their true circles and ellipses, margins, the blue/amber warning."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point

from app.physics.ellipses import Ellipse, Scatter
from app.physics.errors import ModelInputError
from app.physics.zones import build_zones, circle_zone, ellipse_polygon, green_zone


def _ellipse_boundary(e: Ellipse, n: int = 5000) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n)
    x, y = e.semi_major_m * np.cos(t), e.semi_minor_m * np.sin(t)
    b = math.radians(e.major_axis_bearing_deg)
    # major axis unit vector (east, north) = (sin b, cos b); minor = (-cos b, sin b) rotated
    east = e.center_east_m + x * math.sin(b) - y * math.cos(b)
    north = e.center_north_m + x * math.cos(b) + y * math.sin(b)
    return np.column_stack([east, north])


@settings(max_examples=30, deadline=None)
@given(radius=st.floats(1.0, 60_000.0))
def test_circle_holds_the_true_circle_within_a_metre(radius: float) -> None:
    zone = circle_zone("amber", radius)
    ring = np.asarray(zone.polygon.exterior.coords)
    r = np.hypot(ring[:, 0], ring[:, 1])
    assert r.min() >= radius * (1 - 1e-12)  # vertices never inside the circle
    assert r.max() - radius < min(1.0, 2e-5 * radius)
    # the polygon's edges come no nearer the site than the radius: it holds the circle
    assert zone.polygon.exterior.distance(Point(0, 0)) >= radius * (1 - 1e-9)
    assert zone.polygon.exterior.is_ccw


def test_circle_meets_by_exact_distance() -> None:
    zone = circle_zone("blue", 1000.0)
    assert zone.meets(Point(999.99, 0))
    assert not zone.meets(Point(0, 1000.01))
    assert zone.meets(shapely.LineString([(-5000, 1000), (5000, 1000)]))
    assert zone.polygon.area == pytest.approx(math.pi * 1e6, rel=1e-4)


def test_zero_radius_circle_holds_only_the_site() -> None:
    zone = circle_zone("blue", 0.0)
    assert zone.polygon.is_empty
    assert zone.meets(shapely.LineString([(-1, 0), (1, 0)]))
    assert not zone.meets(Point(0.5, 0))


def test_negative_radius_is_refused() -> None:
    with pytest.raises(ModelInputError):
        circle_zone("red", -1.0)


@pytest.mark.parametrize("bearing", [0.0, 30.0, 90.0, 135.0, 179.0])
def test_ellipse_polygon_holds_the_ellipse_on_its_bearing(bearing: float) -> None:
    e = Ellipse(1200.0, -300.0, 2000.0, 500.0, bearing)
    poly = ellipse_polygon(e)
    boundary = _ellipse_boundary(e)
    assert shapely.covers(poly, shapely.points(boundary)).all()
    assert poly.exterior.distance(shapely.points(boundary)).max() < 0.05
    # the far tip of the major axis is semi_major along the bearing
    b = math.radians(bearing)
    tip = Point(1200 + 2000 * math.sin(b), -300 + 2000 * math.cos(b))
    assert poly.exterior.distance(tip) < 0.05
    assert poly.area == pytest.approx(math.pi * 2000 * 500, rel=1e-4)
    assert poly.exterior.is_ccw


def test_green_polygon_of_gaussian_samples_holds_p() -> None:
    # the drift's probability ellipse (app.physics.ellipses) drawn by ellipse_polygon
    rng = np.random.default_rng(7)
    n = 40_000
    # sigma 300 m along bearing 60 deg, 100 m across it, centred at (1000, 2000)
    along, across = rng.normal(0, 300, n), rng.normal(0, 100, n)
    b = math.radians(60)
    east = 1000 + along * math.sin(b) - across * math.cos(b)
    north = 2000 + along * math.cos(b) + across * math.sin(b)
    for p in (0.5, 0.95, 0.997):
        e = Scatter.of(east, north).probability_ellipse(p)
        k = math.sqrt(-2 * math.log(1 - p))
        assert e.semi_major_m == pytest.approx(300 * k, rel=0.02)
        assert e.semi_minor_m == pytest.approx(100 * k, rel=0.02)
        assert e.major_axis_bearing_deg == pytest.approx(60, abs=1)
        inside = shapely.contains_xy(ellipse_polygon(e), east, north).mean()
        assert inside == pytest.approx(p, abs=0.01)


def test_green_margin_in_metres_and_percent() -> None:
    e = Ellipse(3000.0, 0.0, 800.0, 400.0, 90.0)
    plain = green_zone(e)
    by_m = green_zone(e, margin_m=200.0)
    by_pct = green_zone(e, margin_percent=50.0)
    # a buffer of 200 m: every point of the plain ellipse is 200 m inside the grown edge
    assert by_m.polygon.exterior.distance(plain.polygon.exterior) == pytest.approx(200, abs=0.5)
    assert by_m.polygon.contains(plain.polygon)
    assert by_pct.ellipse is not None
    assert by_pct.ellipse.semi_major_m == pytest.approx(1200)
    assert by_pct.polygon.area == pytest.approx(2.25 * plain.polygon.area, rel=1e-6)
    assert by_m.polygon.exterior.is_ccw and by_pct.polygon.exterior.is_ccw


def test_blue_outside_amber_warns() -> None:
    ok = build_zones(None, expected_range_m=800, half_max_range_m=3000, max_range_m=6000)
    assert ok.warnings == ()
    bad = build_zones(None, expected_range_m=3500, half_max_range_m=3000, max_range_m=6000)
    assert len(bad.warnings) == 1 and "blue" in bad.warnings[0] and "amber" in bad.warnings[0]
    assert bad.green is None
    assert bad.red.radius_m == 6000


def test_green_without_spread_warns() -> None:
    point = Ellipse(100.0, 200.0, 0.0, 0.0, 0.0)
    zones = build_zones(point, expected_range_m=1, half_max_range_m=2, max_range_m=4)
    assert any("no area" in w for w in zones.warnings)
    grown = build_zones(
        point, expected_range_m=1, half_max_range_m=2, max_range_m=4, green_margin_m=50.0
    )
    assert grown.warnings == ()
    assert grown.green is not None
    assert grown.green.polygon.area == pytest.approx(math.pi * 50**2, rel=1e-3)
