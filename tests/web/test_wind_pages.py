"""The wind page: paste or upload, the profile read back as a table (real app, real forms)."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

from fastapi.testclient import TestClient

from app.examples import example_plan
from app.web import unitsys

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"


def _csrf(client: TestClient, path: str) -> str:
    page = client.get(path)
    assert page.status_code == 200
    match = re.search(r'name="csrf_token" value="([^"]+)"', page.text)
    assert match, "the form carries a CSRF token"
    return match.group(1)


def test_paste_f214_shows_the_table_source_and_validity(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    text = (FIXTURES / "f214_bristol.txt").read_text()
    page = client.post("/wind", data={"csrf_token": token, "format": "f214", "text": text})
    assert page.status_code == 200, page.text
    # In the page's units (US by default: ft, as the F214 gives them).
    rows = re.findall(r"<tr>\s*<td class=\"num\">([\d,]+)</td>", page.text)
    assert rows == ["24,000", "18,000", "10,000", "5,000", "2,000", "1,000"]
    assert "F214 text, 6 levels, valid 09-15 UTC 2026-06-13" in page.text
    assert (
        '<time datetime="2026-06-13T09:00:00Z">2026-06-13 09:00 UTC</time> to '
        '<time datetime="2026-06-13T15:00:00Z">2026-06-13 15:00 UTC</time>'
    ) in page.text
    assert "VRB" in page.text and "direction 220 deg taken from the level at 1000 ft" in page.text


def test_upload_fb_file(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    page = client.post(
        "/wind",
        data={"csrf_token": token, "format": "fb", "station": "DEN", "date": "2026-06-12"},
        files={"file": ("fb.txt", (FIXTURES / "fb_kwno_121200.txt").read_bytes(), "text/plain")},
    )
    assert page.status_code == 200, page.text
    assert 'id="wind-station-read">DEN<' in page.text
    assert "199 kt or more" in page.text


def test_bad_station_is_shown_on_the_form(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    text = (FIXTURES / "fb_kwno_121200.txt").read_text()
    page = client.post(
        "/wind", data={"csrf_token": token, "format": "fb", "station": "SFO", "text": text}
    )
    assert page.status_code == 422
    assert "SFO not found in the bulletin" in page.text
    assert (
        'id="wind-station" name="station" maxlength="100" value="SFO" aria-invalid="true"'
        in page.text
    )
    assert "FT  3000" in page.text  # the pasted text is kept


def test_json_twin(client: TestClient) -> None:
    token = _csrf(client, "/wind")
    text = (FIXTURES / "profile_m_ms.csv").read_text()
    answer = client.post(
        "/wind",
        data={"csrf_token": token, "format": "csv", "text": text},
        headers={"Accept": "application/json"},
    )
    assert answer.status_code == 200
    data = answer.json()
    assert data["wind"]["speed_unit"] == "ms" and len(data["table"]) == 4


def test_form_without_csrf_is_refused(client: TestClient) -> None:
    no_token = {"X-CSRF-Token": ""}  # this client otherwise sends the token it was given
    page = client.post("/wind", data={"format": "f214", "text": "24 270 45"}, headers=no_token)
    assert page.status_code in (400, 403)


def test_assess_a_saved_plan_with_the_parsed_wind(client: TestClient, plan: dict) -> None:  # type: ignore[type-arg]
    saved = client.post("/api/v1/plans?name=Field%20day", json=plan)
    assert saved.status_code == 201, saved.text
    plan_id = saved.json()["id"]
    token = _csrf(client, "/wind")
    text = (FIXTURES / "f214_bristol.txt").read_text()
    page = client.post("/wind", data={"csrf_token": token, "format": "f214", "text": text})
    form = re.search(
        rf'<form method="post" action="/plans/{plan_id}/assessments".*?</form>', page.text, re.S
    )
    assert form, "a button to assess the saved plan with this wind"
    fields = dict(re.findall(r'<input type="hidden" name="(\w+)" value="([^"]*)"', form.group(0)))
    assert fields["wind_format"] == "json"
    fields = {k: html.unescape(v) for k, v in fields.items()}
    fields["launch_time"] = "2026-06-13T11:00"
    result = client.post(f"/plans/{plan_id}/assessments", data=fields, follow_redirects=True)
    assert result.status_code == 200, result.text[:2000]
    record = client.get(f"/api/v1/plans/{plan_id}/record").json()
    [assessment] = record["assessments"]
    assert assessment["wind_source"] == "F214 text, 6 levels, valid 09-15 UTC 2026-06-13"


def test_window_page_names_the_bad_field_under_its_form_field(client: TestClient) -> None:
    """A bad plan or hours is a 422 on the form field it came in: pydantic's fields under
    ``plan.`` / ``hours.``, anything else on the form field itself."""
    token = _csrf(client, "/window")
    plan = {"site": {"elevation_m": "high"}}
    form = {"csrf_token": token, "plan": json.dumps(plan), "source": "hours", "hours": "{}"}
    accept = {"accept": "application/json"}

    def errors(**changes: str) -> dict[str, str]:
        page = client.post("/window", data={**form, **changes}, headers=accept)
        assert page.status_code == 422, page.text
        return {e["field"]: e["message"] for e in page.json()["errors"]}

    assert "plan.site.elevation_m" in errors() and "plan.rocket" in errors()
    bad_json = "not valid JSON: Expecting value at line 1 column 4 (character 3)"
    assert errors(plan="[1,") == {"plan": bad_json}
    [(field, message)] = errors(plan="1" * 5000).items()  # json's integer digit limit
    assert field == "plan" and "4300 digits" in message
    good = json.dumps(example_plan())
    assert errors(plan=good) == {"hours.hours": "required"}
    bad_wind = json.dumps({"hours": [{"time": "2026-06-13T12:00:00Z", "wind": {"levels": []}}]})
    assert list(errors(plan=good, hours=bad_wind)) == ["hours.hours.0.wind.levels"]


def test_window_page_says_each_warning_once(client: TestClient) -> None:
    """The window page shows the hours' warnings: one said by every hour once above the
    table, one of a single hour on its row; the answer keeps every hour's full list."""
    plan = example_plan()
    wind = plan["wind"]
    high = {**wind, "levels": [lv for lv in wind["levels"] if lv["altitude"] >= 2000]}
    hours = [
        {"time": "2026-06-13T10:00:00Z", "wind": wind},
        {"time": "2026-06-13T11:00:00Z", "wind": high},  # no level near the ground
    ]
    form = {
        "csrf_token": _csrf(client, "/window"),
        "plan": json.dumps(plan),
        "source": "hours",
        "hours": json.dumps({"hours": hours}),
    }
    data = client.post("/window", data=form, headers={"accept": "application/json"}).json()
    first, second = (h["warnings"] for h in data["window"]["hours"])
    unknown = [w for w in second if w.startswith("surface wind unknown")]
    assert len(unknown) == 1 and unknown[0] not in first
    every = [w for w in first if w in second]
    own = [[w for w in first if w not in every], [w for w in second if w not in every]]
    assert every and data["warnings"] == {"every_hour": every, "by_hour": own}
    assert unknown[0] in own[1]

    page = client.post("/window", data=form)
    assert page.status_code == 200, page.text
    text = html.unescape(page.text)
    listed = re.search(r'<ul id="window-warnings">(.*?)</ul>', text, re.S)
    # Each in the page's words and units (US by default; the answer keeps the SI text).
    shown = [html.unescape(str(unitsys.words(unitsys.Units("us"), w))) for w in every]
    assert listed and re.findall(r"<li>(.*?)</li>", listed.group(1)) == shown
    for w in shown:
        assert text.count(w) == 1  # not repeated on each row
    rows = re.findall(r'<tr class="status-\w+">(.*?)</tr>', text, re.S)
    assert len(rows) == 2 and "surface wind unknown" not in rows[0]
    assert (
        f"warning: {html.unescape(str(unitsys.words(unitsys.Units('us'), unknown[0])))}" in rows[1]
    )


def test_upload_is_read_as_the_api_reads_it(client: TestClient) -> None:
    """The page's upload goes through the API's read_upload: a binary file is refused on
    ``file`` (it was decoded as Latin-1 and failed as F214 text)."""
    page = client.post(
        "/wind",
        data={"csrf_token": _csrf(client, "/wind"), "format": "f214"},
        files={"file": ("upload.txt", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "text/plain")},
        headers={"accept": "application/json"},
    )
    assert page.status_code == 422, page.text
    [error] = page.json()["errors"]
    assert error["field"] == "file" and error["message"].startswith("not a text file")
