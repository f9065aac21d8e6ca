"""The saved-plan pages in a real headless chromium against uvicorn on 127.0.0.1: assess a
saved plan with the day's wind, read its data pack, record a go and then a superseding
no-go. Screenshots go to test-artifacts/."""

from __future__ import annotations

import json
from typing import Any

import httpx
import pytest

from app.examples import example_plan
from tests.browser.conftest import RecordedPage
from tests.store.conftest import DAY_WIND

pytestmark = pytest.mark.browser


def test_assess_read_the_data_pack_and_sign_off(server: str, desktop: RecordedPage) -> None:
    pytest.importorskip("app.services.assess")
    plan = example_plan()
    plan["site"].update(lat=51.45, lon=-2.58)
    r = httpx.post(f"{server}/api/v1/plans?name=Browser+flight", json=plan, timeout=30)
    assert r.status_code == 201
    plan_id = r.json()["id"]
    page = desktop.page

    page.goto(f"{server}/plans")
    page.click("text=Browser flight")
    assert page.url.endswith(f"/plans/{plan_id}")
    page.fill("#wind-text", json.dumps(DAY_WIND))
    page.fill("#launch-time", "2026-06-13T11:00")
    with page.expect_navigation():
        page.click("text=Run the assessment")
    assert page.locator("table tr[id^=assessment-]").count() == 1
    desktop.screenshot("plan-assessed-1366x768.png")

    with page.expect_navigation():
        page.locator("table tr[id^=assessment-] a").first.click()
    assert "/datapack" in page.url
    assert page.locator("#figures").inner_text().count("test F214 of the day") == 1
    assert page.locator("#zones tbody tr").count() == 4
    page.emulate_media(media="print")
    desktop.screenshot("datapack-print.png")
    page.emulate_media(media="screen")

    page.goto(f"{server}/plans/{plan_id}")
    page.check("input[name=status][value=go]")
    page.fill("#d-name", "A. Officer")
    page.fill("#d-note", "winds within limits")
    with page.expect_navigation():
        page.click("text=Record the decision")
    assert "GO" in page.locator("#current .status").inner_text()

    page.check("input[name=status][value=no_go]")
    page.fill("#d-name", "A. Officer")
    page.fill("#d-note", "gusts over 20 mph")
    with page.expect_navigation():
        page.click("text=Record the decision")
    assert page.locator("#current .status").inner_text().strip() == "NO GO"
    assert page.locator("tr.superseded").count() == 1
    desktop.screenshot("plan-decisions-1366x768.png")

    record: Any = httpx.get(f"{server}/api/v1/plans/{plan_id}/record", timeout=10).json()
    assert [d["status"] for d in record["decisions"]] == ["go", "no_go"]
    assert record["decisions"][1]["supersedes"] == record["decisions"][0]["id"]
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []
