"""The wind and launch-window pages in a real headless chromium (uvicorn on 127.0.0.1)."""

from __future__ import annotations

import json
from datetime import date
from pathlib import Path
from typing import Any

import pytest

from app.services import forecast
from tests.browser.conftest import RecordedPage
from tests.services import openmeteo_mock

pytestmark = pytest.mark.browser

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"
PLOT_TIMEOUT_MS = 30_000


def _submit(page: Any) -> None:
    with page.expect_navigation():
        page.locator("button.primary").first.click()


def test_upload_a_bulletin_and_see_the_profile(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.goto(server + "/wind")
    page.select_option("#wind-format", "fb")
    page.fill("#wind-station", "DEN")
    page.fill("#wind-date", "2026-06-12")
    page.set_input_files("#wind-file", str(FIXTURES / "fb_kwno_121200.txt"))
    _submit(page)
    rows = page.locator("#wind-levels tbody tr")
    assert rows.count() == 7
    assert rows.first.locator("td").nth(2).inner_text() == "199"
    assert "199 kt or more" in page.locator("#wind-notes").inner_text()
    validity = page.locator("#wind-validity").inner_text()
    assert validity == "2026-06-12 14:00 UTC to 2026-06-12 21:00 UTC", validity
    times = page.locator("#wind-validity time")
    assert times.first.get_attribute("datetime") == "2026-06-12T14:00:00Z"
    wind = json.loads(page.locator("#wind-json").input_value())
    assert wind["station"] == "DEN" and len(wind["levels"]) == 7
    desktop.screenshot("wind-1366x768.png")
    assert desktop.outside_requests() == [] and desktop.console_errors == []


def test_bad_paste_marks_the_field(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.goto(server + "/wind")
    page.select_option("#wind-format", "wyoming")
    page.fill("#wind-text", "24 | 270 | 45 | -37\n")
    with page.expect_navigation():
        page.locator("button.primary").first.click()
    assert "choose format 'f214'" in page.locator("#wind-errors").inner_text()
    assert page.locator("#wind-text").get_attribute("aria-invalid") == "true"


def test_window_timeline_and_zones(server: str, tablet: RecordedPage) -> None:
    plan = openmeteo_mock.site_plan()
    levels = forecast.levels_for(8000)
    hours = forecast.parse_response(
        openmeteo_mock.recorded(), date(2026, 6, 13), lat=51.45, lon=-2.58, levels=levels
    )[10:16]
    hours_json = json.dumps(
        {
            "hours": [
                {"time": h.time.isoformat(), "wind": h.wind.model_dump(mode="json")} for h in hours
            ]
        }
    )
    page = tablet.page
    page.goto(server + "/window")
    page.fill("#window-plan", json.dumps(plan))
    page.check("input[name=source][value=hours]")
    page.fill("#window-hours", hours_json)
    _submit(page)
    page.wait_for_selector("#plot-timeline[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    page.wait_for_selector("#plot-window-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    statuses = page.locator("#window-hours-table tbody tr").evaluate_all(
        "rows => rows.map(r => r.className)"
    )
    assert statuses == ["status-go"] * 3 + ["status-no_go"] * 3  # 10-12Z go, 13-15Z over 20 mph
    assert page.locator("#plot-timeline .bars .point").count() == 6
    assert page.locator("#plot-window-zones .scatterlayer .trace").count() == 1 + 6 + 2
    tablet.screenshot("window-800x1280.png")
    assert tablet.outside_requests() == []
    # the vendored stylesheets carry the ids plotly.js looks for: no <style> injected, so
    # no CSP violation and a clean console
    assert tablet.console_errors == []
