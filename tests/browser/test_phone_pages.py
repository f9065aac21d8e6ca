"""The window, season, calibration and data pack pages on a phone (412 x 915) and on paper
(issue 15), in a real headless chromium against uvicorn (the screens walk's running app):
their tables read as one card a row (no row taller than a card needs), the season's hour
labels do not overlap, and the data pack's links do not print."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest

from app.examples import example_plan
from tests.browser.test_screens import (  # noqa: F401 (fixtures, found by name)
    PLOT_TIMEOUT_MS,
    Site,
    _login,
    _submit,
    _window_hours,
    site,
)

pytestmark = pytest.mark.browser

PHONE = {"width": 412, "height": 915}
TALLEST_ROW_PX = 120  # a card of a few short lines; the unreflowed rows were ~330 px

ROWS = """(ids) => Object.fromEntries(ids.map((id) => {
  const table = document.getElementById(id);
  if (!table) return [id, null];
  const rows = [...table.querySelectorAll('tbody tr')];
  return [id, {
    rows: rows.length,
    tallest: Math.max(0, ...rows.map((r) => r.getBoundingClientRect().height)),
    widest: Math.max(0, ...rows.map((r) => r.getBoundingClientRect().right)),
    headShown: table.tHead ? table.tHead.getBoundingClientRect().height > 0 : false,
  }];
}))"""


@pytest.fixture
def phone(site: Site, browser: Any) -> Iterator[Any]:  # noqa: F811
    context = browser.new_context(viewport=PHONE)
    page = context.new_page()
    _login(page, site.base, lambda *_: None)
    yield page
    context.close()


def _rows(page: Any, ids: list[str]) -> dict[str, Any]:
    found: dict[str, Any] = page.evaluate(ROWS, ids)
    return found


def _reads_as_cards(found: dict[str, Any], tallest: float = TALLEST_ROW_PX) -> None:
    for table, seen in found.items():
        if seen is None:
            continue
        assert seen["rows"] > 0, table
        assert not seen["headShown"], f"{table}: the header row shows on a phone"
        assert seen["tallest"] <= tallest, f"{table}: a row {seen['tallest']:.0f} px tall"
        assert seen["widest"] <= PHONE["width"], f"{table}: a row reaches {seen['widest']} px"


def test_the_calibration_tables_read_as_cards(site: Site, phone: Any) -> None:  # noqa: F811
    phone.goto(f"{site.base}/calibration")
    found = _rows(phone, ["coverage", "fit-factors", "profiles-table", "calibration-flights"])
    assert found["coverage"] is not None and found["calibration-flights"] is not None
    _reads_as_cards({"coverage": found["coverage"], "profiles-table": found["profiles-table"]})
    # A flight's card has six figures, two of them long words; a factor's card its note
    # (a paragraph): they are as tall as their words at the card's full width.
    _reads_as_cards({"calibration-flights": found["calibration-flights"]}, tallest=150)
    _reads_as_cards({"fit-factors": found["fit-factors"]}, tallest=260)


def test_the_data_pack_reads_on_a_phone_and_prints_without_its_links(
    site: Site,  # noqa: F811
    phone: Any,
) -> None:
    phone.goto(f"{site.base}/assessments/{site.assessment_id}/datapack")
    # A zone's card is its size and its meaning in words (a sentence) at the card's width.
    _reads_as_cards(_rows(phone, ["zones"]), tallest=260)
    _reads_as_cards(_rows(phone, ["decisions"]), tallest=180)
    for cell in ("#zones td.size", "#zones td[data-label=Meaning]"):
        box = phone.locator(cell).first.bounding_box()
        assert box and box["width"] > 300, f"{cell} squeezed: {box}"
    assert phone.locator("#datapack-pdf").is_visible()
    phone.emulate_media(media="print")
    for link in ("#datapack-pdf", "a[href$='datapack.json']", "#units-link"):
        assert phone.locator(link).count() == 1, link
        assert not phone.locator(link).is_visible(), f"{link} prints"
    assert phone.locator("h1").is_visible()  # the page itself still prints


def test_the_window_hours_read_as_cards(site: Site, phone: Any) -> None:  # noqa: F811
    plan = example_plan()
    plan["simulation"]["samples"] = 100
    phone.goto(site.base + "/window")
    phone.fill("#window-plan", json.dumps(plan))
    phone.check("input[name=source][value=hours]")
    phone.fill("#window-hours", _window_hours())
    _submit(phone, "#window-form button[type=submit]")
    phone.wait_for_selector("#plot-timeline[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    # An hour's card: its figures, then its findings in words at the card's width.
    _reads_as_cards(_rows(phone, ["window-hours-table"]), tallest=320)
    words = phone.locator("#window-hours-table td.hour-findings").first.bounding_box()
    assert words and words["width"] > 300, f"the findings squeezed: {words}"
    hour = phone.locator("#window-hours-table td.rule time").first.inner_text()
    assert hour == "10:00 UTC"


def test_the_season_hours_do_not_overlap(site: Site, phone: Any) -> None:  # noqa: F811
    phone.goto(f"{site.base}/season/{site.season_job}")
    phone.wait_for_selector("#plot-season-heat[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    boxes = phone.locator("#plot-season-heat .xtick text").evaluate_all(
        "(els) => els.map((e) => { const r = e.getBoundingClientRect();"
        " return [e.textContent, r.left, r.right]; })"
    )
    assert len(boxes) >= 6, boxes
    boxes.sort(key=lambda b: b[1])
    for (a, _, a_right), (b, b_left, _) in zip(boxes, boxes[1:], strict=False):
        assert a_right <= b_left, f"hour labels {a} and {b} overlap"
    _reads_as_cards(_rows(phone, ["season-windows"]))
    start = phone.locator("#season-windows td[data-label='From (UTC)'] time").first
    assert len(start.inner_text()) == 5 and ":" in start.inner_text()  # HH:MM
