"""The results page's answer time for a 2,000-sample plan (issue 5: under a second).

Submits the plan form (the built-in example with ``sim_samples`` set) to ``POST /assess``
through the real app (TestClient: routing, form parsing, the runner thread, the assess
service, the figures, Jinja), and prints per repeat the wall time of the whole request and
of its parts measured in-process: the assess service alone, the figures, and the HTML size.
Also times ``POST /assess.json`` (the twin: no figures, no template) for comparison. With
``--browser`` it also serves the app with uvicorn on 127.0.0.1 and times, in Debian's headless
chromium, a click on Assess until every plot of the results page has been drawn.

Run: ``.venv/bin/python -m benchmarks.pages [--samples 2000] [--repeats 5] [--browser]``.
"""

from __future__ import annotations

import argparse
import socket
import statistics
import tempfile
import threading
import time
from pathlib import Path

from fastapi.testclient import TestClient

from app.config import get_settings
from app.examples import example_plan
from app.main import create_app
from app.schemas.plan import Plan
from app.services import assess
from app.web import forms
from app.web.results import figures_for


def _ms(seconds: float) -> str:
    return f"{seconds * 1000:7.1f} ms"


BROWSER_STAGES = (
    ("responseStart", "server answered"),
    ("domInteractive", "decision on screen"),
    ("domContentLoadedEventEnd", "plotly.js ready"),
    ("plots", "every plot drawn"),
)


def browser_times(values: dict[str, str], repeats: int) -> list[dict[str, float]]:
    """Per repeat, ms from the start of the results page's navigation (the click on Assess)
    to each stage of :data:`BROWSER_STAGES`, from the browser's own Navigation Timing and
    the time results.js records when its last plot is drawn."""
    import uvicorn
    from playwright.sync_api import sync_playwright

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    with tempfile.TemporaryDirectory() as tmp:
        app = create_app(get_settings(db_path=Path(tmp) / "bench.sqlite3"))
        server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error"))
        thread = threading.Thread(target=server.run, daemon=True)
        thread.start()
        while not server.started:
            time.sleep(0.05)
        rows = []
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path="/usr/bin/chromium", args=["--no-sandbox", "--disable-gpu"]
            )
            page = browser.new_page(viewport={"width": 1366, "height": 768})
            for _ in range(repeats + 1):
                page.goto(f"http://127.0.0.1:{port}/")
                # the field sits in the folded "Simulation" block: set it as a script would
                page.locator("#f-sim_samples").evaluate(
                    "(el, n) => { el.value = n; }", values["sim_samples"]
                )
                page.locator("button.primary").first.click()
                page.wait_for_selector("html[data-plots-drawn-ms]", timeout=60_000)
                nav = page.evaluate("performance.getEntriesByType('navigation')[0].toJSON()")
                drawn = page.locator("html").get_attribute("data-plots-drawn-ms")
                nav["plots"] = float(drawn or "nan")
                rows.append({key: float(nav[key]) for key, _ in BROWSER_STAGES})
            browser.close()
        server.should_exit = True
        thread.join(timeout=10)
    return rows[1:]  # the first results page also fetches plotly.js into the cache


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--browser", action="store_true", help="also time it in chromium")
    args = parser.parse_args()

    values = forms.form_from_plan(example_plan()).values
    values["sim_samples"] = str(args.samples)
    plan, _ = forms.plan_from_form(values)

    with tempfile.TemporaryDirectory() as tmp:
        settings = get_settings(db_path=Path(tmp) / "bench.sqlite3")
        with TestClient(create_app(settings)) as client:
            client.post("/assess", data=values)  # warm up: imports, plotly.css, caches
            page_times, twin_times, service_times, figure_times = [], [], [], []
            size = 0
            for _ in range(args.repeats):
                start = time.perf_counter()
                response = client.post("/assess", data=values)
                page_times.append(time.perf_counter() - start)
                assert response.status_code == 200, response.text[:500]
                size = len(response.content)

                start = time.perf_counter()
                twin = client.post("/assess.json", data=values)
                twin_times.append(time.perf_counter() - start)
                assert twin.status_code == 200

                start = time.perf_counter()
                answer = assess.run(Plan.model_validate(plan.model_dump()))
                service_times.append(time.perf_counter() - start)
                data = answer.model_dump(mode="json")
                start = time.perf_counter()
                figures_for(plan, data)
                figure_times.append(time.perf_counter() - start)

    print(f"{args.samples} samples, {args.repeats} repeats (median, max)")
    for name, times in (
        ("POST /assess (page)", page_times),
        ("POST /assess.json (twin)", twin_times),
        ("assess service alone", service_times),
        ("figures alone", figure_times),
    ):
        print(f"  {name:26s} {_ms(statistics.median(times))}  {_ms(max(times))}")
    print(f"  page size {size / 1024:.0f} KiB")
    if args.browser:
        shown = browser_times(values, args.repeats)
        print("  in chromium, from the click on Assess:")
        for key, label in BROWSER_STAGES:
            times = [row[key] / 1000 for row in shown]
            print(f"    {label:24s} {_ms(statistics.median(times))}  {_ms(max(times))}")
    verdict = "under" if max(page_times) < 1.0 else "OVER"
    print(f"  slowest page {verdict} one second")


if __name__ == "__main__":
    main()
