"""The results page of a whole-flight plan (issue 11 point 6): the flight table, the
recovery outcomes, the ascent track, apogee cloud and failure footprints on the zones plot."""

from __future__ import annotations

import json
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.units import FT, INCH
from app.web import forms
from tests.web.test_pages import example_form, figures_of, plan_json_of
from tests.whole_flight_plans import k450_plan


def _plan() -> dict[str, Any]:
    data = k450_plan()
    data["site"].update(lat=52.0, lon=-1.0)
    data["flight"]["apogee_m_agl"] = 1_900.0  # the form always carries an apogee
    data["simulation"]["samples"] = 150
    return data


@pytest.fixture
def page(client: TestClient) -> str:
    response = client.post("/assess", data={"plan_json": json.dumps(_plan())})
    assert response.status_code == 200, response.text[:2000]
    return response.text


def test_the_flight_table(page: str, client: TestClient) -> None:
    answer = client.post("/assess.json", data={"plan_json": json.dumps(_plan())}).json()
    flight = answer["drift"]["flight"]
    assert "The flight (ascent to apogee)" in page
    assert f"{flight['nominal_apogee_m_agl'] / FT:,.0f} ft" in page  # the page's US units
    assert "Static margin liftoff / burnout" in page
    assert f"{flight['static_margin_burnout_cal']:,.2f}" in page
    assert "Recovery outcomes" in page
    for mode in ("nominal", "main fails", "drogue fails", "no recovery"):
        assert f'<th scope="row">{mode}</th>' in page


def test_the_zones_plot_draws_the_whole_flight(page: str) -> None:
    traces = figures_of(page)["zones"]["data"]
    roles = [t["meta"]["role"] for t in traces]
    assert roles.count("footprint") == 3 and "ascent" in roles and "apogee_cloud" in roles
    names = [t["name"] for t in traces if t["meta"]["role"] == "footprint"]
    assert names == [
        "Main fails footprint (p 2 %)",
        "Drogue fails footprint (p 2 %)",
        "No recovery footprint (p 1 %)",
    ]
    apogees = next(t for t in traces if t["meta"]["role"] == "apogee_cloud")
    assert len(apogees["x"]) == 150
    # The ascent track leans upwind (the wind is from the west): it ends west of the pad.
    track = next(t for t in traces if t["meta"]["role"] == "ascent")
    assert track["x"][0] == pytest.approx(0.0, abs=0.01) and track["x"][-1] < -0.05


def test_edit_keeps_the_whole_flight_fields(page: str, client: TestClient) -> None:
    plan_json = plan_json_of(page)
    assert json.loads(plan_json)["rocket"]["geometry"]["fin_count"] == 3
    edit = client.post("/edit", data={"plan_json": plan_json})
    assert edit.status_code == 200
    # the shape is in the form's own fields now (tests/web/test_flight_form.py), not unseen
    values = dict(forms.form_from_plan(json.loads(plan_json)).values)
    assert "rocket.geometry" not in json.loads(values["plan_extras"])
    assert values["geometry_nose_shape"] == "ogive" and values["geometry_fin_count"] == "3"
    assert values["rocket_cg_from_nose"] == f"{1.05 / INCH:.3f}"
    assert 'name="geometry_fin_count"' in edit.text and '<details id="shape" open>' in edit.text


def test_a_plan_without_a_motor_draws_no_whole_flight(client: TestClient) -> None:
    page = client.post("/assess", data=example_form()).text
    roles = {t["meta"]["role"] for t in figures_of(page)["zones"]["data"]}
    assert not roles & {"footprint", "ascent", "apogee_cloud"}
    assert "The flight (ascent to apogee)" not in page


def test_the_map_view_draws_the_footprints() -> None:
    from app.schemas.plan import Plan
    from app.web.results import build_results

    results = build_results(Plan.model_validate(_plan()), with_map=True)
    assert results.map_figure is not None
    traces = [t for t in results.map_figure["data"] if t["meta"]["role"] == "footprint"]
    assert [t["meta"]["mode"] for t in traces] == ["main_fails", "drogue_fails", "no_recovery"]
    # lon/lat near the site (52 N, 1 W)
    assert all(abs(lat - 52.0) < 0.1 for t in traces for lat in t["lat"])
