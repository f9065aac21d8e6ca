"""Every figure's toolbar (Plotly's mode bar): no "Share chart" button, which would upload
the RSO's site to Plotly's cloud, and only the buttons an RSO uses (issue 15 point 5)."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

from app.plots import calibration
from app.plots.base import CONFIG, TOOLBAR_REMOVED
from app.web.season_page import heatmap_figure, landings_figure
from tests.web.test_pages import example_form, figures_of


def _no_share(name: str, config: dict[str, Any]) -> None:
    assert config.get("showSendToCloud") is False, name
    assert "sendChartToCloud" in config["modeBarButtonsToRemove"], name
    assert config.get("displaylogo") is False, name


def test_no_figure_of_the_results_page_offers_to_share_the_chart(client: TestClient) -> None:
    page = client.post("/assess", data=example_form())
    assert page.status_code == 200
    figures = figures_of(page.text)
    assert {"zones", "landing", "wind_speed", "range"} <= set(figures)
    for name, fig in figures.items():
        _no_share(name, fig["config"])


def test_no_season_or_calibration_figure_offers_to_share_the_chart() -> None:
    _no_share("season heatmap", heatmap_figure({"months": []})["config"])
    _no_share("season landings", landings_figure({"months": []}, [])["config"])
    # The calibration figures hand over the shared config (built from a typed answer
    # elsewhere: tests/web's calibration page tests).
    assert calibration.CONFIG is CONFIG
    _no_share("base", CONFIG)


def test_the_toolbar_keeps_download_zoom_pan_and_reset_only() -> None:
    kept = {"toImage", "zoom2d", "pan2d", "resetScale2d", "zoomInMap", "zoomOutMap"}
    assert not kept & set(TOOLBAR_REMOVED)
    assert {"select2d", "lasso2d", "zoomIn2d", "zoomOut2d", "autoScale2d"} <= set(TOOLBAR_REMOVED)
