"""The RSO reads words, not the code's (issue 15 point 8): warnings with a heading word and
no docs citation in the sentence, signed offsets as a size and a way ("1,017 ft S"), times
as "2026-06-13 09:00 UTC", the site's hemispheres and the atmosphere in words, through the
real app on a real SQLite file."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from markupsafe import Markup

from app.quantities import Units
from app.web import forms, unitsys
from tests.launchday.test_save_sign import _plan_with_features

US, METRIC = Units("us"), Units("metric")
WIND = Path(__file__).resolve().parents[1] / "fixtures" / "wind"


def _text(fragment: str) -> str:
    """What a person reads: tags gone (inline ones joined without a space), spaces folded."""
    inline = re.sub(r"</?(strong|span|small|time|em|a)\b[^>]*>", "", fragment)
    return html.unescape(re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", inline))).strip()


# -- a service's warning on a page ---------------------------------------------------------


@pytest.mark.parametrize(
    ("message", "shown", "cited"),
    [
        (
            "drift: 3 of 5 members end below site + apogee (7,000 ft AMSL): above their top "
            "each uses the extension as the control profile does (docs/model.md section 4)",
            "Descent drift: 3 of 5 members end below the site's elevation plus apogee "
            "(7,000 ft AMSL): above their top each uses the extension as the control profile "
            "does why?",
            "docs/model.md section 4",
        ),
        (
            "drift: speed on a line to a peak at 40,000 ft, zero at 60,000 ft; "
            "docs/model.md section 4)",
            "Descent drift: speed on a line to a peak at 40,000 ft, zero at 60,000 ft) why?",
            "docs/model.md section 4",
        ),
        (
            "ballistic: numeric point-mass trajectory (docs/model.md section 8; RK4, drag)",
            "Ballistic range: numeric point-mass trajectory (RK4, drag) why?",
            "docs/model.md section 8",
        ),
        (
            "ballistic: max_surface_wind_ms not computed",
            "Ballistic range: the largest surface wind for the nearest dwelling (the one that "
            "weathercocks the rocket to the largest launch angle) is not computed",
            None,
        ),
        ("no wind profile: no drift was run", "no wind profile: no drift was run", None),
    ],
)
def test_a_warning_in_the_rsos_words(message: str, shown: str, cited: str | None) -> None:
    page = unitsys.words(US, message)
    assert isinstance(page, Markup)
    assert _text(page) == shown
    assert "docs/" not in _text(page)
    if cited:
        assert f'title="Explained in the manual: {cited}">why?</small>' in page
    else:
        assert "why?" not in page


def test_a_metar_visibility_bound_is_a_long_distance_and_signs_are_words() -> None:
    # 10,000 m is 6.2 mi: a visibility reads in miles on a US page, not as 32,810 ft.
    assert _text(unitsys.words(US, "visibility more than 10,000 m (P prefix)")) == (
        "visibility more than 6 mi (P prefix)"
    )
    assert _text(unitsys.words(METRIC, "visibility less than 800 m (M prefix)")) == (
        "visibility less than 0.8 km (M prefix)"
    )
    assert _text(unitsys.words(US, "drift: site + apogee is 7,544 m AMSL")) == (
        "Descent drift: the site's elevation plus apogee is 24,750 ft AMSL"
    )
    # A wind reader's note: its heights with thousands separators; a code stays as it is.
    note = "39000 ft: 7799 means 199 kt or more; 2000 ft: from the level at 1000 ft in 2026"
    assert _text(unitsys.words(US, note)) == (
        "39,000 ft: 7799 means 199 kt or more; 2,000 ft: from the level at 1,000 ft in 2026"
    )
    rule = unitsys.rule_words(US, "NAR_HPR_SITE", "smallest site dimension >= 1,500 ft")
    assert _text(rule) == "Smallest site dimension at least 1,500 ft"


def test_a_rule_id_and_a_heading_word_together() -> None:
    page = unitsys.words(METRIC, "NAR_HPR_SITE (smallest site dimension): NOT met: 300 m.")
    assert page.startswith('<span class="rule" title="NAR_HPR_SITE">Smallest site dimension')


# -- the results page ----------------------------------------------------------------------


def test_the_results_page_writes_offsets_hemispheres_and_times(app_client: TestClient) -> None:
    plan = _plan_with_features(samples=200)
    plan["flight"]["launch_time"] = "2026-06-13T11:00:00Z"
    values = dict(forms.form_from_plan(plan).values)
    app_client.cookies.set("rso_units", "us")
    page = app_client.post("/assess", data=values).text
    answer = app_client.post("/assess.json", data=values).json()
    inputs = page.split("<h2>Inputs</h2>", 1)[1].split("</table>", 1)[0]
    text = _text(inputs)
    # The site is west of Greenwich: 2.58° W, never "-2.58000 E".
    assert "(51.45500° N, 2.58000° W)" in text and "-2.58" not in text
    assert "Launch time 2026-06-13 11:00 UTC" in text and "+00:00" not in text
    assert "toward 000° true" in text
    assert "rho0" not in text and "T0 " not in text
    assert "sea-level density 1.225 kg/m³" in text or "sea-level density 1.25 kg/m³" in text
    assert "(15.0 °C)" in text and "gravity 9.80665 m/s²" in text
    assert "Nearest dwelling not given: measured from the site's mapped dwellings" in text
    # The dispersion ellipses' centre: the mean landing is west and south of the site.
    ellipse = answer["drift"]["ellipses"][0]
    assert ellipse["center_east_m"] < 0 and ellipse["center_north_m"] < 0
    table = page.split('<table class="ellipses">', 1)[1].split("</table>", 1)[0]
    east = US.height_number(-ellipse["center_east_m"])
    north = US.height_number(-ellipse["center_north_m"])
    assert f'<td class="num">{east} W</td><td class="num">{north} S</td>' in table
    assert "centre E/W (ft)" in table and not re.search(r'<td class="num">-', table)
    # The findings: the severity and the landing share in words.
    findings = _text(page.split('<ol class="findings">', 1)[1].split("</ol>", 1)[0])
    assert "RSO judgement" in findings and "landing share" not in findings
    assert "0 % of the simulated landings on or near it" in findings
    # The ballistic method in words, not the plan's "paper".
    assert answer["ballistic"]["method"] == "paper"
    assert "Method the 2004 paper's range formula (no trajectory flown)" in _text(page)
    # The plots' words give the page's units, not km on a US page.
    assert "in km east and north" not in page and "in mi east and north" in page


# -- saved plans and the wind page ---------------------------------------------------------


def test_saved_times_and_landing_offsets(app_client: TestClient) -> None:
    plan = _plan_with_features(samples=100)
    plan["site"]["waiver"] = {
        "ceiling_m": 9_144.0,
        "valid_from": "2026-06-13T09:00:00Z",
        "valid_to": "2026-06-13T17:30:00Z",
    }
    plan_id = app_client.post("/api/v1/plans", json=plan).json()["id"]
    r = app_client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": plan["wind"]})
    assert r.status_code == 201, r.text
    landing = {"east_m": -120.0, "north_m": -310.0, "source": "gps"}
    aid = r.json()["id"]
    assert app_client.post(f"/api/v1/assessments/{aid}/landing", json=landing).status_code == 201
    app_client.cookies.set("rso_units", "metric")
    listing = app_client.get("/plans").text
    row = _text(listing.split("<tbody>", 1)[1].split("</tbody>", 1)[0])
    assert re.search(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", row), row
    assert not re.search(r"\d\dT\d\d:", row), row
    page = app_client.get(f"/plans/{plan_id}").text
    landings = _text(page.split('id="landings-table"', 1)[1].split("</table>", 1)[0])
    assert "120 m W, 310 m S" in landings and "-310" not in landings
    assert "GPS" in landings and " gps " not in f" {landings} "
    form = page.split('id="landing-form"', 1)[1].split("</form>", 1)[0]
    assert "East of the pad (m; west is negative)" in _text(form)
    assert '<option value="observed">seen from the field</option>' in form
    waiver = _text(page)
    assert "Window 2026-06-13 09:00 UTC to 2026-06-13 17:30 UTC" in waiver, waiver[:3000]


def test_the_wind_page_writes_its_times(app_client: TestClient) -> None:
    form = {
        "format": "f214",
        "date": "2026-06-13",
        "text": (WIND / "f214_bristol.txt").read_text(),
    }
    page = app_client.post("/wind", data=form).text
    validity = page.split('id="wind-validity">', 1)[1].split("</dd>", 1)[0]
    assert _text(validity) == "2026-06-13 09:00 UTC to 2026-06-13 15:00 UTC"
    assert '<time datetime="2026-06-13T09:00:00Z">' in validity
    assert "Temperature (°C)" in page and "degC" not in page
    wind = json.loads(
        html.unescape(
            page.split('id="wind-json"', 1)[1].split(">", 1)[1].split("</textarea>", 1)[0]
        )
    )
    assert wind["valid_from"] == "2026-06-13T09:00:00Z"  # the block keeps the API's form


# -- errors on the window page -------------------------------------------------------------


def test_a_pasted_plans_missing_block_and_an_offline_service_in_words(
    app_client: TestClient,
) -> None:
    line = unitsys.error_line(US, "plan.rocket", "Field required")
    assert _text(line) == "The plan's rocket: missing from the pasted plan"
    assert _text(unitsys.error_line(US, "name", "Field required")) == "Name: missing"
    offline = "the service cannot be reached (ConnectError: the laptop may be offline)"
    assert _text(unitsys.error_line(US, "service", offline)) == (
        "The forecast service: the service cannot be reached (the laptop may be offline)"
    )
    page = app_client.post("/window", data={"plan": "{}", "source": "hours", "hours": "x"})
    assert page.status_code == 422
    summary = _text(page.text.split('class="error-summary"', 1)[1].split("</div>", 1)[0])
    assert "The plan's rocket: missing from the pasted plan" in summary, summary
    assert "Plan rocket" not in summary and ": required" not in summary
