"""The pages of issue 13 through the app: a landing recorded on a chosen (not only the
latest) assessment from the plan page, and the calibration page's save-profile form."""

from __future__ import annotations

import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.store.conftest import DAY_WIND
from tests.store.test_landings import _plan


def _csrf(client: TestClient, page: str) -> str:
    match = re.search(r'name="csrf_token" value="([0-9a-f]+)"', client.get(page).text)
    assert match
    return match.group(1)


def _two_assessments(client: TestClient, small_plan: dict[str, Any]) -> tuple[str, str, str]:
    plan_id = client.post("/api/v1/plans", json=_plan(small_plan, 100)).json()["id"]
    ids = []
    for _ in range(2):
        r = client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": DAY_WIND})
        assert r.status_code == 201, r.text
        ids.append(r.json()["id"])
    return plan_id, ids[0], ids[1]


def test_the_plan_page_records_a_landing_on_the_assessment_chosen(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id, first, latest = _two_assessments(app_client, small_plan)
    page = f"/plans/{plan_id}"
    html = app_client.get(page).text
    # Each assessment's row links to the form on itself; the form defaults to the latest.
    for a in (first, latest):
        assert f'href="/plans/{plan_id}?landing_on={a}#landing-form"' in html
    assert f'action="/assessments/{latest}/landing"' in html

    chosen = f"{page}?landing_on={first}"
    created = app_client.get(f"/api/v1/assessments/{first}").json()["created_at"]
    html = app_client.get(chosen).text
    form_html = html.split('id="landing-form"', 1)[0].rsplit("<form", 1)[1]
    assert f'action="/assessments/{first}/landing"' in form_html
    # The page shows the assessment's time as the pages do ("2026-12-16 04:12 UTC"),
    # with the stored instant in the <time> element.
    shown = created[:10] + " " + created[11:16] + " UTC"
    assert re.search(
        r"On the assessment of\s+<time datetime=\""
        + re.escape(created)
        + r"\">"
        + re.escape(shown),
        html,
    ), shown

    # A failed form keeps the chosen assessment (not the latest) and names the field.
    bad = {"csrf_token": _csrf(app_client, chosen), "source": "observed", "north_m": "5"}
    r = app_client.post(f"/assessments/{first}/landing", data=bad, follow_redirects=False)
    assert r.status_code == 422 and "east_m" in r.text
    assert f'action="/assessments/{first}/landing"' in r.text

    good = {"csrf_token": _csrf(app_client, chosen), "source": "observed", "east_m": "12"}
    good["north_m"] = "-7"
    r = app_client.post(f"/assessments/{first}/landing", data=good, follow_redirects=False)
    assert r.status_code == 303, r.text
    (landing,) = app_client.get(f"/api/v1/plans/{plan_id}/landings").json()
    assert landing["assessment_id"] == first and landing["east_m"] == 12.0

    # The chosen assessment's landing in force must be superseded by the next one on it;
    # the latest assessment has none yet.
    assert 'name="supersedes" required' in app_client.get(chosen).text
    assert 'name="supersedes"' not in app_client.get(page).text.split('id="landing-form"')[1]

    r = app_client.get(f"{page}?landing_on=nope")
    assert r.status_code == 404 and "landing_on" in r.text


def test_the_calibration_page_saves_the_fit_as_a_profile(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id, first, latest = _two_assessments(app_client, small_plan)
    for a, shift in ((first, 40.0), (latest, -60.0)):
        mean = app_client.get(f"/api/v1/assessments/{a}").json()["answer"]["drift"]
        mean = mean["mean_landing"]
        r = app_client.post(
            f"/api/v1/assessments/{a}/landing",
            json={"east_m": mean["east_m"] + shift, "north_m": mean["north_m"], "source": "gps"},
        )
        assert r.status_code == 201, r.text
    html = app_client.get("/calibration").text
    assert "No profile saved." in html and 'id="fit-factors"' in html
    fit = app_client.get("/api/v1/calibration").json()["fit"]
    form_html = html.split('id="profile-form"', 1)[1].split("</form>", 1)[0]
    # The fitted k_random, and the defaults of the factors two flights cannot identify.
    assert f'name="k_random" value="{fit["k_random"]:.4g}"' in form_html
    assert 'name="k_variability" value="1"' in form_html
    # The length in the page's unit (US by default): 1,000 m is 3,281 ft.
    assert 'name="correlation_length" value="3281"' in form_html
    assert 'name="length_unit" value="ft"' in form_html

    token = _csrf(app_client, "/calibration")
    bad = {"csrf_token": token, "name": "club", "k_random": "lots", "correlation_length": "0"}
    bad["length_unit"] = "ft"
    r = app_client.post("/calibration/profiles", data=bad, follow_redirects=False)
    assert r.status_code == 422
    assert 'data-field="correlation_length"' in r.text and "at most 328,084 ft" in r.text
    assert 'aria-invalid="true"' in r.text.split('id="p-len"', 1)[1].split(">", 1)[0]
    assert 'value="lots"' in r.text  # the typed value is kept, never silently changed
    assert app_client.get("/api/v1/error-profiles").json() == []

    no_csrf = {"name": "club", "k_random": "1.2"}
    r = app_client.post("/calibration/profiles", data=no_csrf, follow_redirects=False)
    assert r.status_code in (400, 403)

    good = {
        "csrf_token": token,
        "name": "club 2026",
        "k_random": "1.25",
        "k_variability": "1",
        "correlation_length_m": "1000",
    }
    r = app_client.post("/calibration/profiles", data=good, follow_redirects=False)
    assert r.status_code == 303 and r.headers["location"].endswith("#profiles")
    (profile,) = app_client.get("/api/v1/error-profiles").json()
    assert profile["name"] == "club 2026" and profile["k_random"] == pytest.approx(1.25)
    assert profile["fit"]["flights"] == 2 and profile["fit"]["given"]["k_random"] == 1.25
    listed = app_client.get("/calibration").text.split('id="profiles-table"', 1)[1]
    assert "club 2026" in listed.split("</table>", 1)[0]

    again = {**good, "csrf_token": _csrf(app_client, "/calibration")}
    r = app_client.post("/calibration/profiles", data=again, follow_redirects=False)
    assert r.status_code == 422 and "never change" in r.text
