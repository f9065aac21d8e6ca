"""The results page's answer time for a 2,000-sample plan (issue 5: under a second).

Submits the plan form (the built-in example with ``sim_samples`` set) to ``POST /assess``
through the real app (TestClient: routing, form parsing, the runner thread, the assess
service, the figures, Jinja), and prints per repeat the wall time of the whole request and
of its parts measured in-process: the assess service alone, the figures, and the HTML size.
Also times ``POST /assess.json`` (the twin: no figures, no template) for comparison.

Run: ``.venv/bin/python -m benchmarks.pages [--samples 2000] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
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
    verdict = "under" if max(page_times) < 1.0 else "OVER"
    print(f"  slowest page {verdict} one second")


if __name__ == "__main__":
    main()
