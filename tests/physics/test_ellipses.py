"""Covariance ellipses: known axes and bearings, and coverage on Gaussian samples."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.physics.ellipses import (
    Ellipse,
    Scatter,
    fraction_inside,
    probability_scale,
    sigma_coverage,
    standard_ellipses,
)
from app.physics.errors import ModelInputError


def test_probability_scale_and_sigma_coverage() -> None:
    assert probability_scale(0.5) == pytest.approx(math.sqrt(2 * math.log(2)))
    assert probability_scale(0.997) == pytest.approx(3.4086, abs=1e-4)
    assert sigma_coverage(3.0) == pytest.approx(0.98889, abs=1e-5)  # not 99.7%
    assert sigma_coverage(1.0) == pytest.approx(0.39347, abs=1e-5)
    with pytest.raises(ModelInputError):
        probability_scale(1.0)


def test_axes_and_bearing_from_a_known_covariance() -> None:
    scatter = Scatter(10.0, -5.0, np.array([[9.0, 0.0], [0.0, 4.0]]))
    e = scatter.sigma_ellipse(2)
    assert (e.semi_major_m, e.semi_minor_m) == (pytest.approx(6.0), pytest.approx(4.0))
    assert e.major_axis_bearing_deg == pytest.approx(90.0)  # spread most along east
    north = Scatter(0.0, 0.0, np.array([[1.0, 0.0], [0.0, 16.0]])).sigma_ellipse(1)
    assert north.major_axis_bearing_deg == pytest.approx(0.0) and north.semi_major_m == 4.0
    # Equal variances with positive east-north covariance: major axis north-east (045).
    ne = Scatter(0.0, 0.0, np.array([[5.0, 3.0], [3.0, 5.0]])).sigma_ellipse(1)
    assert ne.major_axis_bearing_deg == pytest.approx(45.0)
    assert ne.semi_major_m == pytest.approx(math.sqrt(8.0))
    nw = Scatter(0.0, 0.0, np.array([[5.0, -3.0], [-3.0, 5.0]])).sigma_ellipse(1)
    assert nw.major_axis_bearing_deg == pytest.approx(135.0)


def test_contains_and_polygon() -> None:
    e = Ellipse(100.0, 50.0, 30.0, 10.0, 45.0)
    d = 30.0 / math.sqrt(2)
    assert e.contains(100.0 + d * 0.99, 50.0 + d * 0.99)  # along the major axis
    assert not e.contains(100.0 + d * 1.01, 50.0 + d * 1.01)
    assert not e.contains(100.0 - 11 / math.sqrt(2), 50.0 + 11 / math.sqrt(2))  # across
    assert e.contains(100.0 - 11 / math.sqrt(2), 50.0 + 11 / math.sqrt(2), margin_m=2.0)
    ring = e.polygon(360)
    assert ring.shape == (360, 2)
    along = (ring[:, 0] - 100) * math.sin(math.radians(45)) + (ring[:, 1] - 50) * math.cos(
        math.radians(45)
    )
    across = (ring[:, 0] - 100) * math.cos(math.radians(45)) - (ring[:, 1] - 50) * math.sin(
        math.radians(45)
    )
    np.testing.assert_allclose((along / 30) ** 2 + (across / 10) ** 2, 1.0, atol=1e-12)
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(e.area_m2, rel=1e-3)  # positive: counter-clockwise


def test_a_single_point_gives_a_degenerate_ellipse() -> None:
    east, north = np.array([3.0]), np.array([4.0])
    for e, inside in standard_ellipses(east, north):
        assert e.semi_major_m == 0.0 and inside == 1.0
        assert not e.contains(3.1, 4.0)


@pytest.mark.parametrize("seed", [1, 2])
def test_coverage_matches_probability_on_gaussian_samples(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 200_000
    cov = np.array([[400.0, -150.0], [-150.0, 100.0]])
    points = rng.multivariate_normal([250.0, -80.0], cov, size=n)
    results = standard_ellipses(points[:, 0], points[:, 1])
    assert [(e.kind, e.level) for e, _ in results] == [
        ("sigma", 1.0), ("sigma", 2.0), ("sigma", 3.0),
        ("probability", 0.5), ("probability", 0.95), ("probability", 0.997),
    ]  # fmt: skip
    for e, inside in results:
        expected = sigma_coverage(e.level) if e.kind == "sigma" else e.level
        binomial_sd = math.sqrt(expected * (1 - expected) / n)
        assert inside == pytest.approx(expected, abs=4 * binomial_sd + 1e-4)


@settings(max_examples=20, deadline=None)
@given(
    sd_major=st.floats(1.0, 1000.0),
    ratio=st.floats(0.05, 1.0),
    bearing=st.floats(0.0, 179.0),
)
def test_recovered_axes_match_the_drawn_ones(sd_major: float, ratio: float, bearing: float) -> None:
    b = math.radians(bearing)
    major, minor = np.array([math.sin(b), math.cos(b)]), np.array([math.cos(b), -math.sin(b)])
    cov = sd_major**2 * np.outer(major, major) + (ratio * sd_major) ** 2 * np.outer(minor, minor)
    e = Scatter(0.0, 0.0, cov).probability_ellipse(0.95)
    k = probability_scale(0.95)
    assert e.semi_major_m == pytest.approx(k * sd_major, rel=1e-9)
    assert e.semi_minor_m == pytest.approx(k * ratio * sd_major, rel=1e-9)
    if ratio < 0.99:
        diff = (e.major_axis_bearing_deg - bearing + 90) % 180 - 90
        assert diff == pytest.approx(0.0, abs=1e-6)
    points = e.polygon(64) * 0.999
    assert fraction_inside(e, points[:, 0], points[:, 1]) == 1.0
