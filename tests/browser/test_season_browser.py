"""The season pages in headless chromium: start a run, watch the progress bar, see the
heat map and the landing clouds drawn; a reload mid-run shows the same job."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.formats.archive import write_jsonl
from tests.browser.conftest import RecordedPage
from tests.services.season_fixtures import plan, seasonal_archive

pytestmark = pytest.mark.browser


def test_a_season_run_from_the_page(server: str, desktop: RecordedPage, tmp_path: Path) -> None:
    archive = tmp_path / "hours.jsonl"
    archive.write_text(write_jsonl(seasonal_archive(days=12, hours_per_day=(9, 13, 17))))
    page = desktop.page
    page.goto(server + "/season")
    page.fill("#season-plan", plan(samples=20).model_dump_json())
    page.set_input_files("#season-archive", str(archive))
    page.fill("#season-tz", "Europe/London")
    page.click("button[type=submit]")
    page.wait_for_url("**/season/*")
    assert page.locator("#season-progress").count() == 1
    page.reload()  # the job is in SQLite: the page comes back with it
    assert page.locator("#season-job").get_attribute("data-job-id")
    # job_progress.js reloads the page when the job ends; the plots are then drawn
    page.wait_for_selector("#plot-season-heat[data-rendered=true]", timeout=240_000)
    page.wait_for_selector("#plot-season-landings[data-rendered=true]", timeout=30_000)
    assert page.locator("#plot-season-heat-local").count() == 1
    assert int(page.locator("#season-progress").get_attribute("value") or 0) == 36
    assert page.locator("#season-windows tbody tr").count() >= 1
    assert not desktop.console_errors
    assert not desktop.outside_requests()
    desktop.screenshot("season.png")
