"""The zones plot's and the close-up's feature labels as chromium draws them (uvicorn on
127.0.0.1): at a 412 px phone and a 1366 px laptop, on the example site with features
spread around its landing area and on a crowded made-up site (10 houses within 300 m of the
pad), no label's box overlaps another label, the north arrow or the wind column, every
label stays inside the plot area, and the plot area is as large as the placement assumed
(app/plots/labels.PLOT_SIDES_PX). Screenshots go to test-artifacts/labels-*.png."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest

from app.plots.labels import PLOT_SIDES_PX
from tests.browser.conftest import ARTIFACTS, open_page
from tests.browser.test_plots_browser import FEATURES

pytestmark = pytest.mark.browser

PLOT_TIMEOUT_MS = 30_000


def _crowded() -> dict[str, Any]:
    houses = [
        {
            "type": "Feature",
            "properties": {"kind": "dwelling", "name": f"House {k}"},
            "geometry": {
                "type": "Point",
                "coordinates": [
                    round((40.0 + 26.0 * k) * math.sin(math.radians(67.0 * k)), 1),
                    round((40.0 + 26.0 * k) * math.cos(math.radians(67.0 * k)), 1),
                ],
            },
        }
        for k in range(10)
    ]
    others = [
        {
            "type": "Feature",
            "properties": {"kind": "road", "name": "Lane", "class": "minor"},
            "geometry": {"type": "LineString", "coordinates": [[-3000, 180], [3000, 180]]},
        },
        {
            "type": "Feature",
            "properties": {"kind": "parcel", "name": "Launch field", "permission": "granted"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[-150, -150], [150, -150], [150, 150], [-150, 150], [-150, -150]]],
            },
        },
    ]
    return {"type": "FeatureCollection", "frame": "local_m", "features": houses + others}


SITES = {"example": FEATURES, "crowded": _crowded()}

BOXES = """(id) => {
  const el = document.getElementById(id);
  const full = el._fullLayout;
  const notes = full.annotations;
  const box = el.getBoundingClientRect();
  const out = [];
  const add = (name, text, r) => {
    if (r.width > 1 && r.height > 1) {
      out.push({name, text, l: r.left, r: r.right, t: r.top, b: r.bottom});
    }
  };
  el.querySelectorAll('g.annotation').forEach((g) => {
    const note = notes[Number(g.getAttribute('data-index'))];
    const bg = g.querySelector('.annotation-text-g rect.bg');
    if (bg && note.text) add(note.name, note.text, bg.getBoundingClientRect());
    const arrow = g.querySelector('.annotation-arrow-g');
    if (arrow && note.name !== 'feature-label') {
      add(note.name + ' arrow', '', arrow.getBoundingClientRect());
    }
  });
  return {
    boxes: out,
    plot: {
      l: box.left + full.xaxis._offset, r: box.left + full.xaxis._offset + full.xaxis._length,
      t: box.top + full.yaxis._offset, b: box.top + full.yaxis._offset + full.yaxis._length,
    },
    side: Math.min(full.xaxis._length, full.yaxis._length),
  };
}"""


def _overlap(a: dict[str, Any], b: dict[str, Any]) -> bool:
    tol = 0.5
    return (
        a["l"] < b["r"] - tol
        and b["l"] < a["r"] - tol
        and a["t"] < b["b"] - tol
        and b["t"] < a["b"] - tol
    )


@pytest.mark.parametrize("site", sorted(SITES))
@pytest.mark.parametrize(("width", "height"), [(412, 915), (1366, 768)])
def test_the_labels_chromium_draws_do_not_overlap(
    server: str, browser: Any, site: str, width: int, height: int
) -> None:
    context, recorded = open_page(browser, width, height)
    try:
        page = recorded.page
        page.goto(server + "/")
        page.fill("#f-features_geojson", json.dumps(SITES[site]))
        with page.expect_navigation():
            page.locator("button.primary").first.click()
        for plot in ("plot-zones", "plot-landing"):
            page.wait_for_selector(f"#{plot}[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)
        page.wait_for_timeout(400)  # results.js' refit after the first draw
        ARTIFACTS.mkdir(exist_ok=True)
        for plot in ("zones", "landing"):
            page.locator(f"#plot-{plot}").screenshot(
                path=str(ARTIFACTS / f"labels-{site}-{plot}-{width}x{height}.png")
            )
        for plot in ("plot-zones", "plot-landing"):
            drawn = page.evaluate(BOXES, plot)
            # the plot area is as large as the placement assumed
            assert PLOT_SIDES_PX[0] <= drawn["side"] <= PLOT_SIDES_PX[1], (plot, drawn["side"])
            labels = [b for b in drawn["boxes"] if b["name"] == "feature-label"]
            others = [b for b in drawn["boxes"] if b["name"] != "feature-label"]
            assert len(labels) >= 3, (plot, labels)
            clashes = [
                (a["text"], b["text"] or b["name"])
                for i, a in enumerate(labels)
                for b in labels[i + 1 :] + others
                if _overlap(a, b)
            ]
            assert clashes == [], (plot, width, site, clashes)
            p = drawn["plot"]
            outside = [
                a["text"]
                for a in labels
                if a["l"] < p["l"] - 1
                or a["r"] > p["r"] + 1
                or a["t"] < p["t"] - 1
                or a["b"] > p["b"] + 1
            ]
            assert outside == [], (plot, width, site, outside)
    finally:
        context.close()
    assert recorded.outside_requests() == []
    assert recorded.console_errors == []
