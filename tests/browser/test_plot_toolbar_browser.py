"""The plots' toolbars in a real headless chromium (uvicorn on 127.0.0.1), at a 412 px
phone: no "Share chart" button on any plot, only download, zoom, pan and reset, and none
of them in the keyboard's tab order, so "Zones on the offline map" under the zones plots
is a few tabs from the top of the results page, not ~54 (issue 15 point 5)."""

from __future__ import annotations

from typing import Any

import pytest

from tests.browser.conftest import ARTIFACTS, open_page
from tests.browser.test_pages_browser import blank_tile_png

pytestmark = pytest.mark.browser

PLOT_TIMEOUT_MS = 30_000
TOOLBARS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).map(el => ({
  id: el.id,
  buttons: Array.from(el.querySelectorAll('.modebar-btn')).map(b => ({
    title: b.getAttribute('data-title') || '',
    tabbable: b.tabIndex >= 0,
  })),
}))"""
# The map button under the zones plots ("Zones on the offline map" with offline tiles,
# "Load map tiles (needs internet)" without).
FOCUSED = """() => {
  const el = document.activeElement;
  return !!(el && el.matches('.map-controls button'));
}"""
KEPT = {"Download plot as a PNG", "Zoom", "Pan", "Reset axes"}
# The tile map has no zoom box: its zoom buttons and its own reset instead.
MAP_KEPT = {"Zoom in", "Zoom out", "Reset view"}


def _tabs_to_the_map_button(page: Any, limit: int) -> int | None:
    """How many Tab presses from the top of the page focus the map button."""
    page.evaluate("() => { document.activeElement && document.activeElement.blur(); }")
    page.evaluate("() => window.scrollTo(0, 0)")
    for count in range(1, limit + 1):
        page.keyboard.press("Tab")
        if page.evaluate(FOCUSED):
            return count
    return None


def test_the_toolbars_share_nothing_and_stay_out_of_the_tab_order(
    server: str, browser: Any
) -> None:
    context, recorded = open_page(browser, 412, 915)
    try:
        page = recorded.page
        page.goto(server + "/")
        page.fill("#f-site_lat", "51.45")  # a site with coordinates has the map button
        page.fill("#f-site_lon", "-2.58")
        with page.expect_navigation():
            page.locator("button.primary").first.click()
        plots = page.locator("[data-figure]")
        for k in range(plots.count()):
            plots.nth(k).wait_for(state="attached")
        page.wait_for_function(
            "() => Array.from(document.querySelectorAll('[data-figure]'))"
            ".every(el => el.getAttribute('data-rendered') === 'true')",
            timeout=PLOT_TIMEOUT_MS,
        )
        toolbars = page.evaluate(TOOLBARS)
        assert len(toolbars) >= 4, toolbars
        for toolbar in toolbars:
            titles = {b["title"] for b in toolbar["buttons"]}
            # the toolbar is there for the mouse, with only what an RSO uses
            assert titles, toolbar
            assert titles <= KEPT, toolbar
            assert not any("share" in t.lower() or "cloud" in t.lower() for t in titles)
            assert not any(b["tabbable"] for b in toolbar["buttons"]), toolbar
        tabs = _tabs_to_the_map_button(page, 120)
        # the menu, the page's buttons and links above the plots: no toolbar stop
        assert tabs is not None and tabs <= 25, tabs
        # a redraw (a new window width) rebuilds no tab stop
        page.set_viewport_size({"width": 700, "height": 915})
        page.wait_for_timeout(600)
        assert not any(b["tabbable"] for t in page.evaluate(TOOLBARS) for b in t["buttons"])
    finally:
        context.close()
    assert recorded.outside_requests() == []
    assert recorded.console_errors == []


def test_the_tile_maps_toolbar_shares_nothing_and_stays_out_of_the_tab_order(
    server: str, browser: Any
) -> None:
    context, recorded = open_page(browser, 412, 915)
    try:
        page = recorded.page
        tile = blank_tile_png()
        page.context.route(
            "https://tile.openstreetmap.org/**",
            lambda route: route.fulfill(status=200, content_type="image/png", body=tile),
        )
        page.goto(server + "/")
        page.fill("#f-site_lat", "51.45")
        page.fill("#f-site_lon", "-2.58")
        with page.expect_navigation():
            page.locator("button.primary").first.click()
        with page.context.expect_page() as opened:
            page.locator(".map-controls button").click()
        map_page = opened.value
        map_page.wait_for_selector("#map-plot[data-view=map]", timeout=PLOT_TIMEOUT_MS)
        (toolbar,) = map_page.evaluate(TOOLBARS)
        titles = {b["title"] for b in toolbar["buttons"]}
        assert titles <= KEPT | MAP_KEPT and "Download plot as a PNG" in titles, titles
        assert not any(b["tabbable"] for b in toolbar["buttons"]), toolbar
    finally:
        context.close()


WIND = """(id) => {
  const el = document.getElementById(id);
  const full = el._fullLayout;
  const box = el.getBoundingClientRect();
  const rect = (r) => ({top: r.top, bottom: r.bottom, left: r.left, right: r.right});
  const wind = [];
  full.annotations.forEach((note, i) => {
    if (!(note.name || '').startsWith('wind-')) return;
    const node = el.querySelector(`.annotation[data-index="${i}"]`);
    if (node) wind.push(Object.assign({name: note.name}, rect(node.getBoundingClientRect())));
  });
  const xtitle = el.querySelector('.g-xtitle text');
  const legend = el.querySelector('.legend');
  return {
    wind,
    plotBottom: box.top + full._size.t + full._size.h,
    xTitleBottom: xtitle ? xtitle.getBoundingClientRect().bottom : null,
    xTicks: Array.from(el.querySelectorAll('.xtick text'))
      .map(t => rect(t.getBoundingClientRect())),
    legendTop: legend ? legend.getBoundingClientRect().top : null,
    left: box.left, right: box.right,
  };
}"""


@pytest.mark.parametrize(("width", "height"), [(412, 915), (1366, 768)])
def test_the_wind_column_sits_under_the_zones_plot_clear_of_its_axis_and_legend(
    server: str, browser: Any, width: int, height: int
) -> None:
    context, recorded = open_page(browser, width, height)
    try:
        page = recorded.page
        page.goto(server + "/")
        with page.expect_navigation():
            page.locator("button.primary").first.click()
        page.wait_for_selector("#plot-zones[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
        page.wait_for_timeout(300)  # the refit after the first draw
        g = page.evaluate(WIND, "plot-zones")
        # the refit settles (each redraw refits: a move that grew the margin again would not)
        tall = "() => document.getElementById('plot-zones')._fullLayout.height"
        first = page.evaluate(tall)
        page.wait_for_timeout(800)
        assert page.evaluate(tall) == first
        page.locator("#plot-zones").screenshot(
            path=str(ARTIFACTS / f"plots-zones-wind-{width}x{height}.png")
        )
        labels = [w for w in g["wind"] if w["name"] == "wind-label"]
        assert len(labels) >= 3, g["wind"]
        for w in g["wind"]:
            # under the plot area (so clear of the zones' circles), the axis' ticks and title
            assert w["top"] >= g["plotBottom"] - 0.5, (w, g)
            assert g["xTitleBottom"] is not None and w["top"] >= g["xTitleBottom"] - 1, (w, g)
            for tick in g["xTicks"]:
                apart = w["bottom"] <= tick["top"] or w["top"] >= tick["bottom"]
                assert apart or w["right"] <= tick["left"] or w["left"] >= tick["right"]
            # above the legend and inside the figure's width
            assert g["legendTop"] is not None and w["bottom"] <= g["legendTop"] + 1, (w, g)
            assert g["left"] - 0.5 <= w["left"] and w["right"] <= g["right"] + 0.5, (w, g)
    finally:
        context.close()
    assert recorded.console_errors == []
