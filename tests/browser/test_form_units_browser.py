"""The plan form's units switch in a real chromium (issue 15 point 4; docs/launch-day.md
"The form's units"): the footer's switch on the form page converts the values already
typed, the labels follow, and the tab's form memory keeps the new names."""

from __future__ import annotations

import json
from typing import Any

import pytest

from tests.browser.conftest import RecordedPage

pytestmark = pytest.mark.browser


def _label(page: Any, name: str) -> str:
    text: str = page.locator(f'label[for="f-{name}"]').inner_text()
    return text


def test_the_footer_switch_converts_what_was_typed(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.context.clear_cookies()
    page.goto(server + "/")
    assert "(ft AGL)" in _label(page, "flight_apogee")
    page.fill("#f-flight_apogee", "10,000")
    page.fill("#f-site_elevation", "1500")
    page.fill("#f-rocket_mass", "20")  # lb, the US form's mass unit
    page.fill("#f-wind_speed_0", "30")
    with page.expect_navigation():
        page.locator("#units-link").click()
    assert page.input_value("#f-flight_apogee") == "3048"
    assert page.input_value("#f-site_elevation") == "457.2"
    assert page.input_value("#f-rocket_mass") == "9.072"  # 20 lb
    assert page.input_value("#f-rocket_mass_unit") == "kg"
    assert page.input_value("#f-wind_speed_unit") == "ms"
    assert page.input_value("#f-wind_speed_0") == "15.43"  # 30 kt
    assert page.input_value("#f-form_units") == "metric"
    assert "(m AGL)" in _label(page, "flight_apogee")
    assert "(m/s)" in page.locator(".js-speed-unit").first.inner_text()
    assert "US" in page.locator("#form-units-switch").inner_text()
    # the tab's memory of the form (for the wind page's button) has the new names
    kept = json.loads(page.evaluate("() => sessionStorage.getItem('rso-plan-form')"))
    assert kept["flight_apogee"] == "3048" and kept["form_units"] == "metric"
    assert not any(name.endswith("_ft") for name in kept)
    # and back with the form's own button (a POST page's footer has no switch): as typed
    with page.expect_navigation():
        page.locator("#form-units-switch").click()
    assert page.input_value("#f-flight_apogee") == "10000"
    assert page.input_value("#f-rocket_mass") == "20"
    assert page.input_value("#f-wind_speed_0") == "30"
    assert "(ft AGL)" in _label(page, "flight_apogee")
    desktop.screenshot("form-units-1366x768.png")
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []
    page.context.clear_cookies()
