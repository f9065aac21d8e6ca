"""app/plots.py: the geometry it draws is the geometry of the answer."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app import plots


@given(
    st.floats(1.0, 50_000.0),
    st.floats(-5_000.0, 5_000.0),
    st.floats(-5_000.0, 5_000.0),
)
def test_circle_points_lie_on_the_circle(radius: float, east: float, north: float) -> None:
    x, y = plots.circle_xy(radius, (east, north))
    assert np.allclose(np.hypot(x - east, y - north), radius)
    assert (x[0], y[0]) == pytest.approx((x[-1], y[-1]), abs=1e-9 * radius)  # closed


@given(st.floats(10.0, 10_000.0), st.floats(0.1, 0.9), st.floats(0.0, 180.0))
def test_ellipse_major_axis_points_to_its_bearing(a: float, ratio: float, bearing: float) -> None:
    b = a * ratio
    x, y = plots.ellipse_xy(100.0, -50.0, a, b, bearing)
    r = np.hypot(x - 100.0, y + 50.0)
    assert r.max() == pytest.approx(a, rel=1e-3) and r.min() == pytest.approx(b, rel=1e-3)
    far = int(np.argmax(r))
    direction = math.degrees(math.atan2(x[far] - 100.0, y[far] + 50.0)) % 180.0
    assert min(abs(direction - bearing % 180.0), 180.0 - abs(direction - bearing % 180.0)) < 1.0


def _answer() -> dict:
    rng = np.random.default_rng(3)
    points = rng.normal([-1300.0, -750.0], [250.0, 200.0], size=(500, 2))
    ring = np.column_stack(plots.circle_xy(14_630.0)).tolist()
    return {
        "drift": {
            "landing_points": points.tolist(),
            "mean_landing": {"east_m": -1300.0, "north_m": -750.0},
            "sub_apogee": {"east_m": 120.0, "north_m": 40.0},
        },
        "zones": {
            "red": {
                "radius_m": 14_630.0,
                "geometry_local": {
                    "type": "Polygon",
                    "coordinates": [ring],
                },
            },
            "blue": {"radius_m": 2_540.0},
            "green": {
                "ellipse": {
                    "center_east_m": -1300.0,
                    "center_north_m": -750.0,
                    "semi_major_m": 800.0,
                    "semi_minor_m": 600.0,
                    "major_axis_bearing_deg": 150.0,
                    "probability": 0.997,
                }
            },
        },
        "decision": {"status": "go", "findings": []},
    }


def test_zones_figure_draws_the_answer_in_km_with_equal_axes() -> None:
    fig = plots.zones_figure(_answer())
    assert fig["layout"]["yaxis"]["scaleanchor"] == "x"
    assert fig["layout"]["yaxis"]["scaleratio"] == 1
    by_role = {}
    for trace in fig["data"]:
        by_role.setdefault(trace["meta"]["role"], []).append(trace)
    zones = {t["meta"]["zone"]: t for t in by_role["zone"]}
    assert set(zones) == {"red", "blue", "green"}
    red = zones["red"]
    assert np.allclose(np.hypot(red["x"], red["y"]), 14.63, atol=1e-3)
    assert len(by_role["landing"][0]["x"]) == 500
    assert by_role["apogee"][0]["x"] == [0.12]
    assert by_role["mean_landing"][0]["y"] == [-0.75]
    json.dumps(fig, allow_nan=False)  # plain JSON: no numpy, no NaN


def test_close_up_frames_the_landing_area() -> None:
    fig = plots.zones_figure(_answer())
    close = plots.landing_close_up(fig)
    x0, x1 = close["layout"]["xaxis"]["range"]
    y0, y1 = close["layout"]["yaxis"]["range"]
    landing = next(t for t in fig["data"] if t["meta"]["role"] == "landing")
    assert x0 < min(landing["x"]) and max(landing["x"]) < x1
    assert y0 < min(landing["y"]) and max(landing["y"]) < y1
    assert x0 <= 0.0 <= x1 and y0 <= 0.0 <= y1  # the site stays in view
    assert x1 - x0 < 14.63  # closer than the red zone
    assert fig["layout"].get("xaxis", {}).get("range") is None  # the original is untouched


def test_heading_line_breaks_where_it_wraps_through_north() -> None:
    wrapped = plots._break_wraps(np.array([350.0, 355.0, 2.0, 8.0]))
    assert np.isnan(wrapped[2]) and not np.isnan(wrapped[[0, 1, 3]]).any()


def test_range_figure_draws_the_dwelling_distance() -> None:
    ballistic = {
        "method": "paper",
        "range_vs_angle": [{"angle_deg": a, "range_m": 300.0 * a} for a in range(0, 61, 5)],
        "max_launch_angle_deg": 13.3,
    }
    fig = plots.range_figure(ballistic, launch_angle_deg=5.0, dwelling_m=4000.0)
    assert fig is not None
    names = [t["name"] for t in fig["data"]]
    dwelling = fig["data"][names.index("nearest dwelling (4.00 km)")]
    assert dwelling["y"] == [4.0, 4.0]
    flight = next(t for t in fig["data"] if t["name"].startswith("this flight"))
    assert flight["y"] == [1.5]
    assert fig["layout"]["shapes"][0]["x0"] == 13.3


def test_descent_figures_draw_the_profile_in_field_units() -> None:
    profile = [
        {"altitude_m_amsl": 3048.0, "time_s": 0.0, "speed_ms": 30.48},
        {"altitude_m_amsl": 304.8, "time_s": 90.0, "speed_ms": 6.096},
    ]
    figures = plots.descent_figures({"descent": {"profile": profile}})
    assert figures is not None
    time_fig, speed_fig = figures
    for fig in figures:
        (trace,) = fig["data"]
        assert trace["y"] == [10_000.0, 1_000.0]  # ft AMSL
        assert fig["layout"]["yaxis"]["title"]["text"] == "altitude (ft AMSL)"
    assert time_fig["data"][0]["x"] == [0.0, 90.0]
    assert speed_fig["data"][0]["x"] == [100.0, 20.0]  # ft/s
    assert "s at" in time_fig["data"][0]["hovertemplate"]
    assert "ft/s at" in speed_fig["data"][0]["hovertemplate"]
    assert plots.descent_figures({"descent": {"profile": []}}) is None
    assert plots.descent_figures({}) is None
