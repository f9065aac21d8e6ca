"""The plan form in the chosen unit system (issue 15 point 4; docs/launch-day.md "The form's
units"), through real HTTP on the app: every quantity's label in the system's unit, the
numbers read in the unit typed, the same answer from a US and a metric form, errors in the
form's words and units, the example in round metric numbers, the switch that converts what
was typed, the old field names still read, the motor-position warning, the extras banner
in words."""

from __future__ import annotations

import html
import json
import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.examples import example_plan
from app.units import FT, INCH, KT, LB
from app.web import forms
from app.web.form_fields import FIELDS
from tests.launchday.test_units_everywhere import INTERNAL_KEY, US_NUMBERS, _shown
from tests.web.test_pages import error_text
from tests.web.test_pages_ork import _form_values

METRIC_WORDS = re.compile(r"\((?:ft|in|sq in|sq ft|kt|mph|lb|NM|statute miles|ft/s)\b")
US_WORDS = re.compile(r"\((?:m|cm|cm²|m²|m/s|kg|km)\b")


def _form(client: TestClient, system: str) -> str:
    client.cookies.set("rso_units", system)
    page = client.get("/")
    assert page.status_code == 200
    return page.text


def _label(page: str, name: str) -> str:
    match = re.search(rf'<label for="f-{re.escape(name)}">(.*?)</label>', page, re.S)
    assert match, f"no label for {name}"
    return html.unescape(re.sub(r"<[^>]+>", "", match.group(1)))


@pytest.mark.parametrize("system", ["us", "metric"])
def test_every_quantity_is_labelled_in_the_system_unit(client: TestClient, system: str) -> None:
    page = _form(client, system)
    values = _form_values(page)
    assert values["form_units"] == system
    checked = 0
    for spec in FIELDS:
        if not spec.converts:
            continue
        label = _label(page, spec.name)
        assert f"({spec.unit_in(system)})" in label, (spec.name, label)
        checked += 1
    assert checked >= 24
    chutes = {"diameter": ("in", "cm"), "rate": ("ft/s", "m/s"), "cd_area": ("sq ft", "m²")}
    for chute in ("drogue", "main"):
        for suffix, units in chutes.items():
            unit = units[system == "metric"]
            assert f"({unit})" in _label(page, f"{chute}_{suffix}")
    # every label of the form in the system's words only (the shape's unit select aside)
    other = METRIC_WORDS if system == "metric" else US_WORDS
    # the shape's lengths follow their own select; the air's constants and the pitch
    # inertia are SI on both systems (docs/launch-day.md "The form's units")
    si_only = {"atm_rho0", "atm_r", "atm_g", "rocket_pitch_inertia_kgm2"}
    skipped = {f"f-{n}" for n in forms.SHAPE_LENGTHS | si_only}
    labels = re.findall(r'<label for="([^"]*)">(.*?)</label>', page, re.S)
    assert len(labels) > 60
    for target, raw in labels:
        if target in skipped:
            continue
        assert not other.search(html.unescape(re.sub(r"<[^>]+>", "", raw))), raw
    # the unit selects beside the numbers are preselected from the system
    expected = {"us": ("lb", "in", "ft", "kt"), "metric": ("kg", "cm", "m", "ms")}[system]
    got = tuple(
        values[n]
        for n in (
            "rocket_mass_unit",
            "geometry_length_unit",
            "wind_altitude_unit",
            "wind_speed_unit",
        )
    )
    assert got == expected
    assert "(m AMSL)" in page if system == "metric" else "(ft AMSL)" in page


def test_the_example_in_metric_shows_round_numbers(client: TestClient) -> None:
    values = _form_values(_form(client, "metric"))
    assert values["flight_apogee"] == "7315.2"  # 24,000 ft
    assert values["site_elevation"] == "228.6" and values["flight_main_deploy"] == "304.8"
    assert values["rocket_mass"] == "8" and values["rocket_body_diameter"] == "7.62"
    assert values["main_diameter"] == "152.4" and values["sim_layer"] == "30.48"
    assert values["wind_altitude_0"] == "7315" and values["wind_speed_0"] == "12.9"
    converting = {f.name for f in FIELDS if f.converts} | {"rocket_mass"}
    for name, value in values.items():
        if re.fullmatch(r"-?\d+\.\d+", value) and name in converting:
            assert len(value.split(".")[1]) <= 2, (name, value)
    us = _form_values(_form(client, "us"))
    assert us["flight_apogee"] == "24000" and us["rocket_mass"] == "17.637"


def _answer(client: TestClient, values: dict[str, str]) -> dict[str, Any]:
    response = client.post("/assess.json", data=values)
    assert response.status_code == 200, response.text[:500]
    data: dict[str, Any] = response.json()
    return data


def test_a_metric_form_gives_the_answer_of_the_same_us_form(client: TestClient) -> None:
    us = _form_values(_form(client, "us"))
    us["motor_position"] = ""
    # the form's switch converts what was typed: the metric form of the same plan
    switched = client.post("/form/units", data={**us, "units_to": "metric"})
    assert switched.status_code == 200
    assert switched.cookies.get("rso_units") == "metric"
    metric = _form_values(switched.text)
    assert metric["form_units"] == "metric"
    assert metric["flight_apogee"] == "7315.2" and metric["rocket_mass"] == "8"
    assert metric["rocket_mass_unit"] == "kg" and metric["wind_speed_unit"] == "ms"
    assert metric["wind_speed_0"] == f"{25 * KT:.2f}"  # 12.86: as precise as 25 kt typed
    assert "(m AGL)" in _label(switched.text, "flight_apogee")
    a, b = _answer(client, us), _answer(client, metric)
    # the same to the typed precision: 25 kt is 12.86 m/s, and the wind's top level
    # (24,000 ft, 7315.2 m) meets a layer edge, so one layer of 240 moves to the extension
    for key in ("range_m", "bearing_deg"):
        assert b["drift"]["mean_landing"][key] == pytest.approx(
            a["drift"]["mean_landing"][key], rel=5e-3
        )
    assert b["zones"]["red"]["radius_m"] == pytest.approx(a["zones"]["red"]["radius_m"], rel=1e-3)
    assert b["decision"]["status"] == a["decision"]["status"]
    # the field that says the system is read: the same numbers read as US are another plan
    wrong = _answer(client, {**metric, "form_units": "us"})
    assert wrong["drift"]["mean_landing"]["range_m"] != pytest.approx(
        a["drift"]["mean_landing"]["range_m"], rel=0.05
    )
    # and back to US: the numbers as they were typed
    back = _form_values(client.post("/form/units", data={**metric, "units_to": "us"}).text)
    for name in ("flight_apogee", "site_elevation", "rocket_mass", "wind_speed_0", "sim_layer"):
        assert back[name] == us[name], name


def test_numbers_are_read_in_the_metric_unit(client: TestClient) -> None:
    values = _form_values(_form(client, "metric"))
    values.update(flight_apogee="3,048", rocket_mass="10", rocket_body_diameter="10")
    values.update(flight_rail_length="2.5", weather_gust="9", waiver_radius="5")
    values.update(main_way="rate", main_rate="6")
    plan, _ = forms.plan_from_form(values)
    assert plan.flight.apogee_m_agl == pytest.approx(3048.0)
    assert plan.rocket.dry_mass_kg == pytest.approx(10.0)
    assert plan.rocket.body_diameter_m == pytest.approx(0.1)
    assert plan.flight.rail_length_m == pytest.approx(2.5)
    assert plan.weather is not None and plan.weather.gust_ms == pytest.approx(9.0)
    assert plan.waiver is not None and plan.waiver.radius_m == pytest.approx(5000.0)
    assert plan.rocket.main is not None and plan.rocket.main.descent_rate_ms == pytest.approx(6)
    us = dict(forms.form_from_plan(example_plan()).values)
    us.update(flight_apogee="24,000", rocket_mass="20", weather_gust="20", waiver_radius="3")
    plan, _ = forms.plan_from_form(us)
    assert plan.flight.apogee_m_agl == pytest.approx(24_000 * FT)
    assert plan.rocket.dry_mass_kg == pytest.approx(20 * LB)
    assert plan.weather is not None and plan.weather.gust_ms == pytest.approx(20 * KT)
    assert plan.waiver is not None and plan.waiver.radius_m == pytest.approx(3 * 1852)


def test_an_error_in_metric_is_marked_in_metric_words(client: TestClient) -> None:
    values = _form_values(_form(client, "metric"))
    values.update(flight_apogee="300", flight_main_deploy="500", site_elevation="-600")
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    # the form comes back as typed, in metres, with its labels in metres
    again = _form_values(response.text)
    assert again["flight_apogee"] == "300" and again["form_units"] == "metric"
    assert "(m AGL)" in _label(response.text, "flight_apogee")
    messages = " ".join(
        error_text(response.text, n) for n in ("flight_apogee", "flight_main_deploy")
    )
    assert messages.strip() == "500 m is above the apogee 300 m", messages
    assert "ft" not in messages and "_m" not in messages
    assert error_text(response.text, "site_elevation") == "must be at least -500 m AMSL"
    # the same mistake on a US form: in feet
    us = _form_values(_form(client, "us"))
    us.update(flight_apogee="1000", flight_main_deploy="1500")
    response = client.post("/assess", data=us)
    messages = " ".join(
        error_text(response.text, n) for n in ("flight_apogee", "flight_main_deploy")
    )
    assert messages.strip() == "1,500 ft is above the apogee 1,000 ft", messages
    assert not re.search(r"\d m\b", messages)


def test_a_saved_plan_edited_in_metric(client: TestClient) -> None:
    plan = example_plan()
    plan["flight"]["apogee_m_agl"] = 2438.0  # typed in metres somewhere
    client.cookies.set("rso_units", "us")
    us = _form_values(client.post("/edit", data={"plan_json": json.dumps(plan)}).text)
    assert us["flight_apogee"] == f"{2438 / FT:.1f}"  # 7998.7, to the foot field's step
    plan["flight"]["apogee_m_agl"] = 2438.397
    us = _form_values(client.post("/edit", data={"plan_json": json.dumps(plan)}).text)
    assert us["flight_apogee"] == "8000"  # not 7999.99
    client.cookies.set("rso_units", "metric")
    metric = _form_values(client.post("/edit", data={"plan_json": json.dumps(plan)}).text)
    assert metric["flight_apogee"] == "2438.4" and metric["form_units"] == "metric"
    assert metric["rocket_body_length"] == "177.8"  # 70 in


@pytest.mark.parametrize("system", ["us", "metric"])
def test_no_internal_names_on_the_form_page(client: TestClient, system: str) -> None:
    page = _form(client, system)
    shown = _shown(page)
    assert not INTERNAL_KEY.search(shown), INTERNAL_KEY.search(shown)
    if system == "metric":
        assert not US_NUMBERS.search(shown), US_NUMBERS.findall(shown)


def test_the_extras_banner_speaks_the_form_words(client: TestClient) -> None:
    plan = example_plan()
    plan["wind"]["notes"] = ["read from a sounding"]
    plan["simulation"]["k_residual"] = 0.5
    page = client.post("/edit", data={"plan_json": json.dumps(plan)}).text
    banner = re.search(r"This plan also carries (.*?), which the form", page, re.S)
    assert banner, "the banner is shown"
    words = html.unescape(banner.group(1))
    assert "the wind's notes" in words and "the residual error factor" in words
    assert not INTERNAL_KEY.search(words) and "." not in words


def test_a_motor_position_without_a_thrust_curve_is_said(client: TestClient) -> None:
    values = _form_values(_form(client, "us"))
    values["motor_position"] = "60"
    page = client.post("/assess", data=values)
    assert page.status_code == 200
    text = html.unescape(page.text)
    assert 'Motor position given ("Motor aft end from the nose" 60 in) but no thrust curve' in text
    assert "the ascent is not flown" in text
    # the JSON twin is the API's answer: no form words added to it
    answer = _answer(client, values)
    assert not any("Motor position" in w for w in answer["warnings"])
    values["motor_position"] = ""
    assert "Motor position given" not in client.post("/assess", data=values).text


def test_the_old_field_names_still_read(client: TestClient) -> None:
    """A form kept by a browser tab before the rename (static/form_memory.js)."""
    old = {k: v for k, v in dict(forms.form_from_plan(example_plan()).values).items() if v}
    old.pop("form_units")
    old["flight_apogee_ft"] = old.pop("flight_apogee")
    old["site_elevation_ft"] = old.pop("site_elevation")
    old["site_dwelling_m"] = "1000"  # that name was in metres
    old["main_diameter_in"] = old.pop("main_diameter")
    plan, state = forms.plan_from_form(old)
    assert plan.flight.apogee_m_agl == pytest.approx(24_000 * FT)
    assert plan.site.distance_to_nearest_dwelling_m == pytest.approx(1000, abs=0.02)
    assert plan.rocket.main is not None and plan.rocket.main.diameter_m == pytest.approx(60 * INCH)
    assert state.values["flight_apogee"] == "24000" and "flight_apogee_ft" not in state.values
    wind = json.dumps(example_plan()["wind"])
    page = client.post("/form/from-wind", data={"wind_json": wind, "form_values": json.dumps(old)})
    assert page.status_code == 200
    assert _form_values(page.text)["flight_apogee"] == "24000"


def test_a_wind_text_read_into_a_metric_form_is_in_metres(client: TestClient) -> None:
    from tests.web.test_pages import F214_TEXT

    values = _form_values(_form(client, "metric"))
    values.update(site_name="Kept", wind_text_format="f214", wind_text=F214_TEXT)
    page = client.post("/form/wind", data=values)
    assert page.status_code == 200
    read = _form_values(page.text)
    assert read["form_units"] == "metric" and read["site_name"] == "Kept"
    assert read["flight_apogee"] == values["flight_apogee"]  # the rest as typed
    assert (read["wind_altitude_unit"], read["wind_speed_unit"]) == ("m", "ms")
    rows = sorted(
        {m.group(1) for k in read if (m := re.match(r"wind_altitude_(\d+)$", k))}, key=int
    )
    # the F214's 24,000 ft and 40 kt, to 1 m and 0.1 m/s
    assert read[f"wind_altitude_{rows[0]}"] == "7315"
    assert read[f"wind_speed_{rows[0]}"] == f"{40 * KT:.1f}"
    # the profile from the wind page into a form that has none kept: the example, metric
    wind = json.dumps(example_plan()["wind"])
    page = client.post("/form/from-wind", data={"wind_json": wind})
    example = _form_values(page.text)
    assert example["form_units"] == "metric" and example["flight_apogee"] == "7315.2"
    assert example["wind_speed_unit"] == "ms" and example["wind_altitude_0"] == "7315"


def test_an_openrocket_file_into_a_metric_form(client: TestClient) -> None:
    from tests.web.test_pages_ork import Design, _read, ork_bytes

    values = _form_values(_form(client, "metric"))
    page = _read(client, values, ork_bytes(Design()))
    assert page.status_code == 200, page.text[:300]
    filled = _form_values(page.text)
    assert filled["form_units"] == "metric"
    assert filled["rocket_mass"] == "5.5" and filled["rocket_mass_unit"] == "kg"
    assert filled["rocket_body_diameter"] == "10.16"  # 0.1016 m in cm
    assert filled["flight_apogee"] == "2500"
    assert filled["motor_position"] == "151" and filled["geometry_length_unit"] == "cm"
    assert "(m)" in _label(page.text, "flight_rail_length")


def test_a_unit_choice_is_never_guessed(client: TestClient) -> None:
    values = _form_values(_form(client, "metric"))
    values["rocket_mass_unit"] = "stone"
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    assert error_text(response.text, "rocket_mass") == "choose kg or lb"
    # a shape typed with no length unit sent: the form's system's own (cm on a metric form)
    values = _form_values(_form(client, "metric"))
    values.pop("geometry_length_unit")
    values.update(
        geometry_overall_length="180",
        geometry_nose_length="40",
        geometry_fin_count="3",
        geometry_fin_root_chord="20",
        geometry_fin_tip_chord="10",
        geometry_fin_span="10",
    )
    plan, _ = forms.plan_from_form(values)
    assert plan.rocket.geometry is not None
    assert plan.rocket.geometry.overall_length_m == pytest.approx(1.8)
