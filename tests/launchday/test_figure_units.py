"""Every figure and table in the chosen unit system (issue 15 point 4): the launch window's,
the season's and the calibration's plots (their axes, hovers, names and numbers), impact
energy in ft·lbf by hand, the data pack's whole-flight tables in the PDF, the data pack's
JSON twin in SI with its units named, and the footer's switch on the pages that answer a
POST (the results, the window): pressing it posts the same request again and every number
of the page is then the other system's, the same quantity."""

from __future__ import annotations

import html
import json
import re
import time
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.examples import example_plan
from app.formats.archive import write_jsonl
from app.quantities import FT_LBF, MILE, Units
from app.units import FT, KT, LB, MPH
from tests.launchday.test_save_sign import FIXTURES, _field, _pdf_text
from tests.launchday.test_units_everywhere import (  # noqa: F401 (the fixture, by name)
    METRIC_NUMBERS,
    US_NUMBERS,
    _shown,
    saved,
)
from tests.services.season_fixtures import plan as season_plan
from tests.services.season_fixtures import seasonal_archive
from tests.whole_flight_plans import k450_plan

US, METRIC = Units("us"), Units("metric")
# A unit word of a system in a figure's strings (axis titles, names, hovers, labels).
METRIC_WORD = re.compile(r"(?<![\w/·])(?:m|km|m/s|kg|J)(?![\w/²³·])")
US_WORD = re.compile(r"(?<![\w/·])(?:ft|mi|kt|mph|lb|ft/s|ft·lbf)(?![\w/])")
# One quantity as a page writes it: the number and its unit (either system).
QUANTITY = re.compile(
    r"(?<![\w.,/])(-?\d{1,3}(?:,\d{3})+(?:\.\d+)?|-?\d+(?:\.\d+)?) "
    r"(ft·lbf|ft/s|m/s|mph|km|ft|mi|kt|lb|kg|m|J)(?![\w/²³])"
)
TO_SI = {
    "m": 1.0,
    "km": 1000.0,
    "ft": FT,
    "mi": MILE,
    "m/s": 1.0,
    "kt": KT,
    "mph": MPH,
    "kg": 1.0,
    "lb": LB,
    "J": 1.0,
    "ft·lbf": FT_LBF,
}
KIND = {"m": "L", "km": "L", "ft": "L", "mi": "L", "m/s": "V", "ft/s": "V", "kt": "V"}
KIND.update({"mph": "V", "kg": "M", "lb": "M", "J": "E", "ft·lbf": "E"})
TO_SI["ft/s"] = FT


def _strings(node: Any) -> list[str]:
    """Every string a figure would show or hover (its axis titles, trace names, hover
    templates, texts and annotations), not its colours or symbols."""
    out: list[str] = []
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("color", "colorscale", "symbol", "type", "mode", "dash", "legendgroup"):
                continue
            out += _strings(value)
    elif isinstance(node, list):
        for value in node:
            out += _strings(value)
    elif isinstance(node, str):
        out.append(node)
    return out


def _figures(page: str) -> dict[str, Any]:
    data = re.search(r'id="figures-data">(.*?)</script>', page, re.S)
    assert data is not None, "the page embeds its figures"
    figures: dict[str, Any] = json.loads(data.group(1))
    return figures


def _one_system(figures: dict[str, Any], system: str) -> None:
    other = METRIC_WORD if system == "us" else US_WORD
    for name, figure in figures.items():
        left = [s for s in _strings(figure) if other.search(s)]
        assert not left, (system, name, left)


# -- impact energy, by hand ------------------------------------------------------------------


def test_impact_energy_in_ft_lbf_by_hand() -> None:
    # NIST SP 811: 1 ft·lbf = 1.355 818 J (exactly 0.3048 m x 0.453 592 37 kg x 9.806 65 m/s²).
    assert FT_LBF == pytest.approx(1.3558179483314004, rel=1e-15)
    # A 2.5 kg rocket landing at 12 m/s: 0.5 x 2.5 x 144 = 180 J = 132.76 ft·lbf.
    energy_j = 0.5 * 2.5 * 12.0**2
    assert METRIC.energy(energy_j) == "180 J"
    assert US.energy(energy_j) == "133 ft·lbf"
    assert US.energy(energy_j, 1) == "132.8 ft·lbf"
    assert US.energy(None) == "–" and US.energy_unit == "ft·lbf" and METRIC.energy_unit == "J"
    # The touchdown warning's sentence (app/services/drift_answer.py) on a US page.
    said = "kinetic energy 1,234 J is above 75 J (safety note: about 20 J can fracture a skull)"
    assert US.text(said) == (
        "kinetic energy 910 ft·lbf is above 55 ft·lbf (safety note: about 15 ft·lbf can "
        "fracture a skull)"
    )
    assert METRIC.text(said) == said and METRIC.text("55 ft·lbf") == "75 J"
    assert US.text("R 287.05 J/(kg K)") == "R 287.05 J/(kg K)"  # not an energy


# -- the launch window ---------------------------------------------------------------------


def _window_form(client: TestClient) -> dict[str, str]:
    plan = example_plan()
    plan["simulation"]["samples"] = 100
    plan["flight"]["surface_wind_ms"] = 3.0
    hours = [{"time": f"2026-06-13T{h:02d}:00:00Z", "wind": plan["wind"]} for h in (10, 11)]
    return {
        "csrf_token": _field(client.get("/window").text, "csrf_token"),
        "plan": json.dumps(plan),
        "source": "hours",
        "hours": json.dumps({"hours": hours}),
    }


@pytest.mark.parametrize("system", ["us", "metric"])
def test_the_window_figures_in_each_system(app_client: TestClient, system: str) -> None:
    form = _window_form(app_client)
    twin = app_client.post("/window", data=form, headers={"accept": "application/json"})
    answer = twin.json()["window"]
    app_client.cookies.set("rso_units", system)
    page = app_client.post("/window", data=form)
    assert page.status_code == 200, page.text[:1000]
    figures = _figures(page.text)
    _one_system(figures, system)
    u = Units(system)  # type: ignore[arg-type]
    timeline, zones = figures["timeline"], figures["window_zones"]
    bars, limit = timeline["data"]
    wind_unit = "mph" if system == "us" else "m/s"
    per = 1.0 if system == "us" else MPH  # the answer gives mph
    for y, hour in zip(bars["y"], answer["hours"], strict=True):
        assert y == pytest.approx(hour["surface_wind"]["speed_mph"] * per, abs=0.01)
    assert limit["y"][0] == pytest.approx(20 * per, abs=0.01)
    assert timeline["layout"]["yaxis"]["title"]["text"] == f"surface wind ({wind_unit})"
    assert limit["name"] == ("20 mph limit" if system == "us" else "8.9 m/s limit")
    far = MILE if system == "us" else 1000.0
    assert zones["layout"]["xaxis"]["title"]["text"] == f"{u.far_unit} east"
    [landings] = [t for t in zones["data"] if t.get("name", "").startswith("mean landing")]
    for x, hour in zip(landings["x"], answer["hours"], strict=True):
        assert x == pytest.approx(hour["mean_landing"]["east_m"] / far, abs=1e-4)
    text = _shown(page.text)
    other = METRIC_NUMBERS if system == "us" else US_NUMBERS
    assert not other.findall(text), other.findall(text)


def _quantities(text: str) -> list[tuple[str, float, float]]:
    """Each quantity of a page's text in order, as (its kind, its SI value, half of its
    last shown digit in SI: how far the shown number may be from the quantity)."""
    out = []
    for number, unit in QUANTITY.findall(text):
        decimals = len(number.split(".")[1]) if "." in number else 0
        si = float(number.replace(",", "")) * TO_SI[unit]
        out.append((KIND[unit], si, 0.5 * 10.0**-decimals * TO_SI[unit]))
    return out


def _same_quantities(first: str, second: str, system: str) -> int:
    """The two pages' quantities pair up one by one, the second's all in ``system`` and
    each the same quantity as the first's within both numbers' rounding; the count."""
    one, two = _quantities(first), _quantities(second)
    assert len(one) == len(two) > 0, (len(one), len(two))
    mine = US_NUMBERS if system == "us" else METRIC_NUMBERS
    other = METRIC_NUMBERS if system == "us" else US_NUMBERS
    assert not other.findall(second) and len(mine.findall(second)) > 0
    for (kind_a, a, half_a), (kind_b, b, half_b) in zip(one, two, strict=True):
        assert kind_a == kind_b
        assert abs(a - b) <= half_a + half_b + 1e-9 * abs(a), (a, b)
    return len(one)


def test_the_window_footer_switch_posts_again_in_the_other_system(
    app_client: TestClient,
) -> None:
    form = _window_form(app_client)
    app_client.cookies.set("rso_units", "us")
    us = app_client.post("/window", data=form)
    assert 'id="units-link"' not in us.text  # no GET link: it cannot post again
    fields = _footer_fields(us.text, "/window")
    assert fields["units"] == "metric" and fields["plan"] == form["plan"]
    assert fields["hours"] == form["hours"] and fields["source"] == "hours"
    metric = app_client.post("/window", data=fields)  # what pressing it posts
    assert metric.status_code == 200
    assert metric.cookies.get("rso_units") == "metric"  # the choice is kept
    assert "numbers in metric" in metric.text and 'value="us"' in metric.text
    assert _same_quantities(_shown(us.text), _shown(metric.text), "metric") >= 4
    _one_system(_figures(metric.text), "metric")


def _footer_fields(page: str, action: str) -> dict[str, str]:
    """The footer's re-post switch's fields, as pressing it posts them."""
    pattern = rf'<form method="post" action="{action}"[^>]*id="units-repost">(.*?)</form>'
    switch = re.search(pattern, page, re.S)
    assert switch is not None, f"the footer has the re-post switch to {action}"
    return {
        html.unescape(k): html.unescape(v)
        for k, v in re.findall(r'name="([^"]+)" value="([^"]*)"', switch.group(1))
    }


def test_the_wind_page_footer_switch_reads_the_text_again(app_client: TestClient) -> None:
    text = (FIXTURES / "wind" / "f214_bristol.txt").read_text()
    form = {"csrf_token": _field(app_client.get("/wind").text, "csrf_token")}
    form.update(format="f214", text=text)
    app_client.cookies.set("rso_units", "us")
    us = app_client.post("/wind", data=form)
    assert us.status_code == 200 and "Altitude (ft AMSL)" in us.text
    fields = _footer_fields(us.text, "/wind")
    assert fields["units"] == "metric" and fields["text"] == text.strip()
    metric = app_client.post("/wind", data=fields)
    assert metric.status_code == 200 and "Altitude (m AMSL)" in metric.text
    assert metric.cookies.get("rso_units") == "metric"
    # The table's numbers: the same levels, in m and m/s (the table writes bare numbers).
    rows_us = re.findall(r'<td class="num">([\d,.]+)</td>', us.text)
    rows_metric = re.findall(r'<td class="num">([\d,.]+)</td>', metric.text)
    assert len(rows_us) == len(rows_metric) > 6 and rows_us != rows_metric
    # A METAR read back: its cloud base, visibility and wind in the other system too.
    metar = {
        "csrf_token": form["csrf_token"],
        "metar_text": "EGGD 131050Z 24012G22KT 9999 BKN035 18/09 Q1015",
        "metar_time": "2026-06-13 10:50",
    }
    sky_us = app_client.post("/wind/metar", data={**metar, "units": "us"})
    assert sky_us.status_code == 200, sky_us.text[:500]
    again = app_client.post("/wind/metar", data=_footer_fields(sky_us.text, "/wind/metar"))
    assert _same_quantities(_shown(sky_us.text), _shown(again.text), "metric") >= 3


# -- the season ----------------------------------------------------------------------------


def test_the_season_figures_in_each_system(app_client: TestClient) -> None:
    archive = write_jsonl(seasonal_archive(days=3, hours_per_day=(9, 15)))
    form = {
        "csrf_token": _field(app_client.get("/season").text, "csrf_token"),
        "plan": season_plan(samples=10).model_dump_json(),
    }
    files = {"archive": ("hours.jsonl", archive.encode(), "application/x-ndjson")}
    r = app_client.post("/season", data=form, files=files, follow_redirects=False)
    assert r.status_code == 303, r.text[:1000]
    url = r.headers["location"]
    job = url.rsplit("/", 1)[1]
    deadline = time.monotonic() + 240
    while app_client.get(f"/api/v1/jobs/{job}").json()["state"] in ("queued", "running"):
        assert time.monotonic() < deadline
        time.sleep(0.2)
    result = app_client.get(f"/api/v1/jobs/{job}").json()["result"]
    month = next(m for m in result["months"] if m.get("landing"))
    first_east_m = month["landing"]["points"][0][0]
    for system, far in (("us", MILE), ("metric", 1000.0)):
        app_client.cookies.set("rso_units", system)
        page = app_client.get(url).text
        figures = _figures(page)
        _one_system(figures, system)
        landings = figures["landings"]
        unit = "mi" if system == "us" else "km"
        assert landings["layout"]["xaxis"]["title"]["text"] == f"east ({unit})"
        clouds = [t for t in landings["data"] if t.get("name", "").endswith("hours)")]
        assert clouds[0]["x"][0] == pytest.approx(first_east_m / far, abs=1e-4)
        assert f" {unit} E" in clouds[0]["hovertemplate"]
        other = METRIC_NUMBERS if system == "us" else US_NUMBERS
        assert not other.findall(_shown(page))


# -- calibration -------------------------------------------------------------------------


def test_the_calibration_figures_in_each_system(
    app_client: TestClient,
    saved: dict[str, Any],  # noqa: F811
) -> None:
    flights = app_client.get("/api/v1/calibration").json()["flight_scores"]
    assert flights, "the saved plan's landing is a flight to calibrate on"
    miss_east = flights[0]["east_m"] - flights[0]["predicted_east_m"]
    for system, short, far in (("us", FT, MILE), ("metric", 1.0, 1000.0)):
        app_client.cookies.set("rso_units", system)
        page = app_client.get("/calibration").text
        figures = _figures(page)
        _one_system(figures, system)
        u = Units(system)  # type: ignore[arg-type]
        misses, site = figures["misses"], figures["site"]
        assert misses["layout"]["xaxis"]["title"]["text"] == f"east ({u.height_unit})"
        assert misses["data"][0]["x"][0] == pytest.approx(miss_east / short, abs=0.01)
        assert site["layout"]["yaxis"]["title"]["text"] == f"north of the pad ({u.far_unit})"
        landed = next(t for t in site["data"] if t["name"] == "where it landed")
        assert landed["x"][0] == pytest.approx(flights[0]["east_m"] / far, abs=1e-4)
        text = _shown(page)
        other = METRIC_NUMBERS if system == "us" else US_NUMBERS
        assert not other.findall(text), other.findall(text)
        miss = flights[0]["score"]
        assert f"{u.distance(miss['miss_m'])} at {miss['miss_bearing_deg']:.0f}° true" in text


# -- the data pack: the PDF's whole flight and the JSON twin -----------------------------


@pytest.fixture
def flown(app_client: TestClient) -> dict[str, Any]:
    """A saved whole-flight plan with a dwelling, assessed (its stored answer and id)."""
    plan = k450_plan()
    plan["flight"]["apogee_m_agl"] = 1_900.0
    plan["simulation"]["samples"] = 100
    plan["site"]["distance_to_nearest_dwelling_m"] = 1_500.0
    wind = plan.pop("wind")
    plan_id = app_client.post("/api/v1/plans", json=plan).json()["id"]
    r = app_client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": wind})
    assert r.status_code == 201, r.text
    return dict(r.json())


def test_the_pdf_has_the_whole_flight_in_each_system(
    app_client: TestClient, flown: dict[str, Any]
) -> None:
    aid, answer = flown["id"], flown["answer"]
    flight, modes = answer["drift"]["flight"], answer["drift"]["failure_modes"]
    limits = answer["ballistic"]["azimuth_limits"]
    for system in ("us", "metric"):
        u = Units(system)  # type: ignore[arg-type]
        pdf = app_client.get(f"/api/v1/assessments/{aid}/datapack.pdf?units={system}").content
        pages = [_pdf_text(pdf, i) for i in range(4)]
        page = next(p for p in pages if "The whole flight" in p)
        assert page is pages[-1] and "Page 4" in page
        one_line = " ".join(page.split())
        assert u.height(flight["nominal_apogee_m_agl"]) in one_line
        assert u.speed(flight["rail_exit_speed_ms"]) in one_line
        assert u.energy(modes[0]["impact_energy_j"]) in one_line
        assert u.surface_wind(limits["max_surface_wind_ms"]) in one_line
        assert f"nearest dwelling at {u.far(1_500.0)}" in one_line
        deploy = flight["dispersion"]["main_deploy_m"]
        assert f"main deploy {u.height(deploy)}" in one_line and "impulse 3 %" in one_line
        other = METRIC_NUMBERS if system == "us" else US_NUMBERS
        assert not other.findall(one_line), other.findall(one_line)
        energy = re.compile(r"\d J(?![\w/])" if system == "us" else r"\d ft·lbf")
        assert not energy.findall(one_line)


def test_the_json_twin_figures_are_si_with_their_units(
    app_client: TestClient, flown: dict[str, Any]
) -> None:
    aid = flown["id"]
    for system in ("us", "metric"):  # the twin does not follow the browser's choice
        app_client.cookies.set("rso_units", system)
        twin = app_client.get(f"/assessments/{aid}/datapack.json").json()
        figures = {f["label"]: f for f in twin["figures"]}
        apogee = figures["Apogee"]
        assert apogee == {"label": "Apogee", "value": "1,900.0 m AGL", "si": 1900.0, "unit": "m"}
        mean = flown["answer"]["drift"]["mean_landing"]["range_m"]
        assert figures["Mean landing range"]["si"] == pytest.approx(mean)
        assert figures["Mean landing range"]["unit"] == "m"
        assert figures["Mean landing range"]["value"] == f"{mean:,.1f} m"
        assert figures["Dry mass"]["unit"] == "kg" and figures["Seed"] == {
            "label": "Seed",
            "value": str(flown["seed"]),
        }
        assert not any(US_WORD.search(f["value"]) for f in twin["figures"])
    # The page itself says them in its units.
    app_client.cookies.set("rso_units", "us")
    page = _shown(app_client.get(f"/assessments/{aid}/datapack").text)
    assert f"Apogee {US.height(1_900.0)} AGL" in page
    assert US.energy(flown["answer"]["drift"]["failure_modes"][0]["impact_energy_j"]) in page
