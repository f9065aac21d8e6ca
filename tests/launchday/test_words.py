"""Words on the pages (issue 15, part 8): numbers with thousands separators, wind rows
counted from 1, the form's labels and units instead of plan paths and validator phrases
(the API keeps its own), through the real app."""

from __future__ import annotations

import re

import pytest
from fastapi.testclient import TestClient

from app.examples import example_plan
from app.web import forms

SAMPLES = "100"


def _values() -> dict[str, str]:
    values = dict(forms.form_from_plan(example_plan()).values)
    values["sim_samples"] = SAMPLES
    return values


@pytest.mark.parametrize(
    ("text", "value"),
    [("24,000", 24000.0), ("1,234,567.5", 1234567.5), ("24 000", 24000.0), ("-1,500", -1500.0)],
)
def test_thousands_separators_are_read(text: str, value: float) -> None:
    assert forms.parse_number(text) == value


@pytest.mark.parametrize("text", ["4,5", "24,00", "2,4000", ",500", "1,,000"])
def test_a_comma_that_is_no_thousands_separator_is_refused(text: str) -> None:
    with pytest.raises(ValueError, match="comma separates thousands"):
        forms.parse_number(text)


def test_24000_with_a_comma_is_accepted_by_the_form(app_client: TestClient) -> None:
    values = _values()
    values["flight_apogee"] = "24,000"
    page = app_client.post("/assess", data=values)
    assert page.status_code == 200, page.text[:3000]
    answer = app_client.post("/assess.json", data=values).json()
    inputs = answer["drift"]["inputs"]
    assert inputs["apogee_m_amsl"] - inputs["site_elevation_m"] == pytest.approx(24000 * 0.3048)


def _summary(page: str) -> str:
    """The error summary's visible text (tags and their attributes left out)."""
    match = re.search(r'<div class="error-summary".*?</div>', page, re.S)
    assert match, "the page has an error summary"
    return re.sub(r"<[^>]+>", " ", match.group(0))


def test_a_bad_third_wind_row_is_named_row_3(app_client: TestClient) -> None:
    values = _values()
    rows = sorted(int(k.rsplit("_", 1)[1]) for k in values if re.match(r"wind_speed_\d+$", k))
    third = rows[2]
    values[f"wind_speed_{third}"] = "fast"
    page = app_client.post("/assess", data=values)
    assert page.status_code == 422
    summary = _summary(page.text)
    assert "Wind row 3, speed" in summary
    assert "wind_speed_" not in summary and "wind.levels" not in summary


def test_validator_phrases_become_the_forms_words_and_units(app_client: TestClient) -> None:
    values = _values()
    values["site_elevation"] = "-5000"  # the schema's bound is in metres
    values["flight_apogee"] = "0"
    page = app_client.post("/assess", data=values)
    assert page.status_code == 422
    text = page.text
    assert "Input should be" not in text
    assert "apogee_m_agl" not in text and "flight.apogee" not in text
    summary = _summary(text)
    assert "Apogee" in summary and "ft AGL" in summary
    # The API keeps its field paths and pydantic's words (its contract).
    plan = example_plan()
    plan["flight"]["apogee_m_agl"] = 0
    api = app_client.post("/api/v1/assess", json=plan)
    assert api.status_code == 422
    assert any(e["field"] == "flight.apogee_m_agl" for e in api.json()["errors"])


def test_page_message_converts_the_bound_to_the_fields_unit() -> None:
    got = forms.page_message("flight_apogee", "Input should be greater than 304.8")
    assert got == "must be more than 1,000 ft AGL"
    assert forms.page_message(None, "Field required") == "required"
    assert forms.page_message("wind_direction_2", "Input should be less than 360") == (
        "must be less than 360 deg"
    )
