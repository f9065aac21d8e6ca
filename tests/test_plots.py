"""app/plots/: the geometry it draws is the geometry of the (typed) answer."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app import plots
from app.examples import example_plan
from app.schemas.assess import AssessAnswer
from app.schemas.ballistic import RangePoint
from app.schemas.drift import DriftAnswer
from app.schemas.plan import Plan
from app.services import assess as assess_service
from app.units import FT, KT, STATUTE_MILE
from app.web.unitsys import Units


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


@pytest.fixture(scope="module")
def answer() -> AssessAnswer:
    """A real assess answer (the built-in example plan through the assess service)."""
    return assess_service.run(Plan.model_validate(example_plan()))


def test_zones_figure_draws_the_answer_in_km_with_equal_axes(answer: AssessAnswer) -> None:
    fig = plots.zones_figure(answer)
    assert fig["layout"]["yaxis"]["scaleanchor"] == "x"
    assert fig["layout"]["yaxis"]["scaleratio"] == 1
    by_role: dict[str, list[dict[str, Any]]] = {}
    for trace in fig["data"]:
        by_role.setdefault(trace["meta"]["role"], []).append(trace)
    zones = {t["meta"]["zone"]: t for t in by_role["zone"]}
    assert set(zones) == {"red", "amber", "blue", "green"}
    red = np.array(zones["red"]["x"], dtype=float), np.array(zones["red"]["y"], dtype=float)
    assert answer.zones.red.radius_m is not None
    assert np.allclose(np.hypot(*red), answer.zones.red.radius_m / 1000, atol=2e-3)
    assert answer.drift is not None
    assert len(by_role["landing"][0]["x"]) == len(answer.drift.landing_points)
    assert by_role["apogee"][0]["x"] == [round(answer.drift.sub_apogee.east_m / 1000, 4)]
    assert by_role["mean_landing"][0]["y"] == [round(answer.drift.mean_landing.north_m / 1000, 4)]
    json.dumps(fig, allow_nan=False)  # plain JSON: no numpy, no NaN


def test_close_up_frames_the_landing_area(answer: AssessAnswer) -> None:
    fig = plots.zones_figure(answer)
    before = copy.deepcopy(fig["layout"])
    close = plots.landing_close_up(fig)
    x0, x1 = close["layout"]["xaxis"]["range"]
    y0, y1 = close["layout"]["yaxis"]["range"]
    landing = next(t for t in fig["data"] if t["meta"]["role"] == "landing")
    assert x0 < min(landing["x"]) and max(landing["x"]) < x1
    assert y0 < min(landing["y"]) and max(landing["y"]) < y1
    assert x0 <= 0.0 <= x1 and y0 <= 0.0 <= y1  # the site stays in view
    assert answer.zones.red.radius_m is not None
    assert x1 - x0 < 2 * answer.zones.red.radius_m / 1000  # closer than the red zone
    assert fig["layout"] == before  # the original is untouched


def test_heading_line_breaks_where_it_wraps_through_north() -> None:
    wrapped = plots.break_wraps(np.array([350.0, 355.0, 2.0, 8.0]))
    assert np.isnan(wrapped[2]) and not np.isnan(wrapped[[0, 1, 3]]).any()


def test_range_figure_draws_the_dwelling_distance(answer: AssessAnswer) -> None:
    ballistic = answer.ballistic.model_copy(
        update={
            "method": "paper",
            "range_vs_angle": [RangePoint(angle_deg=a, range_m=300.0 * a) for a in range(0, 61, 5)],
            "max_launch_angle_deg": 13.3,
        }
    )
    fig = plots.range_figure(ballistic, launch_angle_deg=5.0, dwelling_m=4000.0)
    assert fig is not None
    names = [t["name"] for t in fig["data"]]
    dwelling = fig["data"][names.index("nearest dwelling (4.00 km)")]
    assert dwelling["y"] == [4.0, 4.0]
    flight = next(t for t in fig["data"] if t["name"].startswith("this flight"))
    assert flight["y"] == [1.5]
    assert fig["layout"]["shapes"][0]["x0"] == 13.3


def _with_profile(answer: AssessAnswer, rows: list[dict[str, float]]) -> DriftAnswer:
    assert answer.drift is not None
    layer = answer.drift.descent.profile[0]
    profile = [layer.model_copy(update=row) for row in rows]
    descent = answer.drift.descent.model_copy(update={"profile": profile})
    return answer.drift.model_copy(update={"descent": descent})


def test_descent_figures_draw_the_profile_in_field_units(answer: AssessAnswer) -> None:
    profile = [
        {"altitude_m_amsl": 3048.0, "time_s": 0.0, "speed_ms": 30.48},
        {"altitude_m_amsl": 304.8, "time_s": 90.0, "speed_ms": 6.096},
    ]
    figures = plots.descent_figures(_with_profile(answer, profile), Units("us"))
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
    assert plots.descent_figures(_with_profile(answer, [])) is None
    assert plots.descent_figures(None) is None


def test_descent_figures_in_metric_units(answer: AssessAnswer) -> None:
    profile = [
        {"altitude_m_amsl": 3048.0, "time_s": 0.0, "speed_ms": 30.48},
        {"altitude_m_amsl": 304.8, "time_s": 90.0, "speed_ms": 6.096},
    ]
    figures = plots.descent_figures(_with_profile(answer, profile), Units("metric"))
    assert figures is not None
    _time_fig, speed_fig = figures
    assert speed_fig["data"][0]["y"] == [3048.0, 305.0]  # m AMSL, rounded to the metre
    assert speed_fig["data"][0]["x"] == [30.5, 6.1]  # m/s
    assert speed_fig["layout"]["yaxis"]["title"]["text"] == "altitude (m AMSL)"
    assert speed_fig["layout"]["xaxis"]["title"]["text"] == "descent speed (m/s)"


# --- features: hover, labels of the nearest six --------------------------------------


def _feature(kind: str, name: str, rows: list[list[float]]) -> plots.FeatureLocal:
    return plots.FeatureLocal(kind=kind, name=name, xy=np.array(rows, dtype=np.float64))


def _scattered_houses() -> list[plots.FeatureLocal]:
    """Nine houses 1 to 9 km from the site in a shuffled order and bearings, a road passing
    500 m north of the site (nearer than every house), a parcel around the site."""
    order = [7, 2, 9, 4, 1, 8, 3, 6, 5]
    houses = [
        _feature(
            "dwelling",
            f"House {k}",
            [
                [
                    1000.0 * k * math.sin(math.radians(40 * k)),
                    1000.0 * k * math.cos(math.radians(40 * k)),
                ]
            ],
        )
        for k in order
    ]
    road = _feature(
        "road",
        "B4060",
        [[-5000.0, 500.0], [5000.0, 500.0], [np.nan, np.nan], [9e3, 9e3], [9.5e3, 9e3]],
    )
    parcel = _feature(
        "parcel",
        "Launch field",
        [[-300.0, -200.0], [400.0, -200.0], [400.0, 300.0], [-300.0, 300.0], [-300.0, -200.0]],
    )
    return [*houses, road, parcel]


def test_every_feature_point_hovers_with_its_name_kind_and_distance(answer: AssessAnswer) -> None:
    features = _scattered_houses()
    fig = plots.zones_figure(answer, features_local=features, units=Units("metric"))
    traces = {t["meta"]["kind"]: t for t in fig["data"] if t["meta"]["role"] == "feature"}
    assert set(traces) == {"dwelling", "road", "parcel"}
    houses = traces["dwelling"]
    # one hover text per drawn row (points and the gaps between features)
    assert len(houses["text"]) == len(houses["x"])
    texts = [t for t, x in zip(houses["text"], houses["x"], strict=True) if x is not None]
    for k in range(1, 10):
        [text] = [t for t in texts if t.startswith(f"House {k}<br>")]
        assert text == f"House {k}<br>Dwelling, {k:,.2f} km from the launch site"
    road = traces["road"]["text"][0]
    assert road == "B4060<br>Road, 0.50 km from the launch site"  # on the segment, not a vertex
    assert traces["parcel"]["text"][0].endswith("Land parcel, 0.00 km from the launch site")
    assert "%{text}" in houses["hovertemplate"]
    us = plots.zones_figure(answer, features_local=features, units=Units("us"))
    [us_houses] = [t for t in us["data"] if t["meta"].get("kind") == "dwelling"]
    assert (
        f"House 1<br>Dwelling, {1000 / STATUTE_MILE:.2f} mi from the launch site"
        in us_houses["text"]
    )


def test_the_nearest_six_features_are_labelled_where_they_come_nearest(
    answer: AssessAnswer,
) -> None:
    fig = plots.zones_figure(answer, features_local=_scattered_houses(), units=Units("metric"))
    labels = [a for a in fig["layout"]["annotations"] if a["name"] == "feature-label"]
    # nearest first: the parcel around the site (0 m), the road (500 m), houses 1 to 4
    assert [a["text"] for a in labels] == [
        "Launch field",
        "B4060",
        "House 1",
        "House 2",
        "House 3",
        "House 4",
    ]
    road = labels[1]
    assert (road["x"], road["y"]) == (0.0, 0.5)  # km, the road's nearest point
    house_2 = labels[3]
    expected = 2.0 * math.sin(math.radians(80)), 2.0 * math.cos(math.radians(80))
    assert (house_2["x"], house_2["y"]) == pytest.approx(expected, abs=1e-4)
    # the parcel's label at its nearest edge, not over the launch site it holds
    assert (labels[0]["x"], labels[0]["y"]) == (0.0, -0.2)
    # written beside their points or joined to them by a leader line: x and y are the point
    assert all(a["xref"] == "x" and a["yref"] == "y" for a in labels)


def test_the_close_up_labels_the_features_nearest_its_mean_landing(answer: AssessAnswer) -> None:
    assert answer.drift is not None
    mean = answer.drift.mean_landing
    near = [
        _feature("dwelling", f"Near {k}", [[mean.east_m + 100.0 * k, mean.north_m]])
        for k in range(1, 8)
    ]
    features = [*_scattered_houses(), *near]
    zones = plots.zones_figure(answer, features_local=features)
    close = plots.landing_close_up(zones, answer, features_local=features)
    labels = [a["text"] for a in close["layout"]["annotations"] if a["name"] == "feature-label"]
    assert labels == [f"Near {k}" for k in range(1, 7)]


def test_the_nearest_point_of_a_line_lies_on_its_segment() -> None:
    from app.plots.marks import nearest_point

    d, e, n = nearest_point(np.array([[-3.0, 4.0], [3.0, 4.0]]), 0.0, 0.0)
    assert (d, e, n) == (4.0, 0.0, 4.0)
    d, _e, _n = nearest_point(np.array([[np.nan, np.nan]]), 0.0, 0.0)
    assert d == math.inf


# --- north arrow, wind arrows, fills, legends -----------------------------------------


def test_the_north_arrow_points_up_and_the_wind_arrows_downwind(answer: AssessAnswer) -> None:
    assert answer.drift is not None
    for system, height, wind, height_si, wind_si in (
        ("us", "ft", "kt", FT, KT),
        ("metric", "m", "m/s", 1.0, 1.0),
    ):
        fig = plots.zones_figure(answer, units=Units(system))  # type: ignore[arg-type]
        notes = fig["layout"]["annotations"]
        [north] = [a for a in notes if a["name"] == "north-arrow"]
        assert north["text"] == "N" and north["ax"] == 0 and north["ay"] > 0  # tail below head
        arrows = [a for a in notes if a["name"] == "wind-arrow"]
        labels = [a for a in notes if a["name"] == "wind-label"]
        levels = sorted(
            (lv for lv in answer.drift.inputs.wind_levels if not lv.variable),
            key=lambda lv: -lv.altitude_m_amsl,
        )
        assert len(arrows) == len(labels) == min(5, len(levels))
        top = levels[0]
        assert labels[0]["text"] == (
            f"{top.altitude_m_amsl / height_si:,.0f} {height} · {top.speed_ms / wind_si:.0f} {wind}"
        )
        for arrow, label in zip(arrows, labels, strict=True):
            level = next(
                lv
                for lv in levels
                if label["text"].startswith(f"{lv.altitude_m_amsl / height_si:,.0f} ")
            )
            # tail -> head on the screen (pixel y grows down): where the wind blows to
            head_to_tail = np.array([-arrow["ax"], arrow["ay"]])
            bearing = math.degrees(math.atan2(head_to_tail[0], head_to_tail[1])) % 360.0
            assert bearing == pytest.approx((level.direction_deg + 180.0) % 360.0, abs=0.5)
        assert any(a["name"] == "wind-title" and height in a["text"] for a in notes)


def test_zone_fills_are_opaque_tints_drawn_largest_first(answer: AssessAnswer) -> None:
    fig = plots.zones_figure(answer)
    zones = [t for t in fig["data"] if t["meta"]["role"] == "zone"]
    areas = {
        "red": answer.zones.red.area_m2,
        "amber": answer.zones.amber.area_m2,
        "blue": answer.zones.blue.area_m2,
        "green": answer.zones.green.area_m2 if answer.zones.green else 0.0,
    }
    drawn = [t["meta"]["zone"] for t in zones]
    assert drawn == sorted(drawn, key=lambda z: -areas[z])
    fills = [t["fillcolor"] for t in zones]
    assert all(f.startswith("#") and len(f) == 7 for f in fills)  # no alpha to mix
    assert len(set(fills)) == len(fills)
    # the map keeps its tiles visible: only the green zone is filled there
    from app.physics.projection import SiteProjection

    proj = SiteProjection(51.45, -2.58)
    fig_map = plots.map_figure(answer, 51.45, -2.58, proj.to_lonlat)
    filled = [t["meta"]["zone"] for t in fig_map["data"] if t.get("fill") == "toself"]
    assert filled == ["green"]


def test_axis_titles_and_values_in_the_chosen_system(answer: AssessAnswer) -> None:
    assert answer.zones.red.radius_m is not None
    for system, far, far_si in (("us", "mi", STATUTE_MILE), ("metric", "km", 1000.0)):
        fig = plots.zones_figure(answer, units=Units(system))  # type: ignore[arg-type]
        assert fig["layout"]["xaxis"]["title"]["text"] == f"east ({far})"
        assert fig["layout"]["yaxis"]["title"]["text"] == f"north ({far})"
        [red] = [t for t in fig["data"] if t["meta"].get("zone") == "red"]
        r = np.hypot(np.array(red["x"], dtype=float), np.array(red["y"], dtype=float))
        assert np.allclose(r, answer.zones.red.radius_m / far_si, atol=2e-3)
        assert red["name"] == f"Red zone (r {answer.zones.red.radius_m / far_si:.2f} {far})"
        assert (
            f" {far} E"
            in next(t for t in fig["data"] if t["meta"]["role"] == "landing")["hovertemplate"]
        )
        curve = plots.range_figure(
            answer.ballistic, launch_angle_deg=5.0, dwelling_m=1609.344, units=Units(system)
        )  # type: ignore[arg-type]
        assert curve is not None
        assert curve["layout"]["yaxis"]["title"]["text"] == f"range ({far})"
        dwelling = next(t for t in curve["data"] if t["name"].startswith("nearest dwelling"))
        assert dwelling["y"][0] == pytest.approx(1609.344 / far_si, abs=1e-4)


def test_wind_figures_in_the_chosen_system_with_an_arrow_per_level() -> None:
    alt = np.array([300.0, 3000.0])
    speed = np.array([5.0, 10.0])
    heading = np.array([270.0, 90.0])
    for system, height_si, wind_si, words in (
        ("us", FT, KT, ("ft", "kt")),
        ("metric", 1.0, 1.0, ("m", "m/s")),
    ):
        sp, hd = plots.wind_figures(
            alt,
            speed,
            heading,
            alt,
            speed,
            heading,
            site_elevation_m=200.0,
            apogee_m_amsl=3000.0,
            units=Units(system),
        )  # type: ignore[arg-type]
        assert sp["data"][0]["x"] == [round(5.0 / wind_si, 2), round(10.0 / wind_si, 2)]
        assert sp["data"][0]["y"] == [round(300.0 / height_si), round(3000.0 / height_si)]
        assert sp["layout"]["xaxis"]["title"]["text"] == f"speed ({words[1]})"
        assert hd["layout"]["yaxis"]["title"]["text"] == f"altitude ({words[0]} AMSL)"
        arrows = sp["layout"]["annotations"]
        assert [a["y"] for a in arrows] == sp["data"][1]["y"]
        # from 270 (west): blows east, the head to the right of the tail; from 90: to the west
        assert arrows[0]["ax"] < 0 and abs(arrows[0]["ay"]) < 1e-6
        assert arrows[1]["ax"] > 0


def test_the_close_up_has_its_own_legend(answer: AssessAnswer) -> None:
    zones = plots.zones_figure(answer, features_local=_scattered_houses())
    close = plots.landing_close_up(zones, answer, features_local=_scattered_houses())
    assert close["layout"].get("showlegend", True) is True
    shown = {
        t["meta"].get("zone") or t["meta"]["role"]
        for t in close["data"]
        if t.get("showlegend", True)
    }
    assert shown == {"green", "landing", "mean_landing", "apogee", "site", "feature"}
    # the zones figure's own traces are not changed by the close-up
    assert all("showlegend" not in t for t in zones["data"])
    assert close["layout"]["legend"]["yref"] == "container"
    assert close["layout"]["yaxis"]["scaleanchor"] == "x"


def test_the_season_landing_plot_draws_the_features_in_its_units() -> None:
    from app.quantities import MILE
    from app.web.season_page import landings_figure
    from app.web.unitsys import Units

    house = _feature("dwelling", "Farm", [[1500.0, -800.0]])
    fig = landings_figure({"months": []}, [house])
    [trace] = [t for t in fig["data"] if t.get("meta", {}).get("role") == "feature"]
    assert (trace["x"][0], trace["y"][0]) == (1.5, -0.8)  # km, as its axes (metric default)
    assert fig["layout"]["xaxis"]["title"]["text"] == "east (km)"
    far = f"{math.hypot(1.5, 0.8):,.2f} km"
    assert trace["text"][0] == f"Farm<br>Dwelling, {far} from the launch site"
    [label] = [a for a in fig["layout"]["annotations"] if a["name"] == "feature-label"]
    assert (label["x"], label["y"], label["text"]) == (1.5, -0.8, "Farm")
    us = landings_figure({"months": []}, [house], Units("us"))
    [trace] = [t for t in us["data"] if t.get("meta", {}).get("role") == "feature"]
    assert trace["x"][0] == pytest.approx(1500.0 / MILE, abs=1e-4)
    assert us["layout"]["yaxis"]["title"]["text"] == "north (mi)"


def test_the_map_names_the_nearest_six_features_and_points_north(answer: AssessAnswer) -> None:
    from app.physics.projection import SiteProjection

    proj = SiteProjection(51.45, -2.58)
    fig = plots.map_figure(answer, 51.45, -2.58, proj.to_lonlat, features_local=_scattered_houses())
    [names] = [t for t in fig["data"] if t["meta"]["role"] == "feature_labels"]
    assert names["text"] == ["Launch field", "B4060", "House 1", "House 2", "House 3", "House 4"]
    lon, lat = proj.to_lonlat(np.array([0.0]), np.array([500.0]))  # the road's nearest point
    assert (names["lon"][1], names["lat"][1]) == pytest.approx((lon[0], lat[0]), abs=1e-6)
    [north] = fig["layout"]["annotations"]
    assert north["name"] == "north-arrow" and "bearing" not in fig["layout"]["map"]
