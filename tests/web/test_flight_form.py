"""The plan form's whole-flight fields (issue 11 point 6): the rocket's shape, CG, inertia,
margin, motor position and ascent model, the dispersions and the failure modes, typed in the
form's units, round-tripped through the plan, and bad input marked on its field in the
form's words (through the real app, TestClient)."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.schemas.plan import Plan
from app.units import FT, INCH
from app.web import forms
from tests.web.test_pages import error_text, example_form, field_tag, field_value, plan_json_of
from tests.whole_flight_plans import k450_plan


def _plan(**flight: Any) -> dict[str, Any]:
    data = k450_plan()
    data["flight"]["apogee_m_agl"] = 1_900.0
    data["flight"].update(flight)
    data["simulation"]["samples"] = 100
    return data


def _values(data: dict[str, Any]) -> dict[str, str]:
    return dict(forms.form_from_plan(data).values)


def test_the_fields_show_the_plan_in_inches_and_percent() -> None:
    data = _plan(ascent_model="rigid_body")
    data["rocket"]["pitch_inertia_kgm2"] = 1.2
    data["motor"]["position"] = 1.75
    data["dispersion"] = {"impulse_percent": 4.0, "main_deploy_m": 20.0}
    data["failure_modes"] = {"main_fails": 0.05, "drogue_fails": 0.01, "no_recovery": 0.005}
    data["zones"] = {"failure_no_go_risk": 0.002}
    values = _values(Plan.model_validate(data).model_dump(mode="json"))
    # to the inch field's step (0.001 in)
    assert values["geometry_overall_length"] == f"{1.8 / INCH:.3f}"  # 70.87
    assert values["geometry_nose_length"] == f"{0.4 / INCH:.3f}"
    assert values["geometry_nose_shape"] == "ogive" and values["geometry_fin_count"] == "3"
    assert values["rocket_cg_from_nose"] == f"{1.05 / INCH:.3f}"
    assert values["rocket_pitch_inertia_kgm2"] == "1.2"
    assert float(values["motor_position"]) == round(1.75 / INCH, 3)
    assert values["flight_ascent_model"] == "rigid_body"
    assert values["disp_impulse_percent"] == "4" and values["disp_burn_time_percent"] == "3"
    assert values["disp_main_deploy"] == f"{20 / FT:.1f}"  # to 0.1 ft
    assert values["failure_main_fails_percent"] == "5"
    assert values["failure_no_recovery_percent"] == "0.5"
    assert values["zones_failure_no_go_risk_percent"] == "0.2"
    # nothing of it travels unseen any more: the fields say it all
    extras = forms.extras_of(values)
    assert not {"rocket.geometry", "dispersion", "failure_modes"} & set(extras)
    assert "position" not in extras["motor"] and extras["motor"]["eng"]
    # and the form gives the same plan back (to the form's six figures)
    back = forms.plan_from_form(values)[0]
    assert back.rocket.geometry is not None
    assert back.rocket.geometry.fin_root_chord_m == pytest.approx(0.2, rel=1e-5)
    assert back.rocket.cg_from_nose_m == pytest.approx(1.05, abs=0.0005 * INCH)  # the step
    assert back.motor is not None and back.motor.position == pytest.approx(1.75, rel=1e-5)
    assert back.flight.ascent_model == "rigid_body"
    assert back.dispersion is not None and back.dispersion.impulse_percent == 4.0
    assert back.dispersion.main_deploy_m == pytest.approx(20.0, abs=0.05 * FT)  # 0.1 ft step
    assert back.failure_modes is not None and back.failure_modes.no_recovery == 0.005
    assert back.zones.failure_no_go_risk == pytest.approx(0.002)


def test_blank_fields_give_no_shape_and_the_documented_defaults() -> None:
    values = example_form()
    assert values["geometry_overall_length"] == "" and values["disp_drag_percent"] == ""
    values["geometry_nose_shape"] = "conical"  # a select always sends something
    plan = forms.plan_from_form(values)[0]
    assert plan.rocket.geometry is None and plan.rocket.cg_from_nose_m is None
    assert plan.dispersion is None and plan.failure_modes is None
    assert plan.flight.ascent_model is None


def test_clearing_the_motor_position_clears_it() -> None:
    data = _plan()
    data["motor"]["position"] = 1.75
    values = _values(data)
    values["motor_position"] = ""
    plan = forms.plan_from_form(values)[0]
    assert plan.motor is not None and plan.motor.position is None


def test_typed_shape_flies_and_the_results_show_its_margin(client: TestClient) -> None:
    data = _plan()
    del data["rocket"]["geometry"], data["rocket"]["cg_from_nose_m"]
    values = _values(data)
    typed = {
        "geometry_overall_length": "70.87",
        "geometry_nose_shape": "von_karman",
        "geometry_nose_length": "15.75",
        "geometry_fin_count": "4",
        "geometry_fin_root_chord": "7.9",
        "geometry_fin_tip_chord": "3.1",
        "geometry_fin_span": "3.9",
        "geometry_fin_sweep": "3.9",
        "rocket_cg_from_nose": "41.3",
        "disp_impulse_percent": "0",
        "failure_no_recovery_percent": "2.5",
    }
    values.update(typed)
    page = client.post("/assess", data=values)
    assert page.status_code == 200, page.text[:3000]
    plan = Plan.model_validate_json(plan_json_of(page.text))
    assert plan.rocket.geometry is not None and plan.rocket.geometry.nose_shape == "von_karman"
    assert plan.rocket.geometry.fin_count == 4
    assert plan.rocket.cg_from_nose_m == pytest.approx(41.3 * INCH)
    answer = client.post("/assess.json", data=values).json()
    flight = answer["drift"]["flight"]
    assert flight["static_margin_burnout_cal"] > 1.0
    assert "The flight (ascent to apogee)" in page.text
    assert f"{flight['static_margin_burnout_cal']:,.2f}" in page.text
    modes = {m["mode"]: m["probability"] for m in answer["drift"]["failure_modes"]}
    assert modes["no_recovery"] == pytest.approx(0.025)
    # the edit form shows the shape again, open
    edit = client.post("/edit", data={"plan_json": plan_json_of(page.text)}).text
    assert field_value(edit, "geometry_fin_count") == "4"
    assert "selected" in edit.split('value="von_karman"')[1].split(">")[0]
    assert '<details id="shape" open>' in edit and '<details id="dispersions" open>' in edit


def test_an_unstable_rocket_is_marked_on_the_shape_and_cg(client: TestClient) -> None:
    values = _values(_plan())
    # fins far too small: the centre of pressure sits near the nose, ahead of the CG
    values.update(
        geometry_fin_span="0.4",
        geometry_fin_root_chord="0.8",
        geometry_fin_tip_chord="0.4",
        geometry_fin_sweep="0",
    )
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    for name in ("geometry_overall_length", "rocket_cg_from_nose"):
        message = error_text(r.text, name)
        assert message.startswith("unstable: the static margin at burnout is -"), message
        assert "calibres" in message and f"CG {1.05 / INCH:.1f} in" in message
        assert " m from the nose" not in message and "ascent_model" not in message
        assert 'aria-invalid="true"' in field_tag(r.text, name)
    assert '<details id="shape" open>' in r.text
    api = client.post("/assess.json", data=values)
    assert api.status_code == 422
    assert api.json()["errors"][0]["field"] == "rocket.geometry"


def test_a_nose_longer_than_the_rocket_is_marked_on_the_nose(client: TestClient) -> None:
    values = _values(_plan())
    values["geometry_nose_length"] = "80"
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    message = error_text(r.text, "geometry_nose_length")
    assert message == "the nose (80.0 in) is not shorter than the rocket (overall length 70.9 in)"
    assert field_value(r.text, "geometry_nose_length") == "80"  # kept as typed


def test_a_partial_shape_names_what_it_lacks(client: TestClient) -> None:
    values = _values(_plan())
    values["geometry_nose_length"] = values["geometry_fin_span"] = ""
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    for name in ("geometry_nose_length", "geometry_fin_span"):
        assert error_text(r.text, name) == (
            "needed for the rocket's shape (or clear the shape's lengths)"
        )
    assert error_text(r.text, "geometry_nose_shape") == ""


def test_bad_dispersions_and_failures_in_the_forms_units(client: TestClient) -> None:
    values = _values(_plan())
    values.update(
        geometry_fin_count="2",
        disp_main_deploy="9000",
        disp_drag_percent="5,5",
        failure_main_fails_percent="60",
        failure_drogue_fails_percent="50",
    )
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    assert error_text(r.text, "geometry_fin_count") == "must be at least 3"
    assert error_text(r.text, "disp_main_deploy") == "must be at most 3,280.84 ft 1σ"
    assert "write decimals with a point" in error_text(r.text, "disp_drag_percent")
    assert error_text(r.text, "failure_no_recovery_percent") == (
        "the failure probabilities add up to 111 % (over 100 %)"
    )
    assert '<details id="dispersions" open>' in r.text


def test_a_plan_without_them_keeps_the_fieldsets_closed(client: TestClient) -> None:
    page = client.get("/").text
    assert '<details id="shape">' in page and '<details id="dispersions">' in page
    assert 'name="geometry_overall_length"' in page and 'name="failure_main_fails_percent"' in page


CM_SHAPE = {
    "geometry_length_unit": "cm",
    "geometry_overall_length": "180",
    "geometry_nose_length": "40",
    "geometry_fin_root_chord": "20",
    "geometry_fin_tip_chord": "8",
    "geometry_fin_span": "10",
    "geometry_fin_sweep": "10",
    "geometry_fin_from_tail": "0",
    "rocket_cg_from_nose": "105",
    "motor_position": "175",
}


def test_the_shape_typed_in_centimetres() -> None:
    values = _values(_plan())
    assert values["geometry_length_unit"] == "in"
    values.update(CM_SHAPE)
    plan = forms.plan_from_form(values)[0]
    g = plan.rocket.geometry
    assert g is not None and g.overall_length_m == pytest.approx(1.8)
    assert g.nose_length_m == pytest.approx(0.4) and g.fin_span_m == pytest.approx(0.1)
    assert plan.rocket.cg_from_nose_m == pytest.approx(1.05)
    assert plan.motor is not None and plan.motor.position == pytest.approx(1.75)
    # the body's own dimensions stay in the system's unit (inches, to 0.001 in)
    assert plan.rocket.body_diameter_m == pytest.approx(0.098, abs=0.00001 * 25.4 / 2)


def test_the_chosen_unit_in_the_messages(client: TestClient) -> None:
    values = _values(_plan())
    values.update(CM_SHAPE, geometry_overall_length="6000", geometry_nose_length="7000")
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    assert error_text(r.text, "geometry_overall_length") == "must be at most 5,000 cm"
    assert "(cm)" in r.text.split('for="f-geometry_nose_length"')[1].split("</label>")[0]
    values.update(CM_SHAPE, geometry_fin_span="1", geometry_fin_root_chord="2")
    values.update(geometry_fin_tip_chord="1", geometry_fin_sweep="0")
    r = client.post("/assess", data=values)
    assert r.status_code == 422
    message = error_text(r.text, "rocket_cg_from_nose")
    assert message.startswith("unstable:") and "CG 105.0 cm)" in message, message
    values["geometry_length_unit"] = "furlong"
    r = client.post("/assess", data=values)
    assert error_text(r.text, "geometry_length_unit") == "choose in, cm, mm"


def test_a_file_read_into_a_form_in_centimetres_keeps_the_typed_lengths() -> None:
    values = _values(_plan())
    values.update(CM_SHAPE)
    geometry = k450_plan()["rocket"]["geometry"]
    state = forms.with_ork(values, {"rocket": {"geometry": geometry}})
    # the file's lengths are written in the unit chosen (cm), and the CG and motor place
    # typed in centimetres (not in the file) stay as typed
    assert state.values["geometry_length_unit"] == "cm"
    assert state.values["geometry_nose_length"] == "40"
    assert state.values["rocket_cg_from_nose"] == CM_SHAPE["rocket_cg_from_nose"]
    assert state.values["motor_position"] == CM_SHAPE["motor_position"]
    plan = forms.plan_from_form(state.values)[0]
    assert plan.rocket.cg_from_nose_m == pytest.approx(1.05, rel=1e-5)
