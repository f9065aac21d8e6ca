"""Launch-window and wind-parser speed (issue 7).

Times ``app.services.window.run`` over the 24 hours of the recorded Open-Meteo day
(tests/fixtures/wind/, served by the test mock transport, so no network) for the example
rocket at a site with coordinates, at ``--samples`` Monte Carlo samples per hour, and each
wind parser on its test fixture. Prints the minimum and median of ``--repeats`` runs.

Run: ``.venv/bin/python -m benchmarks.window [--samples 200 2000] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from datetime import date
from pathlib import Path

from app.examples import example_plan
from app.schemas.plan import Plan
from app.services import wind, window
from tests.services import openmeteo_mock

FIXTURES = Path(__file__).resolve().parent.parent / "tests" / "fixtures" / "wind"
PARSERS = {
    "f214": ("f214_bristol.txt", None),
    "fb": ("fb_kwno_121200.txt", "DEN"),
    "wyoming": ("wyoming_larkhill_2026061312.html", None),
    "wyoming_csv": ("wyoming_larkhill_2026061312.csv", None),
    "csv": ("profile_m_ms.csv", None),
}


def _time(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - start)
    return min(runs), statistics.median(runs)


def _plan(samples: int) -> Plan:
    data = example_plan()
    data["site"].update({"lat": 51.45, "lon": -2.58, "elevation_m": 229.0})
    data["simulation"]["samples"] = samples
    return Plan.model_validate(data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, nargs="+", default=[200, 2000])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    for fmt, (name, station) in PARSERS.items():
        text = (FIXTURES / name).read_text()
        best, median = _time(lambda t=text, f=fmt, s=station: wind.parse(f, t, s), 50)
        print(f"parse {fmt:12s} {best * 1e3:7.2f} ms (median {median * 1e3:.2f} ms)")
    for samples in args.samples:
        plan = _plan(samples)
        hours = window.forecast_hours(
            plan,
            date(2026, 6, 13),
            base_url="https://api.open-meteo.com/v1/forecast",
            timeout_s=5,
            transport=openmeteo_mock.transport(),
        )
        best, median = _time(lambda p=plan, h=hours: window.run(p, h), args.repeats)
        print(
            f"window 24 h x {samples:6d} samples: {best:6.2f} s (median {median:.2f} s, "
            f"{best / len(hours) * 1e3:.0f} ms an hour)"
        )


if __name__ == "__main__":
    main()
