"""The map's first view (app/plots/mapview.py): the bounds it fits are those of the zones,
the failure footprints and the waiver circle (not the scatter or the features), and the zoom
that fits a box follows the web map's 512 px world (static/map.js does the same sum on the
map's real size; tests/browser/test_map_view_browser.py checks it in chromium)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app import plots
from app.examples import example_plan
from app.physics.projection import SiteProjection
from app.plots.mapview import FIT_MARGIN, fit_bounds, zoom_to_fit
from app.schemas.plan import Plan
from app.services import assess as assess_service


def test_the_fit_is_the_union_of_zones_footprints_and_waiver() -> None:
    traces = [
        {"meta": {"role": "zone"}, "lon": [0.0, 1.0, None], "lat": [50.0, 51.0, None]},
        {"meta": {"role": "footprint"}, "lon": [0.2, 1.5], "lat": [49.5, 50.2]},
        {"meta": {"role": "waiver"}, "lon": [-2.0, 0.5], "lat": [50.5, 52.0]},
        {"meta": {"role": "landing"}, "lon": [5.0], "lat": [60.0]},
        {"meta": {"role": "feature"}, "lon": [-9.0], "lat": [40.0]},
    ]
    assert fit_bounds(traces) == (-2.0, 49.5, 1.5, 52.0)


@pytest.mark.parametrize("zoom", [1, 4, 10, 15])
def test_a_box_of_one_tile_fits_at_its_zoom(zoom: int) -> None:
    # a box 360 / 2**zoom degrees wide on the equator, very flat: 512 px wide at that zoom
    west, east = 10.0, 10.0 + 360.0 / 2**zoom
    bounds = (west, -1e-6, east, 1e-6)
    assert zoom_to_fit(bounds, 512.0, 512.0, margin=0.0) == pytest.approx(zoom, abs=1e-9)
    # twice the width on the screen: one zoom level closer; the margin costs its share
    assert zoom_to_fit(bounds, 1024.0, 512.0, margin=0.0) == pytest.approx(zoom + 1)
    with_margin = zoom_to_fit(bounds, 512.0, 512.0, margin=0.1)
    assert with_margin == pytest.approx(zoom + math.log2(0.8))


def test_the_map_figure_fits_the_red_zone() -> None:
    plan = example_plan()
    answer = assess_service.run(Plan.model_validate(plan))
    proj = SiteProjection(51.45, -2.58)
    fig = plots.map_figure(answer, 51.45, -2.58, proj.to_lonlat)
    west, south, east, north = fig["layout"]["meta"]["fit"]
    [red] = [t for t in fig["data"] if t["meta"].get("zone") == "red"]
    lon, lat = np.array(red["lon"], dtype=float), np.array(red["lat"], dtype=float)
    assert west <= np.nanmin(lon) and np.nanmax(lon) <= east
    assert south <= np.nanmin(lat) and np.nanmax(lat) <= north
    # the red zone is the largest: it sets the box
    assert (west, east) == pytest.approx((np.nanmin(lon), np.nanmax(lon)), abs=1e-6)
    assert fig["layout"]["meta"]["fit_margin"] == FIT_MARGIN
    # the default view (before map.js fits it to the screen) is that box's centre
    centre = fig["layout"]["map"]["center"]
    assert centre == {"lat": (south + north) / 2, "lon": (west + east) / 2}
    assert fig["layout"]["legend"]["yref"] == "container"  # under the map, not over it
