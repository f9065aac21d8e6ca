"""The data pack reads as the other pages do (issue 15): its times are "2026-06-13 11:00
UTC" (the exact ISO in the <time> element's attribute only), in the HTML page and on the
PDF's first page, and the footer has no dangling separator on any page."""

from __future__ import annotations

import io
import re
from typing import Any

import pypdf
from fastapi.testclient import TestClient

from tests.store.conftest import DAY_WIND

RAW_ISO = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d")


def _assessment(client: TestClient, plan: dict[str, Any]) -> tuple[str, str]:
    plan_id = client.post("/api/v1/plans", params={"name": "Pack"}, json=plan).json()["id"]
    body = {"wind": DAY_WIND, "launch_time": "2026-06-13T11:00:00Z"}
    r = client.post(f"/api/v1/plans/{plan_id}/assessments", json=body)
    assert r.status_code == 201, r.text
    a = r.json()["id"]
    decision = {"status": "go", "name": "C. Officer", "role": "RSO", "note": "briefed"}
    assert client.post(f"/api/v1/assessments/{a}/decisions", json=decision).status_code == 201
    return plan_id, a


def _words(html: str) -> str:
    """The page as read: no tags (the attributes keep the exact ISO), no scripts."""
    html = re.sub(r"<script.*?</script>", "", html, flags=re.S)
    return re.sub(r"<[^>]+>", " ", html)


def test_the_data_pack_page_writes_its_times_as_the_pages_do(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    _, a = _assessment(app_client, small_plan)
    html = app_client.get(f"/assessments/{a}/datapack").text
    words = _words(html)
    assert not RAW_ISO.search(words), RAW_ISO.findall(words)
    figures = html.split('id="figures"', 1)[1].split("</table>", 1)[0]
    assert "2026-06-13 11:00 UTC" in figures  # the launch time
    assert "2026-06-13 06:00 UTC to 2026-06-13 12:00 UTC" in figures  # the wind's validity
    assert re.search(r"valid\s+<time datetime=\"2026-06-13T06:00:00Z\">2026-06-13 06:00 UTC", html)
    decisions = html.split('id="decisions"', 1)[1].split("</table>", 1)[0]
    assert re.search(r'<time datetime="[^"]+">\d{4}-\d\d-\d\d \d\d:\d\d UTC</time>', decisions)
    lead = html.split('class="lead"', 1)[1].split("</p>", 1)[0]
    assert re.search(r"of <time datetime=\"[^\"]+\">\d{4}-\d\d-\d\d \d\d:\d\d UTC</time>", lead)
    # The JSON twin keeps the stored ISO.
    twin = app_client.get(f"/assessments/{a}/datapack.json").json()
    shown = {f["label"]: f["value"] for f in twin["figures"]}
    assert shown["Launch time"] == "2026-06-13T11:00:00Z"
    assert shown["Wind valid"] == "2026-06-13T06:00:00Z to 2026-06-13T12:00:00Z"
    # The links are the screen's: marked so print media leaves them out.
    assert 'class="downloads no-print" id="datapack-links"' in html
    assert 'id="datapack-pdf"' in html.split('id="datapack-links"', 1)[1].split("</p>", 1)[0]


def test_the_pdf_first_page_writes_its_times_as_the_pages_do(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    _, a = _assessment(app_client, small_plan)
    pdf = app_client.get(f"/api/v1/assessments/{a}/datapack.pdf?units=us").content
    text = pypdf.PdfReader(io.BytesIO(pdf)).pages[0].extract_text()
    assert "2026-06-13 11:00 UTC" in text  # the launch time
    assert re.search(r"Assessment \S+ of \d{4}-\d\d-\d\d \d\d:\d\d UTC", text), text[:400]
    assert not RAW_ISO.search(text), RAW_ISO.findall(text)


def test_no_footer_ends_in_a_dangling_separator(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id, a = _assessment(app_client, small_plan)
    # (the client carries the pages' CSRF token in its header: tests.conftest.with_csrf)
    refused = app_client.post("/calibration/profiles", data={"name": ""})
    assert refused.status_code == 422, refused.text[-500:]
    pages = {
        "GET page": app_client.get(f"/assessments/{a}/datapack").text,
        "POST page without a switch": refused.text,
    }
    for name, html in pages.items():
        footer = html.split('<footer class="site-footer">', 1)[1].split("</footer>", 1)[0]
        text = " ".join(_words(footer).split())
        assert text.startswith("RSO Planner") and "runs offline" in text, name
        assert not text.endswith("·") and "· ·" not in text, (name, text)
