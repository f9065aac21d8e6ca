"""The unit system on the results page (issue 15, part 4): US or metric, chosen once (the
RSO_UNITS setting, then the browser's switch kept in a cookie); the API stays SI."""

from __future__ import annotations

import html
import re
from collections.abc import Callable
from typing import Any

from fastapi.testclient import TestClient

from app.config import Settings
from app.examples import example_plan
from app.main import create_app
from app.units import FT
from app.web import forms
from app.web.unitsys import MILE
from tests.conftest import with_csrf

FORM = dict(forms.form_from_plan(example_plan()).values)
FORM["sim_samples"] = "200"


def _numbers(block: str) -> list[str]:
    text = re.sub(r"<[^>]+>", " ", block)
    return re.findall(r"-?\d[\d,]*\.?\d*", text)


def _block(page: str, pattern: str) -> str:
    match = re.search(pattern, page, re.S)
    assert match, pattern
    return match.group(0)


def _length_blocks(page: str) -> dict[str, str]:
    """The parts of the results page whose numbers are lengths, distances or speeds."""
    return {
        "title": _block(page, r"<h1>.*?</h1>"),
        "key figures": _block(page, r'<div class="key-figures">.*?</div>\s*</div>\s*<h2>'),
        "sigma range": _block(page, r"<tr><th scope=\"row\">Range.*?</tr>"),
        "ellipses": _block(page, r'<table class="ellipses">.*?</table>'),
        "zones": _block(page, r'<table class="zones-table">.*?</table>'),
        "ballistic": _block(page, r'<table class="ballistic">.*?</table>'),
    }


def test_the_switch_changes_every_length_on_the_results_page(app_client: TestClient) -> None:
    us = app_client.post("/assess", data=FORM)
    assert us.status_code == 200
    answer = app_client.post("/assess.json", data=FORM).json()
    mean_m = answer["drift"]["mean_landing"]["range_m"]
    red_m = answer["zones"]["red"]["radius_m"]
    assert f"{mean_m / MILE:,.2f} mi" in us.text and f"radius {red_m / MILE:,.2f} mi" in us.text
    assert "Numbers in US" in us.text

    plan_json = html.unescape(re.search(r'name="plan_json" value="([^"]*)"', us.text).group(1))  # type: ignore[union-attr]
    metric = app_client.post("/assess", data={"plan_json": plan_json, "units": "metric"})
    assert metric.status_code == 200
    assert metric.cookies.get("rso_units") == "metric"
    assert f"{mean_m / 1000:,.2f} km" in metric.text
    assert f"radius {red_m / 1000:,.2f} km" in metric.text
    apogee = example_plan()["flight"]["apogee_m_agl"]
    assert f"{apogee:,.0f} m</h1>" in metric.text and f"{apogee / FT:,.0f} ft</h1>" in us.text

    before, after = _length_blocks(us.text), _length_blocks(metric.text)

    def values(block: str, unit: str) -> list[float]:
        """The numbers of a block followed by ``unit`` (a length or speed)."""
        text = re.sub(r"<[^>]+>", " ", block)
        return [float(n.replace(",", "")) for n in re.findall(rf"(-?[\d,]+\.?\d*) {unit}\b", text)]

    def same_lengths(us_values: list[float], metric_values: list[float], per: float) -> None:
        # Each US number is the metric one in the other unit (to the shown rounding).
        assert us_values and len(us_values) == len(metric_values)
        for a, b in zip(us_values, metric_values, strict=True):
            assert abs(a * per - b) <= 0.011 * max(1.0, abs(b)) + 0.6 * per, (a, b)

    for name in ("title", "ballistic"):
        same_lengths(values(before[name], "ft"), values(after[name], "m"), FT)
    for name in ("key figures", "zones"):
        same_lengths(values(before[name], "mi"), values(after[name], "km"), MILE / 1000)

    # The table cells carry the unit in their header: every number of the range row and
    # the ellipses' first four columns (centre E, centre N, length, width) change.
    def cells(block: str, first: int, count: int) -> list[list[float]]:
        rows = re.findall(r"<tr>.*?</tr>", block, re.S)
        out = []
        for row in rows:
            nums = re.findall(r'<td class="num">(-?[\d,]+\.?\d*)(?: [NSEW])?</td>', row)
            if len(nums) >= first + count:
                out.append([float(n.replace(",", "")) for n in nums[first : first + count]])
        return out

    for name, first, count in (("sigma range", 0, 6), ("ellipses", 0, 4)):
        us_rows, metric_rows = cells(before[name], first, count), cells(after[name], first, count)
        assert us_rows and len(us_rows) == len(metric_rows), name
        for a, b in zip(us_rows, metric_rows, strict=True):
            same_lengths(a, b, FT)
    assert "ft)</th>" in before["sigma range"] and "m)</th>" in after["sigma range"]
    # Units words: the metric page's numbers are in m / km / m/s, none in ft or mi.
    metric_text = re.sub(r"<[^>]+>", " ", " ".join(after.values()))
    assert not re.search(r"\d (ft|mi|ft/s|kt)\b", metric_text), metric_text
    assert re.search(r"\d (km|m)\b", metric_text)

    # The choice is kept: the next results (from the form) are metric too.
    again = app_client.post("/assess", data=FORM)
    assert "Numbers in metric" in again.text
    # The API stays SI whatever the browser chose.
    # (the plan as the form read it: the example's 8 kg is 17.637 lb on a US form)
    read = forms.plan_from_form(FORM)[0].model_dump(mode="json", exclude_none=True)
    api = app_client.post("/api/v1/assess", json=read)
    assert api.json()["drift"]["mean_landing"]["range_m"] == mean_m


def test_the_servers_setting_is_the_default(make_settings: Callable[..., Settings]) -> None:
    with TestClient(create_app(make_settings(units="metric"))) as client:
        page = with_csrf(client).post("/assess", data=FORM).text
        assert "Numbers in metric" in page and "Show in US" in page


def test_a_bad_choice_is_ignored_for_the_setting(app_client: TestClient) -> None:
    data: dict[str, Any] = {**FORM, "units": "imperial-ish"}
    page = app_client.post("/assess", data=data)
    assert page.status_code == 200 and "Numbers in US" in page.text
    assert "rso_units" not in page.cookies


def test_the_summary_gives_the_landing_areas_distance_to_the_nearest_dwelling_and_road(
    app_client: TestClient,
) -> None:
    import json
    from pathlib import Path

    import shapely

    from app.schemas.plan import Plan
    from app.web.results import build_results, landing_area

    plan = example_plan()
    plan["simulation"]["samples"] = 200
    plan["site"]["lat"], plan["site"]["lon"] = 51.455, -2.58
    fixture = Path(__file__).resolve().parents[1] / "fixtures" / "geo" / "site_features.geojson"
    plan["features"] = json.loads(fixture.read_text())
    results = build_results(Plan.model_validate(plan))
    distances = results.context()["edge_distances"]
    area = landing_area(results.answer)
    # An independent check: the distance from the area to each named feature, the least.
    by_name = {f["name"]: f for f in results.features}
    home = shapely.Point(by_name["Home Farm"]["xy"][0])
    name, metres = distances["dwelling"]
    assert metres <= area.distance(home) + 1e-6
    assert metres >= 0 and name in by_name
    road_name, road_m = distances["road"]
    assert by_name[road_name]["kind"] == "road"
    a38 = shapely.LineString(by_name["A38"]["xy"])
    assert road_m <= area.distance(a38) + 1e-6

    values = dict(forms.form_from_plan(plan).values)
    page = app_client.post("/assess", data=values).text
    assert "Nearest dwelling to the landing area&#39;s edge" in page
    assert "Nearest road to the landing area&#39;s edge" in page


def test_bearings_say_true_and_magnetic_from_the_wmm(app_client: TestClient) -> None:
    from datetime import UTC, datetime

    from app.services import magnetic

    # Southern England in late 2026: declination within a degree or two of zero (the agonic
    # line crossed Britain around 2020; BGS) and growing east (a few tenths a year).
    d26 = magnetic.declination(51.455, -2.58, datetime(2026, 6, 13, tzinfo=UTC))
    d29 = magnetic.declination(51.455, -2.58, datetime(2029, 6, 13, tzinfo=UTC))
    assert d26 is not None and d29 is not None
    assert -2.0 < d26.degrees_east < 2.0 and d29.degrees_east > d26.degrees_east
    # Western USA: strongly east (about 10-14 degrees in the 2020s); eastern USA: west.
    nevada = magnetic.declination(40.9, -119.2, datetime(2026, 6, 13, tzinfo=UTC))
    maine = magnetic.declination(44.8, -68.8, datetime(2026, 6, 13, tzinfo=UTC))
    assert nevada is not None and 10 < nevada.degrees_east < 15
    assert maine is not None and -17 < maine.degrees_east < -12
    assert magnetic.declination(51.4, -2.6, datetime(2031, 1, 1, tzinfo=UTC)) is None
    assert magnetic.magnetic_bearing(5.0, magnetic.Declination(10.0, "x", 2026.0)) == 355.0

    plan = example_plan()
    plan["site"]["lat"], plan["site"]["lon"] = 51.455, -2.58
    plan["flight"]["launch_time"] = "2026-06-13T11:00:00Z"
    values = dict(forms.form_from_plan(plan).values)
    values["sim_samples"] = "200"
    page = app_client.post("/assess", data=values).text
    bearing = app_client.post("/assess.json", data=values).json()["drift"]["mean_landing"][
        "bearing_deg"
    ]
    expected = magnetic.magnetic_bearing(bearing, d26)
    assert f"{bearing:03.0f}° true" in page and f"{expected:03.0f}° magnetic" in page
    assert "World Magnetic Model (WMM-2025)" in page and "on 2026-06-13" in page
