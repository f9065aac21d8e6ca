"""The footer's unit switch on a page that answers a POST (issue 15 point 4), in a real
headless chromium against uvicorn on 127.0.0.1: the results page of the form's plan, then
the footer's button pressed, then back. Every number of the page with a unit is the other
system's afterwards, the same quantity one by one (the page's text and its plots' axes),
and the switch is kept by the browser. Screenshots go to test-artifacts/ (repost-*)."""

from __future__ import annotations

from typing import Any

import pytest

from tests.browser.conftest import RecordedPage
from tests.browser.test_launchday_browser import PLOT_TIMEOUT_MS, _submit
from tests.launchday.test_figure_units import _same_quantities

pytestmark = pytest.mark.browser


def _text(page: Any) -> str:
    """The main content as read (without the plan's JSON) and the footer."""
    text: str = page.evaluate(
        "() => { const m = document.querySelector('main').cloneNode(true);"
        " m.querySelectorAll('pre, textarea, script, details').forEach(e => e.remove());"
        " return m.innerText; }"
    )
    return text


def _axis_titles(page: Any) -> list[str]:
    titles: list[str] = page.evaluate(
        "() => Array.from(document.querySelectorAll('.plot .g-xtitle, .plot .g-ytitle'))"
        ".map(e => e.textContent)"
    )
    return titles


def test_the_results_footer_switch_changes_every_number(server: str, desktop: RecordedPage) -> None:
    page = desktop.page
    page.context.clear_cookies()
    page.goto(f"{server}/")
    _submit(page, "button.primary")
    page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    footer = page.locator("footer")
    assert "numbers in US" in footer.inner_text()
    assert page.locator("#units-link").count() == 0  # a link cannot post the plan again
    us_text, us_axes = _text(page), _axis_titles(page)
    assert any("(mi)" in t or " mi" in t for t in us_axes), us_axes
    with page.expect_navigation():
        page.locator("#units-repost-button").click()
    page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    assert "numbers in metric" in page.locator("footer").inner_text()
    metric_text, metric_axes = _text(page), _axis_titles(page)
    count = _same_quantities(us_text, metric_text, "metric")
    assert count > 20, count
    assert not any(" mi" in t or "(mi)" in t or "(ft" in t for t in metric_axes), metric_axes
    assert any("km" in t for t in metric_axes), metric_axes
    desktop.screenshot("repost-results-metric-1366x768.png")
    # The browser keeps the choice: the next page it opens is metric too.
    page.goto(f"{server}/window")
    assert "numbers in metric" in page.locator("footer").inner_text()
    # And back: the switch on a metric results page returns every number to US.
    page.goto(f"{server}/")
    _submit(page, "button.primary")
    page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    # (the form was shown in metric this time, its example rounded to the metric inputs'
    # steps, so this run's numbers are its own: compare the switch against them)
    metric_again = _text(page)
    with page.expect_navigation():
        page.locator("#units-repost-button").click()
    page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    assert _same_quantities(metric_again, _text(page), "us") == count
    page.context.clear_cookies()


def test_the_window_footer_switch_redraws_the_figures(server: str, desktop: RecordedPage) -> None:
    import json

    from app.examples import example_plan

    plan = example_plan()
    plan["simulation"]["samples"] = 100
    hours = [{"time": f"2026-06-13T{h:02d}:00:00Z", "wind": plan["wind"]} for h in (10, 11)]
    page = desktop.page
    page.context.clear_cookies()
    page.goto(f"{server}/window")
    page.fill("#window-plan", json.dumps(plan))
    page.check("input[name=source][value=hours]")
    page.fill("#window-hours", json.dumps({"hours": hours}))
    _submit(page, "#window-form button.primary")
    page.wait_for_selector("#plot-window-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    us_text, us_axes = _text(page), _axis_titles(page)
    assert "surface wind (mph)" in us_axes and "mi east" in us_axes, us_axes
    with page.expect_navigation():
        page.locator("#units-repost-button").click()
    page.wait_for_selector("#plot-window-zones .main-svg", timeout=PLOT_TIMEOUT_MS)
    metric_axes = _axis_titles(page)
    assert "surface wind (m/s)" in metric_axes and "km east" in metric_axes, metric_axes
    assert _same_quantities(us_text, _text(page), "metric") >= 4
    desktop.screenshot("repost-window-metric-1366x768.png")
    page.context.clear_cookies()
