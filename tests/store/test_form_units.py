"""Lengths typed on the pages are read in the page's unit (issue 15): the calibration
page's correlation length in ft on a US page is the same stored metres as the metric post,
and a bad value is named in the unit typed."""

from __future__ import annotations

from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.units import FT
from tests.store.test_landing_pages import _csrf, _two_assessments


def _with_landings(client: TestClient, small_plan: dict[str, Any]) -> None:
    _, first, latest = _two_assessments(client, small_plan)
    for a, shift in ((first, 40.0), (latest, -60.0)):
        mean = client.get(f"/api/v1/assessments/{a}").json()["answer"]["drift"]["mean_landing"]
        r = client.post(
            f"/api/v1/assessments/{a}/landing",
            json={"east_m": mean["east_m"] + shift, "north_m": mean["north_m"], "source": "gps"},
        )
        assert r.status_code == 201, r.text


def test_the_correlation_length_in_ft_is_stored_as_the_same_metres(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    _with_landings(app_client, small_plan)
    posts = {
        "in ft": {"correlation_length": "2,500", "length_unit": "ft"},
        "in m": {"correlation_length": f"{2500 * FT:.4f}", "length_unit": "m"},
        "script": {"correlation_length_m": f"{2500 * FT:.4f}"},
    }
    for name, fields in posts.items():
        data = {"csrf_token": _csrf(app_client, "/calibration"), "name": name, **fields}
        r = app_client.post("/calibration/profiles", data=data, follow_redirects=False)
        assert r.status_code == 303, r.text
    profiles = app_client.get("/api/v1/error-profiles").json()
    stored = {p["name"]: p["correlation_length_m"] for p in profiles}
    assert stored["in ft"] == pytest.approx(762.0, abs=1e-3)  # 2,500 ft is 762 m exactly
    assert stored["in m"] == pytest.approx(stored["in ft"], abs=1e-3)
    assert stored["script"] == pytest.approx(stored["in ft"], abs=1e-3)

    # The list shows it in the page's unit (US by default), the metric page in metres.
    listed = app_client.get("/calibration").text.split('id="profiles-table"', 1)[1]
    assert "2,500 ft" in listed.split("</table>", 1)[0]
    app_client.get("/units/metric?next=/calibration")  # the footer's switch (a cookie)
    metric = app_client.get("/calibration").text
    form_html = metric.split('id="profile-form"', 1)[1].split("</form>", 1)[0]
    assert 'name="length_unit" value="m"' in form_html
    assert 'Correlation length <span class="unit">(m)</span>' in form_html


def test_a_bad_correlation_length_is_named_in_the_unit_typed(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    _with_landings(app_client, small_plan)
    for typed, unit, words in (
        ("far", "ft", "'far': a length in ft"),
        ("400000", "ft", "at most 328,084 ft"),
        ("-3", "m", "-3 m: more than 0 and at most 100,000 m"),
    ):
        if unit == "m":
            app_client.get("/units/metric?next=/calibration")  # a metric page's form
        data = {"csrf_token": _csrf(app_client, "/calibration"), "name": "x"}
        data |= {"correlation_length": typed, "length_unit": unit}
        r = app_client.post("/calibration/profiles", data=data, follow_redirects=False)
        assert r.status_code == 422, typed
        summary = r.text.split('class="error-summary"', 1)[1].split("</div>", 1)[0]
        assert words in summary.replace("&#39;", "'"), summary
        assert f'value="{typed}"' in r.text  # kept as typed
        assert f'<span class="unit">({unit})</span>' in r.text
    assert app_client.get("/api/v1/error-profiles").json() == []


def test_the_landing_form_reads_east_and_north_in_the_page_unit(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id, first, latest = _two_assessments(app_client, small_plan)
    page = f"/plans/{plan_id}"
    form_html = app_client.get(page).text.split('id="landing-form"', 1)[1].split("</form>")[0]
    assert 'name="length_unit" value="ft"' in form_html  # a US page by default
    assert 'East of the pad <span class="unit">(ft; west is negative)</span>' in form_html

    # 100 ft east, 50 ft south on the US page is the same landing as the metre post.
    typed = {"east": "100", "north": "-50", "length_unit": "ft", "source": "observed"}
    r = app_client.post(
        f"/assessments/{first}/landing",
        data={"csrf_token": _csrf(app_client, page), **typed},
        follow_redirects=False,
    )
    assert r.status_code == 303, r.text[-2000:]
    metres = {"east_m": f"{100 * FT}", "north_m": f"{-50 * FT}", "source": "observed"}
    r = app_client.post(
        f"/assessments/{latest}/landing",
        data={"csrf_token": _csrf(app_client, page), **metres},
        follow_redirects=False,
    )
    assert r.status_code == 303, r.text[-2000:]
    landings = {
        x["assessment_id"]: x for x in app_client.get(f"/api/v1/plans/{plan_id}/landings").json()
    }
    assert landings[first]["east_m"] == pytest.approx(30.48)
    assert landings[first]["north_m"] == pytest.approx(-15.24)
    assert landings[first]["east_m"] == pytest.approx(landings[latest]["east_m"])
    assert landings[first]["north_m"] == pytest.approx(landings[latest]["north_m"])

    # A bad value is named as the form's field, in the unit typed, the field marked.
    bad = {"east": "far", "north": "3", "length_unit": "ft", "source": "observed"}
    bad["supersedes"] = landings[first]["id"]
    r = app_client.post(
        f"/assessments/{first}/landing", data={"csrf_token": _csrf(app_client, page), **bad}
    )
    assert r.status_code == 422
    assert 'data-field="east"' in r.text and "a length in ft" in r.text.replace("&#39;", "'")
    east_input = r.text.split('id="l-east"', 1)[1].split(">", 1)[0]
    assert 'aria-invalid="true"' in east_input and 'value="far"' in east_input
