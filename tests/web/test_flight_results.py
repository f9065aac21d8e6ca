"""The whole flight on the results page and the HTML data pack (issue 11 points 5 and 6):
the flight table and the recovery outcomes in the page's unit system, and the limits over
every rail azimuth (largest launch angle and surface wind inside the nearest dwelling, the
worst azimuth), each number checked against the API's answer for the same plan."""

from __future__ import annotations

import html
import json
import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.quantities import FT_LBF
from app.units import FT, MPH
from tests.whole_flight_plans import k450_plan

DWELLING_M = 1_500.0


def _plan(dwelling: bool = True) -> dict[str, Any]:
    data = k450_plan()
    data["flight"]["apogee_m_agl"] = 1_900.0
    data["simulation"]["samples"] = 100
    if dwelling:
        data["site"]["distance_to_nearest_dwelling_m"] = DWELLING_M
    return data


@pytest.fixture(scope="module")
def answer_and_pages(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """One plan, its API answer, its results page in US and in metric units."""
    from app.config import get_settings
    from app.main import create_app
    from tests.conftest import with_csrf

    db = tmp_path_factory.mktemp("flight-results") / "rso.sqlite3"
    # what tests/conftest.py's autouse fixtures set, for this module-wide app
    with pytest.MonkeyPatch.context() as env:
        env.setenv("RSO_ALLOWED_HOSTS", "testserver")
        env.setenv("RSO_FORECAST_URL", "http://127.0.0.1:9/v1/forecast")
        env.setenv("RSO_ENSEMBLE_URL", "http://127.0.0.1:9/v1/ensemble")
        return _pages(create_app(get_settings(db_path=db, workers=1, queue_size=4)), with_csrf)


def _pages(app: Any, with_csrf: Any) -> dict[str, Any]:
    with TestClient(app) as c:
        with_csrf(c)
        body = {"plan_json": json.dumps(_plan())}
        answer = c.post("/assess.json", data=body).json()
        us = c.post("/assess", data={**body, "units": "us"})
        metric = c.post("/assess", data={**body, "units": "metric"})
        assert us.status_code == metric.status_code == 200
        return {
            "answer": answer,
            "us": html.unescape(us.text),
            "metric": html.unescape(metric.text),
        }


def _section(page: str, element_id: str) -> str:
    start = page.index(f'id="{element_id}"')
    return page[start : page.index("</table>", start)]


def _rows(table: str) -> list[str]:
    return [re.sub(r"<[^>]+>", " ", row) for row in re.findall(r"<tr.*?</tr>", table, re.S)[1:]]


def test_the_flight_table_speaks_the_pages_units(answer_and_pages: dict[str, Any]) -> None:
    flight = answer_and_pages["answer"]["drift"]["flight"]
    us = _section(answer_and_pages["us"], "flight-table")
    assert f"{flight['nominal_apogee_m_agl'] / FT:,.0f} ft" in us
    mean, sd = flight["apogee_m_agl"]["mean"], flight["apogee_m_agl"]["sd"]
    assert f"{mean / FT:,.0f} ft ± {sd / FT:,.0f} ft (1σ)" in us
    assert f"{flight['rail_exit_speed_ms'] / FT:,.1f} ft/s" in us
    east = flight["nominal_apogee_point"]["east_m"]
    # Upwind of a west wind: its size and way ("946 ft W"), never a signed "-946 ft".
    assert f"{-east / FT:,.0f} ft W" in us and east < 0 and f"{east / FT:,.0f} ft" not in us
    assert f"{flight['time_to_apogee_s']:,.1f} s" in us
    assert f"Mach {flight['max_mach']:,.2f}" in us
    assert f"{flight['weathercock_deg']:,.1f}°" in us
    liftoff, burnout = flight["static_margin_liftoff_cal"], flight["static_margin_burnout_cal"]
    margins = f"{liftoff:,.2f} / {burnout:,.2f} cal"
    assert margins in us
    assert "impulse 3 %" in us and "main deploy 33 ft" in us  # the defaults flown
    metric = _section(answer_and_pages["metric"], "flight-table")
    assert f"{flight['nominal_apogee_m_agl']:,.0f} m" in metric
    assert f"{flight['rail_exit_speed_ms']:,.1f} m/s" in metric
    assert margins in metric and " ft" not in metric


def test_the_recovery_outcomes_with_their_probabilities(answer_and_pages: dict[str, Any]) -> None:
    modes = answer_and_pages["answer"]["drift"]["failure_modes"]
    rows = _rows(_section(answer_and_pages["us"], "failure-modes-table"))
    assert [r.split()[0] for r in rows] == ["nominal", "main", "drogue", "no"]
    assert sum(m["probability"] for m in modes) == pytest.approx(1.0)
    for row, mode in zip(rows, modes, strict=True):
        assert f"{mode['probability'] * 100:,.1f} %" in row
        assert f"{mode['impact_speed_ms'] / FT:,.1f} ft/s" in row
        assert f"{mode['impact_energy_j'] / FT_LBF:,.0f} ft·lbf" in row
    assert "95.0 %" in rows[0] and "1.0 %" in rows[3]  # 1 - 2 - 2 - 1 %, the defaults


def test_the_limits_over_every_azimuth(answer_and_pages: dict[str, Any]) -> None:
    limits = answer_and_pages["answer"]["ballistic"]["azimuth_limits"]
    page = answer_and_pages["us"]
    assert "Limits over every rail azimuth (nearest dwelling at 0.93 mi)" in page
    rows = _rows(_section(page, "azimuth-limits-table"))
    assert len(rows) == len(limits["azimuths"]) >= 24
    for row, a in zip(rows, limits["azimuths"], strict=True):
        cells = row.split()
        assert cells[0] == f"{a['azimuth_deg']:03.0f}°"
        assert cells[1] == f"{a['max_launch_angle_deg']:,.1f}°"
        assert f"{a['max_surface_wind_ms'] / MPH:,.1f} mph" in row
    # The worst: upwind of the west wind (docs/ballistic-limits.md), said above the table.
    assert limits["worst_azimuth_deg"] == 270.0
    worst = re.search(r'id="azimuth-worst">(.*?)</p>', page, re.S)
    assert worst is not None
    words = re.sub(r"<[^>]+>", "", worst.group(1))
    assert (
        f"leaning toward 270° true, a launch angle of at most {limits['max_launch_angle_deg']:.1f}°"
        in words
    )
    assert f"the surface wind at most {limits['max_surface_wind_ms'] / MPH:.1f} mph" in words
    smallest = min(a["max_launch_angle_deg"] for a in limits["azimuths"])
    assert limits["max_launch_angle_deg"] == smallest
    marked = [r for r in rows if r.strip().endswith("worst")]
    assert len(marked) == 1 and marked[0].split()[0] == "270°"
    metric = answer_and_pages["metric"]
    assert "nearest dwelling at 1.50 km" in metric
    assert f"{limits['max_surface_wind_ms']:.1f} m/s</strong>" in metric


def test_no_dwelling_no_azimuth_limits(client: TestClient) -> None:
    page = client.post("/assess", data={"plan_json": json.dumps(_plan(dwelling=False))}).text
    assert 'id="flight-table"' in page and 'id="azimuth-limits"' not in page


def test_the_data_pack_shows_the_whole_flight(client: TestClient) -> None:
    plan = _plan()
    wind = plan.pop("wind")
    plan_id = client.post("/api/v1/plans", json=plan).json()["id"]
    r = client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": wind})
    assert r.status_code == 201, r.text
    stored = r.json()["answer"]
    client.cookies.set("rso_units", "metric")
    pack = html.unescape(client.get(f"/assessments/{r.json()['id']}/datapack").text)
    flight = stored["drift"]["flight"]
    table = _section(pack, "flight-table")
    assert f"{flight['nominal_apogee_m_agl']:,.0f} m" in table  # metric, as the page asked
    assert f"{flight['static_margin_burnout_cal']:,.2f} cal" in table
    rows = _rows(_section(pack, "failure-modes-table"))
    assert len(rows) == 4 and "no recovery" in rows[3]
    modes = stored["drift"]["failure_modes"]
    assert f"{modes[0]['impact_energy_j']:,.0f} J" in rows[0]
    limits = stored["ballistic"]["azimuth_limits"]
    assert "nearest dwelling at 1.50 km" in pack
    assert len(_rows(_section(pack, "azimuth-limits-table"))) == len(limits["azimuths"])
    assert f"{limits['max_surface_wind_ms']:.1f} m/s</strong>" in pack
    # The same pack in US units: the flight tables too (they were metric only before).
    client.cookies.set("rso_units", "us")
    us = html.unescape(client.get(f"/assessments/{r.json()['id']}/datapack").text)
    assert f"{flight['nominal_apogee_m_agl'] / FT:,.0f} ft" in _section(us, "flight-table")
    us_rows = _rows(_section(us, "failure-modes-table"))
    assert f"{modes[0]['impact_energy_j'] / FT_LBF:,.0f} ft·lbf" in us_rows[0]
    assert "nearest dwelling at 0.93 mi" in us
    assert f"{limits['max_surface_wind_ms'] / MPH:.1f} mph</strong>" in us


def test_the_inputs_say_what_the_flight_was_flown_with(answer_and_pages: dict[str, Any]) -> None:
    inputs = _rows(answer_and_pages["us"].split('<table class="inputs">')[1].split("</table>")[0])
    rows = {" ".join(r.split()[:2]): " ".join(r.split()) for r in inputs}
    assert rows["Ascent model"] == "Ascent model rigid body (attitude, weathercocking)"
    shape = rows["Rocket shape"]
    assert "70.9 in overall; ogive nose 15.7 in; 3 fins, root 7.9 in" in shape
    assert rows["CG and"].startswith("CG and inertia CG 41.3 in from the nose")
    assert "pitch inertia not given (a uniform rod)" in rows["CG and"]
    assert "the documented defaults" in rows["Dispersions (1σ)"]
    assert rows["Recovery failures"].endswith("no recovery 1 % (the defaults)")
    # the metric page: the same lengths in centimetres (1.8 m, 0.4 m, 0.2 m, CG 1.05 m)
    metric = answer_and_pages["metric"].split('<table class="inputs">')[1].split("</table>")[0]
    words = {" ".join(r.split()[:2]): " ".join(r.split()) for r in _rows(metric)}
    assert "180.0 cm overall; ogive nose 40.0 cm; 3 fins, root 20.0 cm" in words["Rocket shape"]
    assert words["CG and"].startswith("CG and inertia CG 105.0 cm from the nose")
    assert " in " not in words["Rocket shape"] + words["CG and"]


def test_a_plan_without_the_whole_flight_has_no_such_inputs(client: TestClient) -> None:
    from tests.web.test_pages import example_form

    page = client.post("/assess", data=example_form()).text
    inputs = page.split('<table class="inputs">')[1].split("</table>")[0]
    assert "Body" in inputs and "Rocket shape" not in inputs and "Ascent model" not in inputs
