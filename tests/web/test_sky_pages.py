"""The waiver and the sky on the pages (issue 19): the form's paste boxes, the results
page's sky panel, the waiver circle on the zones plot, the plan page, the data pack and
the METAR reader on /wind; all through the real app."""

from __future__ import annotations

import html
import json
import re
from typing import Any

from fastapi.testclient import TestClient

from app.examples import example_plan
from app.web import forms

METAR = "KXYZ 131053Z 27012G22KT 10SM SCT008 18/10 A3001"


def _form(**extra: str) -> dict[str, str]:
    values = dict(forms.form_from_plan(example_plan()).values)
    values.update(site_lat="51.45", site_lon="-2.58", flight_launch_time="2026-06-13T11:00")
    values.update(extra)
    return values


def _figures(page: str) -> dict[str, Any]:
    match = re.search(
        r'<script type="application/json" id="figures-data">(.*?)</script>', page, re.S
    )
    assert match
    data: dict[str, Any] = json.loads(match.group(1))
    return data


def test_a_metar_pasted_on_the_form_is_in_the_decision_and_the_sky_panel(
    client: TestClient,
) -> None:
    values = _form(weather_metar=METAR, waiver_reference="WSA 26-01", waiver_radius="20")
    answer = client.post("/assess.json", data=values).json()
    rules = {f["rule"] for f in answer["decision"]["findings"] if f["severity"] == "no_go"}
    assert {"cloud", "surface_wind"} <= rules
    # the page's unit switch to metric: the zones plot in km
    page = html.unescape(client.post("/assess", data={**values, "units": "metric"}).text)
    assert 'id="sky-panel"' in page
    assert "METAR KXYZ 2026-06-13 10:53Z" in page
    assert "Waiver / NOTAM</th><td>WSA 26-01" in page
    zones = _figures(page)["zones"]
    (circle,) = [t for t in zones["data"] if t["meta"]["role"] == "waiver"]
    assert circle["name"] == "Waiver circle WSA 26-01, 20.00 NM"
    radius_km = max(abs(x) for x in circle["x"] if x is not None)
    assert abs(radius_km - 20 * 1.852) < 0.01


def test_typed_sky_fields_convert_their_units(client: TestClient) -> None:
    values = _form(
        weather_cloud_base="30000",
        weather_visibility="4",
        weather_gust="10",
        waiver_ceiling="40000",
    )
    answer = client.post("/assess.json", data=values).json()
    weather = answer["sky"]["weather"]
    assert abs(weather["cloud_base_m"] - 30_000 * 0.3048) < 1e-6
    assert abs(weather["visibility_m"] - 4 * 1609.344) < 1e-6
    assert abs(weather["gust_ms"] - 10 * 1852 / 3600) < 1e-6
    assert answer["sky"]["waiver"]["ceiling_m"] == 40_000 * 0.3048
    no_go = {f["rule"] for f in answer["decision"]["findings"] if f["severity"] == "no_go"}
    assert "visibility" in no_go and "cloud" not in no_go


def test_a_bad_metar_on_the_form_is_marked_on_its_box(client: TestClient) -> None:
    page = client.post("/assess", data=_form(weather_metar="KXYZ 131053Z 27012KT 10SM QQQ"))
    assert page.status_code == 422
    assert 'id="e-weather_metar"' in page.text
    assert "&#39;QQQ&#39;" in page.text or "'QQQ'" in page.text


def test_no_waiver_no_weather_the_form_sends_none(client: TestClient) -> None:
    answer = client.post("/assess.json", data=_form()).json()
    assert answer["sky"]["waiver"] is None and answer["sky"]["weather"] is None


def test_the_plan_page_and_the_data_pack_show_the_waiver_and_sky(client: TestClient) -> None:
    plan = example_plan()
    plan["site"].update(lat=51.45, lon=-2.58)
    plan["site"]["waiver"] = {"ceiling_m": 9_144.0, "radius_m": 9_260.0, "reference": "SITE-7"}
    plan["weather"] = {"metar": "KXYZ 131053Z 27005KT 10SM SKC 18/10 A3001"}
    plan_id = client.post("/api/v1/plans", json=plan).json()["id"]
    page = html.unescape(client.get(f"/plans/{plan_id}").text)
    assert 'id="waiver"' in page and "Waiver (the site's)" in page and "SITE-7" in page
    # In the page's units (US by default): 9,260 m is 5.75 statute miles, 5.00 NM.
    assert "radius 5.75 mi (5.00 NM) around the launch site" in page
    wind = plan["wind"]
    r = client.post(
        f"/api/v1/plans/{plan_id}/assessments",
        json={"wind": wind, "launch_time": "2026-06-13T11:00:00Z"},
    )
    assert r.status_code == 201, r.text
    pack = html.unescape(client.get(f"/assessments/{r.json()['id']}/datapack").text)
    assert 'id="sky-panel"' in pack
    assert "METAR KXYZ 2026-06-13 10:53Z" in pack and "SITE-7" in pack


def _csrf(client: TestClient, path: str) -> str:
    match = re.search(r'name="csrf_token" value="([^"]+)"', client.get(path).text)
    assert match
    return match.group(1)


def test_wind_page_reads_a_metar(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    page = client.post(
        "/wind/metar",
        data={
            "csrf_token": token,
            "metar_text": "KXYZ 151753Z 24015G28KT M1/4SM FG VV002 05/05 A2990",
            "metar_time": "2026-12-15T18:00",
        },
    )
    assert page.status_code == 200, page.text
    text = html.unescape(page.text)
    assert "METAR KXYZ 2026-12-15 17:53Z" in text
    # In the page's units: US by default, metric after the switch.
    assert ">200 ft<" in text  # VV002
    assert ">0.25 mi<" in text  # M1/4SM
    assert ">32.2 mph<" in text  # G28KT
    client.cookies.set("rso_units", "metric")
    page = client.post(
        "/wind/metar",
        data={
            "csrf_token": token,
            "metar_text": "KXYZ 151753Z 24015G28KT M1/4SM FG VV002 05/05 A2990",
            "metar_time": "2026-12-15T18:00",
        },
    )
    text = html.unescape(page.text)
    assert ">61 m<" in text and ">0.40 km<" in text and ">14.4 m/s<" in text


def test_wind_page_marks_the_unread_group(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    page = client.post(
        "/wind/metar", data={"csrf_token": token, "metar_text": "KXYZ 151753Z 27010KT 1O SM"}
    )
    assert page.status_code == 422
    assert 'id="e-metar_text"' in page.text
