"""The form's "Read an OpenRocket file" in a real headless chromium (uvicorn on 127.0.0.1):
choose an .ork, read it, see the fields filled and marked and the notes, then Assess."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.browser.conftest import RecordedPage
from tests.formats.ork_fixtures import Design, ork_bytes

pytestmark = pytest.mark.browser


def test_read_an_openrocket_file_then_assess(
    server: str, desktop: RecordedPage, tmp_path: Path
) -> None:
    path = tmp_path / "K rocket.ork"
    path.write_bytes(ork_bytes(Design()))
    page = desktop.page
    page.goto(server + "/")
    page.fill("#f-site_name", "Typed site")
    page.set_input_files("#f-ork_file", str(path))
    with page.expect_navigation():
        page.click("#read-ork")
    assert page.locator("#f-rocket_name").input_value() == "Test K rocket"
    # 5.5 kg in the US form's mass unit (lb)
    assert page.locator("#f-rocket_mass").input_value() == f"{5.5 / 0.45359237:.3f}"
    assert page.locator("#f-flight_rail_length").input_value() == f"{3.0 / 0.3048:.1f}"
    assert page.locator("#f-site_name").input_value() == "Typed site"
    assert page.locator("#m-rocket_mass").inner_text() == "from the file"
    assert "filled-from-file" in (page.locator("#f-rocket_mass").get_attribute("class") or "")
    assert page.locator("#m-site_name").count() == 0
    notes = page.locator("#ork-notes").inner_text()
    assert "Cd 'auto' read as 0.8" in notes and "K1000-14 (read)" in notes
    desktop.screenshot("form-ork-read-1366x768.png")
    with page.expect_navigation():
        page.locator("button.primary").first.click()
    assert page.locator(".decision").first.is_visible()
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []


def test_a_broken_file_is_marked(server: str, desktop: RecordedPage, tmp_path: Path) -> None:
    path = tmp_path / "broken.ork"
    path.write_bytes(b"PK\x03\x04 not really a zip")
    page = desktop.page
    page.goto(server + "/")
    page.set_input_files("#f-ork_file", str(path))
    with page.expect_navigation():
        page.click("#read-ork")
    field = page.locator("#f-ork_file")
    assert field.get_attribute("aria-invalid") == "true"
    assert "ZIP" in page.locator("#e-ork_file").inner_text()
