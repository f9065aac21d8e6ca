"""The pages in a real headless chromium, against the app served by uvicorn on 127.0.0.1.

Screenshots go to test-artifacts/ (1366x768 laptop, 800x1280 ten-inch tablet).
"""

from __future__ import annotations

import json
import struct
import zlib
from typing import Any

import pytest

from tests.browser.conftest import RecordedPage

pytestmark = pytest.mark.browser

PLOT_TIMEOUT_MS = 30_000


def blank_tile_png(size: int = 256) -> bytes:
    """A plain 256 x 256 PNG, as a tile server would send (MapLibre wants the tile size)."""
    row = b"\x00" + b"\xdd\xe6\xd0" * size

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    header = struct.pack(">IIBBBBB", size, size, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(row * size))
        + chunk(b"IEND", b"")
    )


def _submit(page: Any) -> None:
    with page.expect_navigation():
        page.locator("button.primary").first.click()


def _roles(page: Any, element_id: str) -> list[str]:
    roles: list[str] = page.evaluate(
        "(id) => document.getElementById(id).data.map((t) => (t.meta || {}).role)", element_id
    )
    return roles


def test_change_the_wind_submit_and_see_the_decision_and_zones(
    server: str, desktop: RecordedPage
) -> None:
    page = desktop.page
    page.goto(server + "/")
    desktop.screenshot("form-1366x768.png")
    # change the wind: the top level to 40 kt, and a new 30,000 ft level through the JS row
    page.fill("#f-wind_speed_0", "40")
    page.click("#add-wind-row")
    new_row = page.locator("#wind-rows tr").last
    new_row.locator("input[name^=wind_altitude_]").fill("30000")
    new_row.locator("input[name^=wind_direction_]").fill("45")
    new_row.locator("input[name^=wind_speed_]").fill("45")
    # the unit choice relabels the column; back to kt before submitting
    page.select_option("#f-wind_speed_unit", "ms")
    assert page.locator("th .js-speed-unit").inner_text() == "(m/s)"
    page.select_option("#f-wind_speed_unit", "kt")
    assert page.locator("th .js-speed-unit").inner_text() == "(kt)"
    # a row can be removed: add a spare one and take it away again
    rows = page.locator("#wind-rows tr").count()
    page.click("#add-wind-row")
    page.locator("#wind-rows tr").last.locator(".js-remove-row").click()
    assert page.locator("#wind-rows tr").count() == rows
    _submit(page)

    page.wait_for_selector("#plot-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    decision = page.locator("#decision-status")
    assert decision.is_visible()
    assert decision.inner_text().strip() in {"GO", "NO GO", "RSO JUDGEMENT", "NO DECISION"}
    roles = _roles(page, "plot-zones")
    assert {"landing", "mean_landing", "site"} <= set(roles)
    # the zone traces are drawn as SVG, not just handed to plotly
    drawn = page.locator("#plot-zones .scatterlayer .trace").count()
    assert drawn == len(roles)
    assert page.locator("#plot-zones .scatterlayer .trace .point").count() >= 200
    levels = page.locator("table.wind-levels").inner_text()
    assert "30,000" in levels and "40" in levels
    for name in ("wind_speed", "wind_heading", "descent_time", "descent_speed"):
        page.wait_for_selector(f"#plot-{name}[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    desktop.screenshot("results-1366x768.png")
    assert desktop.outside_requests() == []
    # nothing refused by the Content-Security-Policy, no script error
    assert desktop.console_errors == []


def test_a_bad_value_is_marked_and_kept(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.goto(server + "/")
    page.fill("#f-rocket_mass", "eight")
    page.fill("#f-site_name", "Typed field name")
    _submit(page)
    mass = page.locator("#f-rocket_mass")
    assert mass.get_attribute("aria-invalid") == "true"
    assert mass.input_value() == "eight"
    assert "not a number" in page.locator("#e-rocket_mass").inner_text()
    assert page.locator("#f-site_name").input_value() == "Typed field name"
    assert page.locator("#error-summary").is_visible()
    # the summary links to the field
    page.locator("#error-summary a[href='#f-rocket_mass']").click()
    desktop.screenshot("form-bad-value-1366x768.png")
    assert desktop.outside_requests() == []


def test_tablet_width_form_and_results(server: str, tablet: RecordedPage) -> None:
    page = tablet.page
    page.goto(server + "/")
    tablet.screenshot("form-800x1280.png")
    no_overflow = "document.documentElement.scrollWidth <= window.innerWidth"
    assert page.evaluate(no_overflow), "the form scrolls sideways on a tablet"
    _submit(page)
    page.wait_for_selector("#plot-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    assert page.evaluate(no_overflow), "the results scroll sideways on a tablet"
    tablet.screenshot("results-800x1280.png")
    assert tablet.outside_requests() == []


def _results_with_coordinates(page: Any, server: str) -> None:
    page.goto(server + "/")
    page.fill("#f-site_lat", "51.45")
    page.fill("#f-site_lon", "-2.58")
    _submit(page)
    page.wait_for_selector("#plot-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)


def test_map_view_falls_back_to_the_local_plot_without_tiles(
    server: str, desktop: RecordedPage
) -> None:
    page = desktop.page
    # no internet: every request to the tile host fails
    page.context.route("https://tile.openstreetmap.org/**", lambda route: route.abort())
    _results_with_coordinates(page, server)
    assert desktop.outside_requests() == [], "the results page itself reached out"
    with page.context.expect_page() as opened:
        page.get_by_role("button", name="Load map tiles (needs internet)").click()
    map_page = opened.value
    map_page.wait_for_selector("#map-plot[data-view=local]", timeout=PLOT_TIMEOUT_MS)
    assert "could not be loaded" in map_page.locator("#map-status").inner_text()
    map_page.wait_for_selector("#map-plot .scatterlayer .trace", timeout=PLOT_TIMEOUT_MS)
    RecordedPage(map_page).screenshot("map-fallback-1366x768.png")


def test_map_view_draws_the_tile_map_when_tiles_load(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    tile_requests: list[str] = []
    tile = blank_tile_png()

    def fake_tile(route: Any) -> None:
        tile_requests.append(route.request.url)
        route.fulfill(status=200, content_type="image/png", body=tile)

    page.context.route("https://tile.openstreetmap.org/**", fake_tile)
    _results_with_coordinates(page, server)
    with page.context.expect_page() as opened:
        page.get_by_role("button", name="Load map tiles (needs internet)").click()
    map_page = opened.value
    map_page.wait_for_selector("#map-plot[data-view]", timeout=PLOT_TIMEOUT_MS)
    view = map_page.locator("#map-plot").get_attribute("data-view")
    assert view == "map", map_page.locator("#map-status").inner_text()
    assert tile_requests, "the map page asked for tiles"
    RecordedPage(map_page).screenshot("map-tiles-1366x768.png")


def test_results_print_as_an_a4_data_pack(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.goto(server + "/")
    _submit(page)
    page.wait_for_selector("#plot-landing[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    page.emulate_media(media="print")
    page.evaluate("window.dispatchEvent(new Event('beforeprint'))")
    page.wait_for_timeout(500)
    assert not page.locator(".actions").first.is_visible()  # no buttons on paper
    assert page.locator("#decision").is_visible()
    assert "seed 1" in page.locator(".provenance").inner_text()
    width = page.evaluate("document.querySelector('#plot-zones .main-svg').getAttribute('width')")
    assert int(float(width)) == 675  # redrawn at the print width, not the screen's
    pdf = desktop.screenshot("results-print-1366x768.png").with_suffix(".pdf")
    page.pdf(path=str(pdf), format="A4", print_background=True)
    assert pdf.stat().st_size > 20_000
    assert desktop.outside_requests() == []


def test_a_house_in_the_green_zone_is_no_go_and_drawn(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.goto(server + "/")
    # the example lands about 1.3 km west and 0.75 km south of the site
    features = {
        "type": "FeatureCollection",
        "frame": "local_m",
        "features": [
            {
                "type": "Feature",
                "properties": {"kind": "dwelling", "name": "Hill Farm"},
                "geometry": {"type": "Point", "coordinates": [-1300, -750]},
            }
        ],
    }
    page.fill("#f-features_geojson", json.dumps(features))
    _submit(page)
    page.wait_for_selector("#plot-landing[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
    assert page.locator("#decision-status").inner_text().strip() == "NO GO"
    assert "Hill Farm" in page.locator("#decision").inner_text()
    assert "feature" in _roles(page, "plot-landing")
    # drawn: one SVG trace per data trace, the house among them
    assert page.locator("#plot-landing .scatterlayer .trace").count() == len(
        _roles(page, "plot-landing")
    )
    desktop.screenshot("results-no-go-1366x768.png")
    assert desktop.outside_requests() == []
    assert desktop.console_errors == []
