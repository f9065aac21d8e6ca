"""The unit system on every page, in the warnings and in the data pack (issue 15 points 4
and 8): the pages walked in both systems on a real app and SQLite file (no number of the
other system left where a converted one belongs, and number-by-number checks), the data
pack HTML and PDF (pypdf text) in both, the digest of the PDF the page offered, rule ids
as words, and the saved-plan pages' errors in the form's words."""

from __future__ import annotations

import hashlib
import html
import json
import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.quantities import MILE, Units, key_words, plain_words, split_rule_id
from app.units import FT, KT
from app.web import unitsys
from tests.launchday.test_save_sign import _field, _pdf_text, _plan_with_features, _store

US, METRIC = Units("us"), Units("metric")

# A number followed by a unit of the other system ("1,234 m", "12.5 m/s", "3.2 km";
# "4,050 ft", "2.1 mi", "15 kt", "11 mph", "6 lb").
METRIC_NUMBERS = re.compile(r"\d (?:m|km|m/s|kg)(?![\w/²³])")
US_NUMBERS = re.compile(r"\d (?:ft|mi|kt|mph|lb|ft/s)(?![\w/])")
# An internal name ("max_surface_wind_ms", "site.min_dimension_m") shown to a person.
INTERNAL_KEY = re.compile(r"(?<![\w/.])[a-z][a-z0-9]*(?:\.[a-z0-9]+)*_[a-z0-9_]+\b")
RULE_IDS = ("NAR_HPR_SITE", "FAA_101_25_G", "LAUNCHER_20_DEG", "WIND_20_MPH")


def _shown(page: str) -> str:
    """What a person reads on a page: the main content's text, without the plan's JSON
    (its keys and SI values are the API's), API names marked as code, scripts and
    attributes."""
    main = page.split('<main id="main">', 1)[1].split("</main>", 1)[0]
    main = re.sub(r"<(pre|textarea|script|code)\b.*?</\1>", " ", main, flags=re.S)
    main = re.sub(r"<[^>]+>", " ", main)
    return html.unescape(re.sub(r"\s+", " ", main))


# -- the rewriter: known answers ----------------------------------------------------------


def test_a_sentence_in_each_system() -> None:
    code = (
        "NAR_HPR_SITE (smallest site dimension >= the greater of 1,500 ft or half the "
        "expected apogee): NOT met: site 300 m, needs 457 m."
    )
    # 457 m is the rounded 1,500 ft (457.2 m): the roundest number in its interval.
    assert US.text(code).endswith("site 984 ft, needs 1,500 ft.")
    assert "the greater of 457 m or half" in METRIC.text(code)
    assert split_rule_id(code)[0] == "NAR_HPR_SITE"
    assert plain_words(code, US).startswith("Smallest site dimension >= the greater of 1,500 ft")
    # A sentence that gives both systems keeps the chosen one's half, as written.
    both = "surface wind 5.0 m/s (11.2 mph), limit 8.94 m/s (20 mph)"
    assert US.text(both) == "surface wind 11.2 mph, limit 20 mph"
    assert METRIC.text(both) == "surface wind 5.0 m/s, limit 8.94 m/s"
    # m/s is a surface wind, a wind aloft or a vertical speed by the words before it.
    assert US.text("a gust of 10.0 m/s") == f"a gust of {10 / 0.44704:.1f} mph"
    assert US.text("the wind aloft is 10.0 m/s") == f"the wind aloft is {10 / KT:.1f} kt"
    assert US.text("touchdown at 6.1 m/s") == f"touchdown at {6.1 / FT:.0f} ft/s"
    # Negative numbers, decimals, long distances; words that are not units are left alone.
    assert US.text("-12 m east") == "-40 ft east"
    assert US.text("1.23 m from the nose") == f"{1.23 / FT:.2f} ft from the nose"
    # 3.2 km is 1.99 mi, and anything from 3.15 to 3.25 km: 2 mi; 3.25 km is 2.02 mi.
    assert US.text("3.2 km away") == "2 mi away"
    assert US.text("3.25 km away") == f"{3250 / MILE:.2f} mi away"
    assert METRIC.text("10 ft") == "3 m"
    assert US.text("5 min, 2 x apogee, m L^2 / 12, model/5 m") == (
        "5 min, 2 x apogee, m L^2 / 12, model/5 m"
    )


def test_internal_names_in_words() -> None:
    assert key_words("ballistic: max_surface_wind_ms not computed") == (
        "ballistic: max surface wind not computed"
    )
    assert key_words("give rocket.cg_from_nose_m.") == "give rocket cg from nose."
    assert key_words("docs/model.md, rso-planner-model/5, a_b.json") == (
        "docs/model.md, rso-planner-model/5, a_b.json"
    )


def test_zone_sizes_are_full_sizes() -> None:
    ellipse = {"semi_major_m": 800.0, "semi_minor_m": 500.0, "major_axis_bearing_deg": 75.0}
    assert METRIC.zone_size({"ellipse": ellipse}) == (
        "1.60 km long × 1.00 km wide, long axis 075° true"
    )
    assert US.zone_size({"radius_m": 1609.344}) == "radius 1.00 mi"
    assert US.zone_size({"ellipse": ellipse}).startswith(f"{1600 / MILE:.2f} mi long")


# -- the pages in both systems -----------------------------------------------------------


@pytest.fixture
def saved(app_client: TestClient) -> dict[str, Any]:
    """A saved plan with features, assessed with its wind, a landing recorded."""
    plan = _plan_with_features(samples=200)
    plan["flight"]["launch_time"] = "2026-06-13T11:00:00Z"
    plan["site"]["waiver"] = {"ceiling_m": 9_144.0, "radius_m": 9_260.0, "reference": "W-1"}
    plan_id = app_client.post("/api/v1/plans", json=plan).json()["id"]
    r = app_client.post(
        f"/api/v1/plans/{plan_id}/assessments",
        json={"wind": plan["wind"], "launch_time": "2026-06-13T11:00:00Z"},
    )
    assert r.status_code == 201, r.text
    assessment = r.json()
    landing = {"east_m": 420.0, "north_m": -310.0, "source": "gps"}
    r = app_client.post(f"/api/v1/assessments/{assessment['id']}/landing", json=landing)
    assert r.status_code == 201, r.text
    return {"plan": plan, "plan_id": plan_id, "assessment": assessment}


def _pages(saved: dict[str, Any]) -> list[str]:
    aid = saved["assessment"]["id"]
    return [
        f"/plans/{saved['plan_id']}",
        f"/assessments/{aid}/datapack",
        "/today?day=" + saved["assessment"]["created_at"][:10],
        "/calibration",
        "/plans",
        "/wind",
        "/window",
        "/season",
    ]


@pytest.mark.parametrize("system", ["us", "metric"])
def test_every_page_speaks_one_system(
    app_client: TestClient, saved: dict[str, Any], system: str
) -> None:
    app_client.cookies.set("rso_units", system)
    other = METRIC_NUMBERS if system == "us" else US_NUMBERS
    mine = US_NUMBERS if system == "us" else METRIC_NUMBERS
    converted = 0
    for path in _pages(saved):
        r = app_client.get(path)
        assert r.status_code == 200, (path, r.text[:500])
        text = _shown(r.text)
        left = other.findall(text)
        assert not left, (system, path, left, text[:3000])
        converted += len(mine.findall(text))
        # The footer offers the other system, back to this page.
        assert f'href="/units/{Units(system).other}?next=' in r.text, path  # type: ignore[arg-type]
        for rule_id in RULE_IDS:
            assert rule_id not in text, (path, rule_id)
        assert not INTERNAL_KEY.findall(text), (path, INTERNAL_KEY.findall(text))
    assert converted > 20  # the pages do show numbers with units


@pytest.mark.parametrize("system", ["us", "metric"])
def test_the_numbers_are_converted_one_by_one(
    app_client: TestClient, saved: dict[str, Any], system: str
) -> None:
    app_client.cookies.set("rso_units", system)
    u = Units(system)  # type: ignore[arg-type]
    plan, aid = saved["plan"], saved["assessment"]["id"]
    answer = saved["assessment"]["answer"]
    page = _shown(app_client.get(f"/plans/{saved['plan_id']}").text)
    apogee = plan["flight"]["apogee_m_agl"]
    assert f"Apogee {u.height(apogee)} AGL" in page
    assert f"{u.mass(plan['rocket']['dry_mass_kg'])}" in page
    # The landing, 310 m south of the pad: its size and way, never "-1,017 ft N".
    assert f"{u.height(420.0)} E, {u.height(310.0)} S" in page
    assert f"{u.height(-310.0)} N" not in page
    pack = _shown(app_client.get(f"/assessments/{aid}/datapack").text)
    mean = answer["drift"]["mean_landing"]["range_m"]
    assert f"Mean landing range {u.distance(mean)}" in pack
    # The wind table: the first level, converted from the wind's own units (ft, kt).
    level = plan["wind"]["levels"][0]
    assert plan["wind"]["altitude_unit"] == "ft" and plan["wind"]["speed_unit"] == "kt"
    altitude = u.height_number(level["altitude"] * FT)
    speed = u.wind_number(level["speed"] * KT)
    assert f"{altitude} {level['direction_deg']:03.0f} {speed}" in pack
    green = answer["zones"]["green"]
    assert u.zone_size(green) in pack
    # The waiver's circle and ceiling.
    assert f"radius {u.far(9_260.0)}" in page and f"{u.height(9_144.0)} AGL" in page


def test_the_results_page_words_and_rule_ids(app_client: TestClient) -> None:
    from app.web import forms

    plan = _plan_with_features(samples=200)
    values = dict(forms.form_from_plan(plan).values)
    answer = app_client.post("/assess.json", data=values).json()
    messages = [f["message"] for f in answer["decision"]["findings"]]
    assert any(m.startswith("NAR_HPR_SITE (") for m in messages)  # the API keeps the id
    for system in ("us", "metric"):
        app_client.cookies.set("rso_units", system)
        page = app_client.post("/assess", data=values).text
        text = _shown(page)
        for rule_id in RULE_IDS:
            assert rule_id not in text
        # The id stays in a title attribute, the rule's words are shown.
        assert 'title="NAR_HPR_SITE">Smallest site dimension' in page
        other = METRIC_NUMBERS if system == "us" else US_NUMBERS
        # The Inputs table, the wind table, findings, warnings, codes: one system, and no
        # internal name ("ballistic: max_surface_wind_ms not computed" says its words).
        assert not other.findall(text), other.findall(text)
        assert not INTERNAL_KEY.findall(text), INTERNAL_KEY.findall(text)
        for message in answer["warnings"]:
            assert html.unescape(str(unitsys.words(Units(system), message))) in html.unescape(page)
        # The warnings read as the RSO's words: a heading word for the model that made them
        # ("Descent drift:", not "drift:"), no citation of a docs file in the sentence
        # (it is in the "why?" mark's title).
        assert any(m.startswith("drift: ") for m in answer["warnings"])
        block = page.split('<div class="warnings"', 1)[1].split("</div>", 1)[0]
        warnings = html.unescape(re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", block)))
        assert "Descent drift: " in warnings and "Ballistic range: " in warnings
        assert "drift: " not in warnings.replace("Descent drift: ", "")
        assert "ballistic: " not in warnings.lower().replace("ballistic range: ", "")
        assert "docs/" not in text, text[text.find("docs/") - 200 :][:400]
        assert 'title="Explained in the manual: docs/model.md section 4">why?</small>' in page


# -- the data pack PDF in both systems ---------------------------------------------------


def test_the_pdf_in_each_system_and_the_digest_of_the_one_offered(
    app_client: TestClient, saved: dict[str, Any]
) -> None:
    aid, plan_id = saved["assessment"]["id"], saved["plan_id"]
    us = app_client.get(f"/api/v1/assessments/{aid}/datapack.pdf?units=us").content
    metric = app_client.get(f"/api/v1/assessments/{aid}/datapack.pdf?units=metric").content
    default = app_client.get(f"/api/v1/assessments/{aid}/datapack.pdf").content
    assert us == default != metric  # RSO_UNITS is us in the tests' settings
    first_us, first_metric = _pdf_text(us), _pdf_text(metric)
    apogee = saved["plan"]["flight"]["apogee_m_agl"]
    assert f"{US.height(apogee)} AGL" in first_us and "mi east of the launch site" in first_us
    assert f"{METRIC.height(apogee)} AGL" in first_metric
    assert "km east of the launch site" in first_metric
    assert not US_NUMBERS.findall(first_metric), US_NUMBERS.findall(first_metric)
    assert not METRIC_NUMBERS.findall(first_us), METRIC_NUMBERS.findall(first_us)
    details = _pdf_text(us, 1)
    for rule_id in RULE_IDS:
        assert rule_id not in first_us + details
    # Findings and warnings name the form's fields, not plan paths or answer keys (the
    # stored inputs, printed as stored, keep their keys after "Inputs (as stored, SI)").
    said = (first_us + details.split("Inputs (as stored")[0]).replace("\n", " ")
    assert not INTERNAL_KEY.findall(said), INTERNAL_KEY.findall(said)
    assert '"Smallest site dimension"' in said
    assert app_client.get(f"/api/v1/assessments/{aid}/datapack.pdf?units=si").status_code == 422

    # Signed from a metric page: the record keeps the digest of the metric PDF it offered.
    app_client.cookies.set("rso_units", "metric")
    page = app_client.get(f"/plans/{plan_id}").text
    assert f'/api/v1/assessments/{aid}/datapack.pdf?units=metric" id="sign-pdf"' in page
    form = {
        "csrf_token": _field(page, "csrf_token"),
        "units": _field(page, "units"),
        "status": "go",
        "name": "A. Officer",
        "role": "RSO",
    }
    assert form["units"] == "metric"
    r = app_client.post(f"/assessments/{aid}/decisions", data=form, follow_redirects=False)
    assert r.status_code == 303, r.text[:500]
    (signed,) = _store(app_client).list_decisions(plan_id)
    assert signed.datapack_sha256 == hashlib.sha256(metric).hexdigest()
    # The API signs the ?units= PDF too (default RSO_UNITS).
    body = {"status": "go", "name": "B", "role": "RSO", "supersedes": signed.id}
    made = app_client.post(f"/api/v1/assessments/{aid}/decisions?units=us", json=body).json()
    assert made["datapack_sha256"] == hashlib.sha256(us).hexdigest()


# -- words on the saved-plan pages -------------------------------------------------------


def test_saved_plan_errors_in_the_forms_words(
    app_client: TestClient, saved: dict[str, Any]
) -> None:
    plan_id = saved["plan_id"]
    page = app_client.get(f"/plans/{plan_id}").text
    csrf = _field(page, "csrf_token")
    wind = json.loads(json.dumps(saved["plan"]["wind"]))
    wind["levels"][2]["speed"] = -4
    r = app_client.post(
        f"/plans/{plan_id}/assessments",
        data={"csrf_token": csrf, "wind_format": "json", "wind_text": json.dumps(wind)},
    )
    assert r.status_code == 422
    text = _shown(r.text)
    assert "<strong>Wind row 3, speed</strong>: must be at least 0" in r.text, text[:1500]
    assert "wind.levels" not in text and "Input should" not in text
    r = app_client.post(
        f"/assessments/{saved['assessment']['id']}/decisions",
        data={"csrf_token": csrf, "status": "go", "role": "RSO"},
    )
    assert r.status_code == 422
    assert "<strong>Name</strong>: the RSO&#39;s name is needed" in r.text


def test_the_footer_switch_keeps_the_choice_and_goes_back(app_client: TestClient) -> None:
    r = app_client.get("/units/metric?next=/today%3Fday%3D2026-06-13", follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"] == "/today?day=2026-06-13"
    assert r.cookies.get("rso_units") == "metric"
    for outside in ("//evil.example/x", "https://evil.example/", "/\\evil"):
        r = app_client.get(f"/units/us?next={outside}", follow_redirects=False)
        assert r.headers["location"] == "/", outside
    r = app_client.get("/units/furlongs?next=/today", follow_redirects=False)
    assert r.headers["location"] == "/today" and "rso_units" not in r.cookies


@pytest.mark.parametrize("system", ["us", "metric"])
def test_the_launch_window_result_in_each_system(app_client: TestClient, system: str) -> None:
    from app.examples import example_plan

    plan = example_plan()
    plan["simulation"]["samples"] = 100
    plan["flight"]["surface_wind_ms"] = 3.0
    hours = [{"time": "2026-06-13T10:00:00Z", "wind": plan["wind"]}]
    page = app_client.get("/window").text
    form = {
        "csrf_token": _field(page, "csrf_token"),
        "plan": json.dumps(plan),
        "source": "hours",
        "hours": json.dumps({"hours": hours}),
    }
    app_client.cookies.set("rso_units", system)
    data = app_client.post("/window", data=form, headers={"accept": "application/json"})
    (hour,) = data.json()["window"]["hours"]
    r = app_client.post("/window", data=form)
    assert r.status_code == 200
    text = _shown(r.text)
    other = METRIC_NUMBERS if system == "us" else US_NUMBERS
    assert not other.findall(text), other.findall(text)
    assert not INTERNAL_KEY.findall(text), INTERNAL_KEY.findall(text)
    u = Units(system)  # type: ignore[arg-type]
    # The hour's row: surface wind, mean landing and the green zone's full size.
    wind = u.surface_wind(hour["surface_wind"]["speed_mph"] * 0.44704).split(" ")[0]
    landing = u.far(hour["mean_landing"]["range_m"]).split(" ")[0]
    ellipse = hour["green"]["ellipse"]
    length = u.far(2 * ellipse["semi_major_m"]).split(" ")[0]
    width = u.far(2 * ellipse["semi_minor_m"]).split(" ")[0]
    assert f"{wind} {landing} at {hour['mean_landing']['bearing_deg']:03.0f}" in text
    assert f"{length} × {width}" in text
    assert f"Surface wind ({u.surface_wind_unit})" in text and f"({u.far_unit}, deg true)" in text
