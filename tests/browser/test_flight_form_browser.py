"""In headless chromium: the plan form's "Rocket shape and flight model" fields (issue 11
point 6). Typed shape -> the results page's flight table shows the margin that shape gives;
a nose longer than the rocket is marked on the nose-length field."""

from __future__ import annotations

import json
import re
from typing import Any

import pytest

from app.schemas.plan import Plan
from app.services import assess as assess_service
from tests.browser.conftest import RecordedPage
from tests.whole_flight_plans import k450_plan

pytestmark = pytest.mark.browser

SHAPE = {
    "geometry_overall_length": "70.87",
    "geometry_nose_length": "15.75",
    "geometry_fin_count": "4",
    "geometry_fin_root_chord": "7.9",
    "geometry_fin_tip_chord": "3.1",
    "geometry_fin_span": "3.9",
    "geometry_fin_sweep": "3.9",
    "rocket_cg_from_nose": "41.3",
}


def _edit(page: Any, server: str, plan: dict[str, Any]) -> None:
    """Open the plan in the form, as the results page's "Change this plan" does."""
    page.goto(server + "/")
    with page.expect_navigation():
        page.evaluate(
            """(text) => {
                const form = document.createElement("form");
                form.method = "post";
                form.action = "/edit";
                for (const [name, value] of [["plan_json", text],
                    ["csrf_token", document.querySelector("input[name=csrf_token]").value]]) {
                    const field = document.createElement("input");
                    field.type = "hidden";
                    field.name = name;
                    field.value = value;
                    form.appendChild(field);
                }
                document.body.appendChild(form);
                form.submit();
            }""",
            json.dumps(plan),
        )


def _plan_without_shape() -> dict[str, Any]:
    plan = k450_plan()
    plan["flight"]["apogee_m_agl"] = 1_900.0
    plan["simulation"]["samples"] = 100
    plan["site"]["distance_to_nearest_dwelling_m"] = 1_500.0  # for the azimuth limits
    del plan["rocket"]["geometry"], plan["rocket"]["cg_from_nose_m"]
    return plan


def test_typed_shape_gives_the_flight_tables_margin(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    _edit(page, server, _plan_without_shape())
    assert page.locator("#shape").get_attribute("open") is None  # nothing of it given yet
    page.click("#shape > summary")
    for name, value in SHAPE.items():
        page.fill(f"#f-{name}", value)
    page.select_option("#f-geometry_nose_shape", "von_karman")
    page.select_option("#f-flight_ascent_model", "rigid_body")
    desktop.screenshot("form-rocket-shape-1366x768.png")
    with page.expect_navigation(timeout=120_000):
        page.click("#plan-form .actions button.primary >> nth=0")
    table = page.locator("table.flight-table")
    assert table.is_visible()
    row = table.locator("tr", has_text="Static margin liftoff / burnout").inner_text()
    # The same plan run here: the page's margin is the one its shape gives.
    text = page.locator("input[name=plan_json]").first.get_attribute("value") or ""
    plan = Plan.model_validate_json(text)
    assert plan.rocket.geometry is not None and plan.rocket.geometry.nose_shape == "von_karman"
    answer = assess_service.run(plan)
    assert answer.drift is not None and answer.drift.flight is not None
    margin = answer.drift.flight.static_margin_burnout_cal
    assert margin > 1.0 and f"{margin:,.2f}" in row, row
    assert page.locator("#failure-modes-table tbody tr").count() == 4
    limits = answer.ballistic.azimuth_limits if answer.ballistic else None
    assert limits is not None
    rows = page.locator("#azimuth-limits-table tbody tr")
    assert rows.count() == len(limits.azimuths) and rows.first.is_visible()
    assert f"{limits.worst_azimuth_deg:03.0f}°" in page.locator("#azimuth-worst").inner_text()
    desktop.screenshot("results-typed-shape-1366x768.png")
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []


def test_a_nose_longer_than_the_rocket_is_marked(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    plan = k450_plan()
    plan["flight"]["apogee_m_agl"] = 1_900.0
    _edit(page, server, plan)
    assert page.locator("#shape").get_attribute("open") == ""  # the plan has a shape
    # the length labels follow the unit chosen beside them
    label = page.locator("label[for=f-geometry_nose_length] .js-shape-unit")
    assert label.inner_text() == "(in)"
    page.select_option("#f-geometry_length_unit", "cm")
    assert label.inner_text() == "(cm)"
    page.select_option("#f-geometry_length_unit", "in")
    page.fill("#f-geometry_nose_length", "80")
    with page.expect_navigation(timeout=120_000):
        page.click("#plan-form .actions button.primary >> nth=0")
    field = page.locator("#f-geometry_nose_length")
    assert field.get_attribute("aria-invalid") == "true" and field.input_value() == "80"
    message = page.locator("#e-geometry_nose_length")
    assert message.is_visible()
    assert re.search(r"the nose \(80\.0 in\) is not shorter than the rocket", message.inner_text())
    summary = page.locator("#error-summary").inner_text()
    assert "Nose length" in summary
    desktop.screenshot("form-nose-too-long-1366x768.png")
    # the page itself came with its 422 (chromium logs that); nothing else went wrong
    assert [e for e in desktop.console_errors if "status of 422" not in e] == []
