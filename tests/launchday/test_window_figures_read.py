"""The launch window's two figures read on a phone (issue 15, the walk at 412 px): the
legend under the axis title, no "share to the cloud" button, and a calm day's mean landing
points (the same wind every hour, so one spot) labelled once with all their hours."""

from __future__ import annotations

from fastapi.testclient import TestClient

from app.web.wind_pages import LEGEND_MARGIN_PX, hour_labels
from tests.launchday.test_figure_units import _figures, _window_form


def test_hours_on_one_spot_are_labelled_once() -> None:
    same = [(100.0, 200.0), (100.2, 200.1), (100.0, 199.9)]
    assert hour_labels(same, ["10", "11", "12"]) == ["10, 11, 12", "", ""]


def test_hours_apart_keep_their_own_labels() -> None:
    apart = [(0.0, 0.0), (500.0, 0.0), (1000.0, 0.0), (1000.5, 0.0)]
    # 1 % of the day's 1,000 m spread is 10 m: the last two share a label
    assert hour_labels(apart, ["09", "10", "11", "12"]) == ["09", "10", "11, 12", ""]
    assert hour_labels([], []) == []


def test_the_window_figures_keep_their_legends_off_the_axes(app_client: TestClient) -> None:
    page = app_client.post("/window", data=_window_form(app_client))
    assert page.status_code == 200, page.text[:500]
    figures = _figures(page.text)
    for name in ("timeline", "window_zones"):
        layout, config = figures[name]["layout"], figures[name]["config"]
        assert layout["legend"]["yref"] == "container" and layout["legend"]["y"] == 0, name
        assert layout["margin"]["b"] >= LEGEND_MARGIN_PX, name
        assert config["showSendToCloud"] is False, name
        assert "sendChartToCloud" in config["modeBarButtonsToRemove"], name
    # the example's two hours fly the same wind: one spot, one label
    landing = next(
        t for t in figures["window_zones"]["data"] if t.get("name", "").startswith("mean")
    )
    assert [t for t in landing["text"] if t] == ["10, 11"], landing["text"]
