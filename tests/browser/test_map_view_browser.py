"""The map page's first view in a real headless chromium (uvicorn on 127.0.0.1, tiles from
an uploaded MBTiles file, every request to 127.0.0.1): at a 412x915 phone and a 1366x768
laptop, every vertex of the zones (the red zone included) projects inside the map's
viewport once the page has loaded, the view is fitted (the red zone fills most of the
map's width or height, not a speck), and the legend sits under the map, not over it.
Screenshots go to test-artifacts/map-view-*.png."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.browser.conftest import RecordedPage, open_page
from tests.browser.test_plots_browser import FEATURES
from tests.browser.test_tiles_browser import PLOT_TIMEOUT_MS, _app, _resources

pytestmark = pytest.mark.browser

PROJECTED = """() => {
  const el = document.getElementById('map-plot');
  const map = el._fullLayout.map._subplot.map;
  const box = map.getContainer().getBoundingClientRect();
  const w = box.width, h = box.height;
  const outside = [];
  const spans = {};
  let vertices = 0;
  for (const t of el.data) {
    const role = t.meta && t.meta.role;
    if (!['zone', 'footprint', 'waiver'].includes(role)) continue;
    const name = role === 'zone' ? t.meta.zone : role;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (let i = 0; i < t.lon.length; i++) {
      if (t.lon[i] === null || t.lat[i] === null) continue;
      const p = map.project([t.lon[i], t.lat[i]]);
      vertices += 1;
      x0 = Math.min(x0, p.x); x1 = Math.max(x1, p.x);
      y0 = Math.min(y0, p.y); y1 = Math.max(y1, p.y);
      if (p.x < 0 || p.x > w || p.y < 0 || p.y > h) outside.push([name, p.x, p.y]);
    }
    spans[name] = [x1 - x0, y1 - y0];
  }
  const legend = el.querySelector('.legend');
  return {
    w, h, vertices, spans, outside: outside.slice(0, 5), zoom: map.getZoom(),
    mapBottom: box.bottom,
    legendTop: legend ? legend.getBoundingClientRect().top : null,
  };
}"""


def _open_map(context: Any, page: Any, base: str, features: bool) -> Any:
    """From the plan form (the example at a site's coordinates, with the browser tests'
    named features or none) to the map tab."""
    page.goto(f"{base}/")
    page.fill("#f-site_lat", "51.45")
    page.fill("#f-site_lon", "-2.58")
    if features:
        page.fill("#f-features_geojson", json.dumps(FEATURES))
    with page.expect_navigation():
        page.locator("button.primary").first.click()
    page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    with context.expect_page() as opened:
        page.locator(".map-controls button").click()
    return opened.value


@pytest.mark.parametrize("features", [False, True], ids=["no-features", "features"])
@pytest.mark.parametrize(("width", "height"), [(412, 915), (1366, 768)])
def test_the_first_view_shows_every_zone_whole(
    browser: Any, tmp_path: Path, width: int, height: int, features: bool
) -> None:
    from tests.launchday.mbtiles_fixture import write_mbtiles

    with _app(tmp_path) as base:
        source = tmp_path / "site.mbtiles"
        write_mbtiles(source, -2.85, 51.3, -2.3, 51.6, range(0, 12))
        files = {"file": ("site.mbtiles", source.read_bytes(), "application/octet-stream")}
        assert httpx.post(f"{base}/api/v1/tiles", files=files, timeout=30).status_code == 201
        context, recorded = open_page(browser, width, height)
        try:
            map_page = _open_map(context, recorded.page, base, features)
            mapped = RecordedPage(map_page)
            # With features (their names a text trace) the map is drawn too: it once fell
            # back to the local plot (the names' text offset was NaN).
            map_page.wait_for_selector("#map-plot[data-view]", timeout=PLOT_TIMEOUT_MS)
            assert map_page.locator("#map-plot").get_attribute("data-view") == "offline-map", (
                mapped.console_errors
            )
            map_page.wait_for_timeout(800)
            seen = map_page.evaluate(PROJECTED)
            mapped.screenshot(f"map-view-{'features-' if features else ''}{width}x{height}.png")
            assert seen["vertices"] > 200 and "red" in seen["spans"], seen
            assert seen["outside"] == [], seen
            # fitted: the red zone (the largest) fills most of the map one way
            red_w, red_h = seen["spans"]["red"]
            assert max(red_w / seen["w"], red_h / seen["h"]) > 0.75, seen
            # the legend under the map
            assert seen["legendTop"] is not None and seen["legendTop"] >= seen["mapBottom"] - 1
            assert [u for u in _resources(map_page) if not u.startswith("http://127.0.0.1:")] == []
            assert recorded.outside_requests() == [] and mapped.outside_requests() == []
            assert mapped.console_errors == []
        finally:
            context.close()
