"""Every page the RSO reaches on launch day, in a real headless chromium against uvicorn on
127.0.0.1, at a 412 px phone and a 1366 px laptop, in both unit systems (issue 15's last
check: the screenshots looked at). One server (with a token, so the login page is a real
one; a local tile server for the offline map), one browser, one context per size and
system, each page visited once.

Each page: nothing scrolls sideways (the document is not wider than the window), no text
is cut by its box (a text element wider inside than its box, outside any box that
scrolls), every form control has a label, and the page has exactly one h1. With
``RSO_SCREENSHOTS=dir`` set, a full-page screenshot of each visit is saved there (and the
data pack's PDF, whose first page can then be rendered to PNG), for a person to look at.
"""

from __future__ import annotations

import json
import os
import re
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import httpx
import pytest

from app.config import get_settings
from app.examples import example_plan
from app.formats.archive import write_jsonl
from app.main import create_app
from tests.launchday.tile_server import tile_server
from tests.ops.conftest import live_server
from tests.services.season_fixtures import seasonal_archive
from tests.store.conftest import DAY_WIND

pytestmark = pytest.mark.browser

SIZES = [(412, 915), (1366, 768)]
SYSTEMS = ["us", "metric"]
TOKEN = "screens-test-token-0123456789abcdef"
PLOT_TIMEOUT_MS = 30_000
SHOTS = os.environ.get("RSO_SCREENSHOTS")
# The menu entry each page marks as the current one.
MENU = {
    "form": "Plan form",
    "today": "Today",
    "plans": "Saved plans",
    "wind": "Wind data",
    "window-empty": "Launch window",
    "window": "Launch window",
    "season-start": "Season",
}
WIND_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "wind"

# What each page is checked for, in one evaluation in the page. Text elements are blocks
# that hold words; one that is wider inside than its box and has no scrolling box around
# it has its text cut (overflow hidden) or spilling over its neighbours.
CHECKS = """() => {
  const scrolls = (el) => {
    for (let a = el.parentElement; a; a = a.parentElement) {
      const s = getComputedStyle(a);
      if (['auto', 'scroll'].includes(s.overflowX)) return true;
    }
    return false;
  };
  const shown = (el) => {
    const r = el.getBoundingClientRect();
    return r.width > 0 && r.height > 0 && getComputedStyle(el).visibility !== 'hidden';
  };
  const name = (el) => el.tagName.toLowerCase() + (el.id ? '#' + el.id : '')
    + (el.className && typeof el.className === 'string'
       ? '.' + el.className.trim().split(/\\s+/).join('.') : '');
  const cut = [];
  const text = 'td, th, p, li, dt, dd, label, button, a, h1, h2, h3, h4, summary, caption,'
    + ' legend, code, pre, .status, .banner, output';
  for (const el of document.querySelectorAll(text)) {
    if (el.closest('.js-plotly-plot, svg, .maplibregl-map, [hidden]')) continue;
    if (!shown(el) || getComputedStyle(el).display === 'inline') continue;
    if (el.scrollWidth > el.clientWidth + 1 && !scrolls(el)
        && !['auto', 'scroll'].includes(getComputedStyle(el).overflowX)) {
      cut.push(name(el) + ': ' + el.textContent.trim().slice(0, 40));
    }
  }
  const unlabelled = [];
  for (const el of document.querySelectorAll('input, select, textarea')) {
    if (['hidden', 'submit', 'button', 'reset', 'image'].includes(el.type)) continue;
    if (el.closest('.js-plotly-plot, .maplibregl-map')) continue;
    const named = (el.labels && el.labels.length > 0) || el.getAttribute('aria-label')
      || el.getAttribute('aria-labelledby') || el.getAttribute('title');
    if (!named) unlabelled.push(name(el) + '[name=' + (el.name || '') + ']');
  }
  return {
    over: document.documentElement.scrollWidth - window.innerWidth,
    cut: cut,
    unlabelled: unlabelled,
    h1: document.querySelectorAll('h1').length,
    menu: [...document.querySelectorAll('nav a[aria-current=page]')].map((a) => a.textContent),
  };
}"""


@dataclass(frozen=True)
class Site:
    """The running app and what was made in it before the walk."""

    base: str
    plan_id: str
    assessment_id: str
    season_job: str
    tiles_job: str


def _api(base: str) -> httpx.Client:
    return httpx.Client(base_url=base, headers={"Authorization": f"Bearer {TOKEN}"}, timeout=180)


def _wait_job(api: httpx.Client, job_id: str) -> None:
    deadline = datetime.now(UTC) + timedelta(minutes=4)
    while datetime.now(UTC) < deadline:
        state = api.get(f"/api/v1/jobs/{job_id}").json()["state"]
        if state not in ("queued", "running"):
            assert state == "done", state
            return
        time.sleep(0.5)
    raise AssertionError(f"job {job_id} did not finish")


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Site]:
    folder = tmp_path_factory.mktemp("screens")
    with tile_server() as tiles:
        settings = get_settings(
            db_path=folder / "rso.sqlite3",
            workers=2,
            queue_size=8,
            api_token=TOKEN,
            tile_url=tiles.url,
            tile_attribution="© test tiles",
            tile_rate=50.0,
        )
        with live_server(create_app(settings)) as base, _api(base) as api:
            plan = example_plan()
            plan["site"].update(lat=51.45, lon=-2.58)
            plan["simulation"]["samples"] = 200
            r = api.post("/api/v1/plans", params={"name": "Club launch, K motor"}, json=plan)
            plan_id = r.json()["id"]
            body = {"wind": DAY_WIND, "launch_time": "2026-06-13T11:00:00Z"}
            r = api.post(f"/api/v1/plans/{plan_id}/assessments", json=body)
            assert r.status_code == 201, r.text
            assessment_id = r.json()["id"]
            decision = {"status": "go", "name": "C. Officer", "role": "RSO", "note": "briefed"}
            r = api.post(f"/api/v1/assessments/{assessment_id}/decisions", json=decision)
            assert r.status_code == 201, r.text
            landing = {"east_m": 250.0, "north_m": -120.0, "source": "gps"}
            r = api.post(f"/api/v1/assessments/{assessment_id}/landing", json=landing)
            assert r.status_code == 201, r.text
            r = api.post("/api/v1/tiles/prepare", json={"plan_id": plan_id, "maxzoom": 11})
            assert r.status_code == 202, r.text
            tiles_job = r.json()["id"]
            _wait_job(api, tiles_job)
            season = _season_body()
            r = api.post("/api/v1/season", json=season)
            assert r.status_code == 202, r.text
            season_job = r.json()["id"]
            _wait_job(api, season_job)
            yield Site(base, plan_id, assessment_id, season_job, tiles_job)


def _season_body() -> dict[str, Any]:
    from tests.services.season_fixtures import plan as season_plan

    archive = write_jsonl(seasonal_archive(days=6, hours_per_day=(10, 14)))
    return {
        **season_plan(samples=20).model_dump(mode="json"),
        "archive": archive,
        "timezone": "Europe/London",
    }


def _submit(page: Any, selector: str) -> None:
    with page.expect_navigation():
        page.locator(selector).first.click()


def _window_hours() -> str:
    start = datetime(2026, 6, 13, 10, tzinfo=UTC)
    hours = [{"time": (start + timedelta(hours=h)).isoformat(), "wind": DAY_WIND} for h in range(3)]
    return json.dumps({"hours": hours})


def _pages(site: Site) -> list[tuple[str, Callable[[Any], Any]]]:
    """Each page as (name, how to reach it from the page object); an action may return
    another page (the map opens in a tab of its own)."""
    base = site.base

    def go(path: str) -> Callable[[Any], None]:
        def visit(page: Any) -> None:
            page.goto(base + path)

        return visit

    def results(page: Any) -> None:
        page.goto(base + "/")
        page.fill("#f-site_lat", "51.45")
        page.fill("#f-site_lon", "-2.58")
        _submit(page, "button.primary")
        page.wait_for_selector("#plot-zones .main-svg", timeout=PLOT_TIMEOUT_MS)

    def the_map(page: Any) -> Any:
        results(page)
        with page.context.expect_page() as opened:
            page.locator(".map-controls button").click()
        tab = opened.value
        tab.wait_for_selector("#map-plot[data-view=offline-map]", timeout=PLOT_TIMEOUT_MS)
        tab.wait_for_timeout(800)
        return tab

    def bad_field(page: Any) -> None:
        page.goto(base + "/")
        page.fill("#f-site_lat", "123")
        _submit(page, "button.primary")
        assert page.locator(".error-summary").count() == 1

    def window(page: Any) -> None:
        plan = example_plan()
        plan["simulation"]["samples"] = 100
        page.goto(base + "/window")
        page.fill("#window-plan", json.dumps(plan))
        page.check("input[name=source][value=hours]")
        page.fill("#window-hours", _window_hours())
        _submit(page, "#window-form button[type=submit]")
        page.wait_for_selector("#plot-timeline[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)

    def wind_read(page: Any) -> None:
        page.goto(base + "/wind")
        page.select_option("#wind-format", "f214")
        page.fill("#wind-text", (WIND_FIXTURES / "f214_bristol.txt").read_text())
        _submit(page, "#wind-form button.primary")
        assert page.locator("#wind-to-form-button").count() == 1

    def season_job(page: Any) -> None:
        page.goto(f"{base}/season/{site.season_job}")
        page.wait_for_selector("#plot-season-heat[data-rendered=true]", timeout=PLOT_TIMEOUT_MS)

    return [
        ("form", go("/")),
        ("form-bad-field", bad_field),
        ("results", results),
        ("map", the_map),
        ("plans", go("/plans")),
        ("plan", go(f"/plans/{site.plan_id}")),
        ("sign-off", go(f"/plans/{site.plan_id}#sign")),
        ("today", go("/today")),
        ("datapack", go(f"/assessments/{site.assessment_id}/datapack")),
        ("window-empty", go("/window")),
        ("window", window),
        ("wind", go("/wind")),
        ("wind-read", wind_read),
        ("season-start", go("/season")),
        ("season-job", season_job),
        ("calibration", go("/calibration")),
        ("tiles-prepare", go(f"/tiles/prepare?plan={site.plan_id}")),
        ("tiles-job", go(f"/tiles/jobs/{site.tiles_job}")),
        ("not-found", go("/plans/no-such-plan")),
    ]


def _login(page: Any, base: str, shot: Callable[[Any, str], None]) -> dict[str, Any]:
    page.goto(base + "/login")
    found: dict[str, Any] = page.evaluate(CHECKS)
    shot(page, "login")
    page.fill("#token", TOKEN)
    _submit(page, "form[action='/login'] button[type=submit]")
    return found


def _shooter(width: int, height: int, system: str) -> Callable[[Any, str], None]:
    def shot(page: Any, name: str) -> None:
        if SHOTS:
            Path(SHOTS).mkdir(parents=True, exist_ok=True)
            page.screenshot(path=f"{SHOTS}/{name}-{width}x{height}-{system}.png", full_page=True)

    return shot


@pytest.mark.parametrize("system", SYSTEMS)
@pytest.mark.parametrize(("width", "height"), SIZES)
def test_every_page_reads_at_this_size(
    site: Site, browser: Any, width: int, height: int, system: str
) -> None:
    context = browser.new_context(viewport={"width": width, "height": height})
    shot = _shooter(width, height, system)
    problems: dict[str, list[str]] = {}
    outside: list[str] = []
    context.on(
        "request",
        lambda req: (
            outside.append(req.url)
            if not req.url.startswith((site.base, "data:", "blob:", "about:"))
            else None
        ),
    )

    def judge(name: str, found: dict[str, Any]) -> None:
        said = []
        if name in MENU and found["menu"] != [MENU[name]]:
            said.append(f"the menu marks {found['menu']}, not {MENU[name]!r}")
        if found["over"] > 0:
            said.append(f"{found['over']} px wider than the window")
        said += [f"text cut: {c}" for c in found["cut"]]
        said += [f"no label: {c}" for c in found["unlabelled"]]
        if found["h1"] != 1:
            said.append(f"{found['h1']} h1 headings")
        if said:
            problems[name] = said

    try:
        page = context.new_page()
        page.goto(f"{site.base}/units/{system}?next=/")
        judge("login", _login(page, site.base, shot))
        for name, reach in _pages(site):
            tab = reach(page) or page
            judge(name, tab.evaluate(CHECKS))
            shot(tab, name)
            if tab is not page:
                tab.close()
        if SHOTS:
            pdf = page.request.get(
                f"{site.base}/api/v1/assessments/{site.assessment_id}/datapack.pdf?units={system}"
            )
            assert pdf.ok and pdf.body().startswith(b"%PDF-")
            Path(f"{SHOTS}/datapack-{system}.pdf").write_bytes(pdf.body())
    finally:
        context.close()
    assert problems == {}, "\n".join(f"{k}: {'; '.join(v)}" for k, v in problems.items())
    assert outside == []


def test_the_checks_find_what_they_look_for(site: Site, browser: Any) -> None:
    """The page checks are not blind: a page made wide, with a cut cell, an unlabelled
    input and two h1s is caught on each count."""
    context = browser.new_context(viewport={"width": 412, "height": 915})
    try:
        page = context.new_page()
        page.goto(site.base + "/plans")
        # Styles set from script (the pages' CSP refuses inline style attributes).
        page.evaluate(
            """() => {
              const main = document.querySelector('main');
              const add = (tag, text, style) => {
                const el = document.createElement(tag);
                el.textContent = text;
                Object.assign(el.style, style);
                main.appendChild(el);
                return el;
              };
              add('h1', 'Second', {});
              add('input', '', {}).id = 'lonely';
              add('p', 'a sentence far too long for sixty pixels',
                  {width: '60px', overflow: 'hidden', whiteSpace: 'nowrap'});
              add('div', 'wide', {width: '900px'});
            }"""
        )
        found = page.evaluate(CHECKS)
    finally:
        context.close()
    assert found["over"] > 400
    assert any(re.match(r"p: a sentence", c) for c in found["cut"])
    assert found["unlabelled"] == ["input#lonely[name=]"]
    assert found["h1"] == 2
