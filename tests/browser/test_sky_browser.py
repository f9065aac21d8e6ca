"""The waiver and sky section of the form in a real chromium (issue 19): open it, type a
waiver circle and paste a METAR, assess, see the sky panel, the findings and the dashed
waiver circle drawn on the zones plot."""

from __future__ import annotations

from typing import Any

import pytest

from tests.browser.conftest import RecordedPage

pytestmark = pytest.mark.browser
PLOT_TIMEOUT_MS = 30_000


def _roles(page: Any, element_id: str) -> list[str]:
    roles: list[str] = page.evaluate(
        "(id) => document.getElementById(id).data.map((t) => (t.meta || {}).role)", element_id
    )
    return roles


def test_paste_a_metar_and_a_waiver_and_see_them_on_the_results(
    server: str, desktop: RecordedPage
) -> None:
    page = desktop.page
    page.goto(server + "/")
    page.fill("#f-site_lat", "51.45")
    page.fill("#f-site_lon", "-2.58")
    page.fill("#f-flight_launch_time", "2026-06-13T11:00")
    page.locator("#sky > summary").click()
    page.fill("#f-waiver_reference", "WSA 26-01")
    page.fill("#f-waiver_radius", "6")
    page.fill("#f-weather_metar", "KXYZ 131053Z 27012G22KT 10SM SCT008 18/10 A3001")
    with page.expect_navigation():
        page.locator("button.primary").first.click()
    page.wait_for_selector("#plot-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    assert page.locator("#decision-status").inner_text() == "NO GO"
    panel = page.locator("#sky-panel").inner_text()
    assert "METAR KXYZ 2026-06-13 10:53Z" in panel and "WSA 26-01" in panel
    findings = page.locator("#decision .finding").all_inner_texts()
    assert any("no launch into cloud" in f for f in findings)
    # In the page's units (US by default): 22 kt is 11.3 m/s, 25.3 mph.
    assert any("gust 25.3 mph" in f for f in findings)
    assert "waiver" in _roles(page, "plot-zones")
    desktop.screenshot("results-sky-1366x768.png")
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []
