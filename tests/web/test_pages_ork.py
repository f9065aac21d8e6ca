"""The form's "Read an OpenRocket file" through the real app (no browser): the file's
values fill and mark the form, the rest is kept as typed, the notes are listed, and the
plan assessed from the form keeps rocket.source, the drag curve and the geometry."""

from __future__ import annotations

import hashlib
import json
import re
from html.parser import HTMLParser
from typing import Any

from fastapi.testclient import TestClient

from app.units import INCH
from app.web import forms
from tests.formats.ork_fixtures import Design, ork_bytes


class _Form(HTMLParser):
    """The values a browser would send for the form: inputs, the selected options, the
    ticked boxes and the text areas (file inputs left out)."""

    def __init__(self) -> None:
        super().__init__()
        self.values: dict[str, str] = {}
        self._select: str | None = None
        self._first: str | None = None
        self._area: str | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = {k: v or "" for k, v in attrs}
        name = a.get("name")
        if tag == "input" and name and "__ROW__" not in name:
            kind = a.get("type", "text")
            if kind in {"text", "hidden"} or (kind == "checkbox" and "checked" in a):
                self.values[name] = a.get("value", "on" if kind == "checkbox" else "")
        elif tag == "select" and name:
            self._select, self._first = name, None
        elif tag == "option" and self._select:
            if self._first is None:
                self._first = a.get("value", "")
                self.values.setdefault(self._select, self._first)
            if "selected" in a:
                self.values[self._select] = a.get("value", "")
        elif tag == "textarea" and name:
            self._area = name
            self.values[name] = ""

    def handle_endtag(self, tag: str) -> None:
        if tag == "select":
            self._select = None
        elif tag == "textarea":
            self._area = None

    def handle_data(self, data: str) -> None:
        if self._area:
            self.values[self._area] += data


def _form_values(page: str) -> dict[str, str]:
    start = page.index('<form method="post" action="/assess"')
    parser = _Form()
    parser.feed(page[start : page.index("</form>", start)])
    return parser.values


def _read(client: TestClient, values: dict[str, str], data: bytes) -> Any:
    return client.post(
        "/form/ork",
        data=values,
        files={"ork_file": ("K rocket.ork", data, "application/octet-stream")},
    )


def test_the_file_fills_and_marks_the_form(client: TestClient) -> None:
    values = _form_values(client.get("/").text)
    values["site_name"] = "Typed site"
    data = ork_bytes(Design())
    r = _read(client, values, data)
    assert r.status_code == 200, r.text
    page = r.text
    filled = _form_values(page)
    assert filled["rocket_name"] == "Test K rocket"
    # in the mass unit the form has (lb on a US form)
    assert filled["rocket_mass"] == f"{5.5 / 0.45359237:.3f}" and filled["rocket_mass_unit"] == "lb"
    assert filled["rocket_body_diameter"] == "4"  # 0.1016 m
    assert filled["flight_apogee"] == f"{2500 / 0.3048:.1f}"
    assert filled["drogue_way"] == "size" and filled["drogue_cd"] == "0.8"
    assert filled["site_name"] == "Typed site"  # not in the file: kept as typed
    marked = set(re.findall(r'class="from-file" id="m-([^"]+)"', page))
    assert {"rocket_mass", "flight_apogee", "site_lat", "drogue_way", "main_cd"} <= marked
    assert "site_name" not in marked
    assert 'id="ork-notes"' in page and "Cd &#39;auto&#39; read as 0.8" in page
    extras = json.loads(filled["plan_extras"])
    assert extras["rocket.source"]["sha256"] == hashlib.sha256(data).hexdigest()
    assert extras["rocket.drag_curve"][0][0] < 0.05
    # no curve in a 1.10 file: the motor's place waits in its field for the .eng
    assert "motor" not in extras
    assert filled["motor_position"] == f"{1.51 / INCH:.3f}" and "motor_position" in marked
    assert f"aft end {1.51 / 0.0254:.3f} in from the nose" in page and "upload its .eng" in page
    # the shape is in its fields now (marked as from the file), not carried unseen
    assert "rocket.geometry" not in extras and filled["geometry_fin_count"] == "4"
    assert "geometry_fin_count" in marked
    # the plan made from the form keeps where the rocket came from
    plan, _state = forms.plan_from_form(filled)
    assert plan.rocket.source is not None and plan.rocket.source.file_name == "K rocket.ork"
    assert plan.rocket.geometry is not None and plan.rocket.geometry.fin_count == 4
    assert plan.rocket.drag_curve == extras["rocket.drag_curve"]
    r = client.post("/assess.json", data=filled)
    assert r.status_code == 200, r.text


def test_a_broken_file_is_marked_on_the_file_field(client: TestClient) -> None:
    values = _form_values(client.get("/").text)
    r = _read(client, values, b"not an ork")
    assert r.status_code == 422
    assert 'id="e-ork_file"' in r.text and "not XML" in r.text
    assert _form_values(r.text)["rocket_mass"] == values["rocket_mass"]  # nothing lost


def test_an_unknown_configuration_is_marked_on_its_field(client: TestClient) -> None:
    values = _form_values(client.get("/").text)
    values["ork_configuration"] = "M9000"
    r = _read(client, values, ork_bytes(Design()))
    assert r.status_code == 422
    assert 'id="e-ork_configuration"' in r.text and "K1000-14" in r.text


def test_json_twin(client: TestClient) -> None:
    r = client.post(
        "/form/ork",
        files={"ork_file": ("k.ork", ork_bytes(Design()), "application/octet-stream")},
        headers={"accept": "application/json"},
    )
    assert r.status_code == 200 and r.json()["plan"]["rocket"]["dry_mass_kg"] == 5.5
