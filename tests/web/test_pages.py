"""The pages, server side: every page and its JSON twin, the form round trip, bad input kept
and marked, autoescaping, and the offline assets (through the real app, TestClient)."""

from __future__ import annotations

import html
import json
import math
import re
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.examples import example_plan
from app.schemas.plan import Plan
from app.units import STATUTE_MILE
from app.web import forms, unitsys
from app.web.middleware import CONTENT_SECURITY_POLICY


def example_form() -> dict[str, str]:
    return dict(forms.form_from_plan(example_plan()).values)


def embedded_json(page: str, element_id: str) -> dict[str, Any]:
    pattern = rf'<script type="application/json" id="{element_id}">(.*?)</script>'
    match = re.search(pattern, page, re.S)
    assert match, f"the page embeds #{element_id} as JSON"
    data: dict[str, Any] = json.loads(match.group(1))
    return data


def figures_of(page: str) -> dict[str, Any]:
    return embedded_json(page, "figures-data")


def plan_json_of(page: str) -> str:
    match = re.search(r'name="plan_json" value="([^"]*)"', page)
    assert match, "the results page carries its plan"
    return html.unescape(match.group(1))


def field_tag(page: str, name: str) -> str:
    match = re.search(rf'<(?:input|select|textarea)[^>]*\bname="{re.escape(name)}"[^>]*>', page)
    assert match, f"no field {name} on the page"
    return match.group(0)


def field_value(page: str, name: str) -> str:
    match = re.search(r'value="([^"]*)"', field_tag(page, name))
    return html.unescape(match.group(1)) if match else ""


def error_text(page: str, name: str) -> str:
    match = re.search(rf'<span class="field-error" id="e-{re.escape(name)}">(.*?)</span>', page)
    return html.unescape(match.group(1)) if match else ""


# --- the form --------------------------------------------------------------------------


def test_form_opens_filled_with_the_example(client: TestClient) -> None:
    response = client.get("/")
    assert response.status_code == 200
    page = response.text
    assert 'value="BROHP 2006 spreadsheet example"' in field_tag(page, "site_name")
    assert 'value="24000"' in field_tag(page, "flight_apogee")
    assert 'value="750"' in field_tag(page, "site_elevation")
    assert 'value="60"' in field_tag(page, "main_diameter")
    # the F214 table: seven levels, the VRB tick on 2,000 ft
    assert len(re.findall(r'name="wind_altitude_\d+"', page)) == 7
    assert "checked" in field_tag(page, "wind_variable_4")
    # every labelled number field says its unit
    for label in ("(ft AMSL)", "(in)", "(sq in)", "(ft AGL)", "(kt)", "(deg true)"):
        assert label in page
    assert "<details" in page and "Atmosphere" in page


def test_form_has_a_json_twin(client: TestClient) -> None:
    twin = client.get("/", headers={"Accept": "application/json"})
    assert twin.status_code == 200
    assert twin.json()["plan"] == example_plan()
    assert client.get("/index.json").json() == twin.json()
    # The first page shows the example's own answer: the same one the API gives.
    api = client.post("/api/v1/assess", json=example_plan()).json()
    assert twin.json()["answer"] == api


def test_first_page_shows_the_example_answer(client: TestClient) -> None:
    page = html.unescape(client.get("/").text)
    api = client.post("/api/v1/assess", json=example_plan()).json()
    words = {"go": "GO", "no_go": "NO GO", "judgement": "RSO JUDGEMENT"}[api["decision"]["status"]]
    assert f"Example as it stands: {words}" in page
    # each finding in the page's words and units (the form's labels for plan paths)
    us = unitsys.Units("us")
    for finding in api["decision"]["findings"]:
        shown = html.unescape(re.sub(r"<[^>]+>", "", str(unitsys.words(us, finding["message"]))))
        assert shown in re.sub(r"<[^>]+>", "", page)
    assert "flight.surface_wind_ms" not in page


def test_pages_link_only_to_this_server(client: TestClient) -> None:
    form = client.get("/").text
    results = client.post("/assess", data=example_form()).text
    for page in (form, results):
        refs = re.findall(r'(?:src|href|action)="([^"]*)"', page)
        assert refs
        assert all(ref.startswith(("/", "#", "data:")) for ref in refs), refs


def _significant(value: str) -> float:
    return float(f"{float(value):.5g}")


@pytest.mark.parametrize("system", ["us", "metric"])
def test_form_round_trip_gives_the_example_plan(plan: dict[str, Any], system: str) -> None:
    state = forms.form_from_plan(plan, system)  # type: ignore[arg-type]
    parsed, _ = forms.plan_from_form(state.values)
    expected = Plan.model_validate(plan)
    got = parsed.model_dump()
    want = expected.model_dump()
    if system == "metric":  # the wind table in m and m/s, to 1 m and 0.1 m/s
        got.pop("wind"), want.pop("wind")
    # the form writes 750 ft (8 kg as 17.637 lb) and reads it back: the SI value may differ
    # within the field's step (5 significant digits here)
    assert json.loads(json.dumps(got), parse_float=_significant) == json.loads(
        json.dumps(want), parse_float=_significant
    )


def test_form_round_trip_of_every_way_and_unit(plan: dict[str, Any]) -> None:
    plan["site"].update({"lat": 51.45, "lon": -2.58, "distance_to_nearest_dwelling_m": 4000.0})
    plan["rocket"]["drogue"] = {"descent_rate_ms": 24.384}  # 80 ft/s
    plan["rocket"]["main"] = {"cd_area_m2": 0.9290304}  # 10 sq ft
    plan["flight"].update(
        {
            "launch_time": "2026-06-13T11:00:00Z",
            "burnout_velocity_ms": 300.0,
            "launch_azimuth_deg": 90.0,
        }
    )
    plan["wind"].update({"speed_unit": "ms", "direction": "toward", "altitude_unit": "m"})
    # a wind in m and m/s is shown in a metric form as it is (a US form: in ft and kt)
    state = forms.form_from_plan(plan, "metric")
    assert state.value("drogue_way") == "rate" and state.value("drogue_rate") == "24.4"
    assert state.value("main_way") == "cd_area" and state.value("main_cd_area") == "0.929"
    assert state.value("wind_altitude_0") == "24000" and state.value("wind_speed_0") == "25"
    assert forms.form_from_plan(plan).value("wind_altitude_0") == "78740"
    state = forms.form_from_plan(plan)
    assert state.value("drogue_way") == "rate" and state.value("drogue_rate") == "80"
    assert state.value("main_way") == "cd_area" and state.value("main_cd_area") == "10"
    assert state.value("flight_launch_time") == "2026-06-13T11:00"
    parsed, _ = forms.plan_from_form(state.values)
    assert parsed.rocket.drogue is not None and parsed.rocket.main is not None
    assert parsed.rocket.drogue.descent_rate_ms == pytest.approx(24.384)
    assert parsed.rocket.main.cd_area_m2 == pytest.approx(0.9290304)
    assert parsed.site.distance_to_nearest_dwelling_m == pytest.approx(4000.0, abs=0.02)
    assert parsed.flight.launch_time is not None
    assert parsed.flight.launch_time.isoformat() == "2026-06-13T11:00:00+00:00"
    assert parsed.site.lat == 51.45 and parsed.site.lon == -2.58
    assert parsed.wind is not None
    assert (parsed.wind.speed_unit, parsed.wind.direction, parsed.wind.altitude_unit) == (
        "kt",
        "toward",
        "ft",
    )
    assert parsed.wind.levels[0].altitude == 78740  # 24,000 m to the foot


def test_form_units_convert_to_si() -> None:
    values = example_form()
    values.update({"rocket_mass": "20", "rocket_mass_unit": "lb", "flight_apogee": "10 000"})
    parsed, _ = forms.plan_from_form(values)
    assert parsed.rocket.dry_mass_kg == pytest.approx(20 * 0.45359237)
    assert parsed.flight.apogee_m_agl == pytest.approx(3048.0)
    assert parsed.rocket.body_diameter_m == pytest.approx(3 * 0.0254)
    assert parsed.rocket.fin_area_m2 == pytest.approx(18 * 0.0254**2)
    assert parsed.atmosphere.lapse_k_per_m == pytest.approx(0.008)


def test_blank_optional_fields_take_the_defaults() -> None:
    values = example_form()
    for name in ("atm_rho0", "atm_t0_k", "atm_lapse_k_per_km", "sim_samples", "sim_layer"):
        values[name] = ""
    parsed, _ = forms.plan_from_form(values)
    assert parsed.atmosphere.rho0_kgm3 == 1.225 and parsed.atmosphere.lapse_k_per_m == 0.008
    assert parsed.simulation.samples == 2000


def test_an_added_empty_wind_row_is_ignored_and_rows_keep_their_numbers() -> None:
    values = example_form()
    del values["wind_altitude_3"], values["wind_direction_3"], values["wind_speed_3"]
    values.update({"wind_altitude_9": "", "wind_direction_9": "", "wind_speed_9": ""})
    values.update({"wind_altitude_12": "30000", "wind_direction_12": "45", "wind_speed_12": "30"})
    parsed, _ = forms.plan_from_form(values)
    assert parsed.wind is not None
    assert [lv.altitude for lv in parsed.wind.levels] == [
        24000,
        18000,
        10000,
        2000,
        1000,
        0,
        30000,
    ]


# --- the results page and its twin -----------------------------------------------------


def test_results_page_shows_the_decision_first_then_the_plots(client: TestClient) -> None:
    response = client.post("/assess", data=example_form())
    assert response.status_code == 200
    page = response.text
    decision = page.index('id="decision"')
    assert decision < page.index('data-figure="zones"') < page.index("±3 sigma")
    figures = figures_of(page)
    assert {"zones", "wind_speed", "wind_heading", "descent_time", "descent_speed"} <= set(figures)
    zones = figures["zones"]
    assert zones["layout"]["yaxis"]["scaleanchor"] == "x"
    roles = [trace["meta"]["role"] for trace in zones["data"]]
    assert {"landing", "mean_landing", "apogee", "site"} <= set(roles)
    landing = next(t for t in zones["data"] if t["meta"]["role"] == "landing")
    assert len(landing["x"]) == example_plan()["simulation"]["samples"]
    model = client.post("/assess.json", data=example_form()).json()["drift"]["model_version"]
    assert f"model {html.escape(model)}" in page
    assert "seed 1" in page


def test_results_json_twin_is_exactly_the_api_answer(client: TestClient) -> None:
    values = example_form()
    parsed, _ = forms.plan_from_form(values)
    api = client.post("/api/v1/assess", json=parsed.model_dump(mode="json"))
    assert api.status_code == 200
    twin = client.post("/assess.json", data=values)
    assert twin.status_code == 200
    assert twin.json() == api.json()
    by_accept = client.post("/assess", data=values, headers={"Accept": "application/json"})
    assert by_accept.json() == api.json()


def test_results_page_draws_what_the_twin_answers(client: TestClient) -> None:
    values = example_form()
    drift = client.post("/assess.json", data=values).json()["drift"]
    # the figures speak the page's unit system: the setting's (US: mi) or the switch's
    for choice, far, far_si in ((None, "mi", STATUTE_MILE), ("metric", "km", 1000.0)):
        form = values if choice is None else {**values, "units": choice}
        figures = figures_of(client.post("/assess", data=form).text)
        zones = figures["zones"]
        mean = next(t for t in zones["data"] if t["meta"]["role"] == "mean_landing")
        assert mean["x"][0] == pytest.approx(drift["mean_landing"]["east_m"] / far_si, abs=1e-4)
        assert mean["y"][0] == pytest.approx(drift["mean_landing"]["north_m"] / far_si, abs=1e-4)
        assert zones["layout"]["xaxis"]["title"]["text"] == f"east ({far})"


def test_results_page_carries_its_plan_and_edit_brings_it_back(client: TestClient) -> None:
    values = example_form()
    values["site_name"] = "Kept field"
    page = client.post("/assess", data=values).text
    plan_json = plan_json_of(page)
    assert json.loads(plan_json)["site"]["name"] == "Kept field"
    edit = client.post("/edit", data={"plan_json": plan_json})
    assert edit.status_code == 200
    assert 'value="Kept field"' in field_tag(edit.text, "site_name")
    again = client.post("/assess.json", data={"plan_json": plan_json})
    assert again.json() == client.post("/assess.json", data=values).json()


# --- bad input -------------------------------------------------------------------------


def test_bad_value_comes_back_kept_marked_and_explained(client: TestClient) -> None:
    values = example_form()
    values.update({"rocket_mass": "eight", "site_name": "My field", "wind_speed_2": "-3"})
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    page = response.text
    mass = field_tag(page, "rocket_mass")
    assert 'value="eight"' in mass and 'aria-invalid="true"' in mass and "invalid" in mass
    assert "not a number" in error_text(page, "rocket_mass")
    speed = field_tag(page, "wind_speed_2")
    assert 'value="-3"' in speed and 'aria-invalid="true"' in speed
    # In the form's words (issue 15): no validator phrase on the page.
    assert "must be at least 0" in error_text(page, "wind_speed_2")
    # the other fields are as the user left them, and not marked
    assert 'value="My field"' in field_tag(page, "site_name")
    assert "aria-invalid" not in field_tag(page, "flight_apogee")
    assert 'id="error-summary"' in page and "Traceback" not in page


@pytest.mark.parametrize(
    ("changes", "field", "words"),
    [
        ({"flight_apogee": ""}, "flight_apogee", "required"),
        ({"flight_apogee": "24,00"}, "flight_apogee", "comma separates thousands"),
        ({"flight_main_deploy": "30000"}, "flight_main_deploy", "above the apogee"),
        ({"site_lat": "51.4"}, "site_lon", "missing"),
        ({"site_lat": "95", "site_lon": "1"}, "site_lat", "at most 90 deg N"),
        ({"sim_samples": "2.5"}, "sim_samples", "whole number"),
        ({"main_way": "size", "main_cd": ""}, "main_cd", "required for this way"),
        ({"wind_direction_1": ""}, "wind_direction_1", "required"),
        ({"flight_launch_time": "tomorrow"}, "flight_launch_time", "YYYY-MM-DD"),
        ({"features_geojson": "{not json"}, "features_geojson", "not valid JSON"),
    ],
)
def test_each_bad_field_is_marked(
    client: TestClient, changes: dict[str, str], field: str, words: str
) -> None:
    values = example_form()
    values.update(changes)
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    assert 'aria-invalid="true"' in field_tag(response.text, field)
    assert words in error_text(response.text, field)
    for name, typed in changes.items():
        if name != "features_geojson" and not name.endswith("_way"):
            assert f'value="{html.escape(typed)}"' in field_tag(response.text, name)


def test_samples_over_the_server_cap_open_the_simulation_block(client: TestClient) -> None:
    values = example_form()
    values["sim_samples"] = str(client.app.state.settings.max_samples + 1)  # type: ignore[attr-defined]
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    assert "limit" in error_text(response.text, "sim_samples")
    assert "<details open>" in response.text


def test_bad_input_twin_names_the_plan_fields(client: TestClient) -> None:
    values = example_form()
    values.update({"rocket_mass": "-1", "flight_apogee": "x"})
    response = client.post("/assess.json", data=values)
    assert response.status_code == 422
    fields = {e["field"] for e in response.json()["errors"]}
    assert fields == {"rocket.dry_mass_kg", "flight.apogee_m_agl"}


def test_a_site_named_script_stays_text(client: TestClient) -> None:
    values = example_form()
    values["site_name"] = "<script>alert(1)</script>"
    page = client.post("/assess", data=values).text
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    values["rocket_mass"] = "bad"  # and on the form that comes back
    again = client.post("/assess", data=values).text
    assert "<script>alert(1)</script>" not in again
    assert 'value="&lt;script&gt;alert(1)&lt;/script&gt;"' in again


# --- features, map, downloads, assets --------------------------------------------------

LOCAL_FEATURES = {
    "type": "FeatureCollection",
    "frame": "local_m",
    "features": [
        {
            "type": "Feature",
            "properties": {"kind": "dwelling", "name": "Farm"},
            "geometry": {"type": "Point", "coordinates": [-1500.0, -800.0]},
        },
        {
            "type": "Feature",
            "properties": {"kind": "road", "name": "B1234", "class": "minor"},
            "geometry": {"type": "LineString", "coordinates": [[-3000, 500], [1000, -2000]]},
        },
    ],
}


def test_site_features_are_drawn_by_kind(client: TestClient) -> None:
    values = example_form()
    values["features_geojson"] = json.dumps(LOCAL_FEATURES)
    values["units"] = "metric"  # the page's unit switch: the plots in km
    response = client.post("/assess", data=values)
    assert response.status_code == 200, response.text[:2000]
    zones = figures_of(response.text)["zones"]
    kinds = {t["meta"].get("kind") for t in zones["data"] if t["meta"]["role"] == "feature"}
    assert kinds == {"dwelling", "road"}
    farm = next(t for t in zones["data"] if t["meta"].get("kind") == "dwelling")
    assert (farm["x"][0], farm["y"][0]) == (-1.5, -0.8)


def test_site_features_upload_wins_over_the_text(client: TestClient) -> None:
    values = example_form()
    values["features_geojson"] = "{broken"
    files = {"features_file": ("site.geojson", json.dumps(LOCAL_FEATURES), "application/geo+json")}
    response = client.post("/assess", data=values, files=files)
    assert response.status_code == 200
    assert any(t["meta"]["role"] == "feature" for t in figures_of(response.text)["zones"]["data"])


def test_map_view_is_opt_in_and_alone_may_reach_the_tile_host(client: TestClient) -> None:
    values = example_form()
    values.update({"site_lat": "51.45", "site_lon": "-2.58"})
    page = client.post("/assess", data=values)
    assert page.status_code == 200
    assert "Load map tiles (needs internet)" in page.text
    assert "tile.openstreetmap.org" not in page.headers.get("content-security-policy", "")
    plan_json = plan_json_of(page.text)
    map_page = client.post("/assess/map", data={"plan_json": plan_json})
    assert map_page.status_code == 200
    csp = map_page.headers["content-security-policy"]
    assert "img-src 'self' data: blob: https://tile.openstreetmap.org" in csp
    assert "style-src 'self';" in csp and "unsafe" not in csp
    data = json.loads(
        re.search(
            r'<script type="application/json" id="map-data">(.*?)</script>', map_page.text, re.S
        ).group(1)  # type: ignore[union-attr]
    )
    assert data["map"]["layout"]["map"]["style"] == "open-street-map"
    assert data["local"]["layout"]["yaxis"]["scaleanchor"] == "x"
    landing = next(t for t in data["map"]["data"] if t["meta"]["role"] == "landing")
    assert all(51.0 < lat < 52.0 for lat in landing["lat"])


def test_map_policy_is_the_apps_own_plus_the_tile_host(client: TestClient) -> None:
    values = example_form()
    values.update({"site_lat": "51.45", "site_lon": "-2.58"})
    plan_json = plan_json_of(client.post("/assess", data=values).text)
    csp = client.post("/assess/map", data={"plan_json": plan_json}).headers[
        "content-security-policy"
    ]

    def directives(policy: str) -> dict[str, str]:
        return dict(part.strip().split(" ", 1) for part in policy.split(";") if part.strip())

    tiles = "https://tile.openstreetmap.org"
    expected = {
        name: f"{sources} {tiles}" if name in ("img-src", "connect-src") else sources
        for name, sources in directives(CONTENT_SECURITY_POLICY).items()
    }
    assert directives(csp) == expected


def test_no_map_button_without_coordinates(client: TestClient) -> None:
    assert "Load map tiles" not in client.post("/assess", data=example_form()).text


def test_plotly_and_styles_are_served_from_the_installed_package(client: TestClient) -> None:
    js = client.get("/static/vendor/plotly.min.js")
    assert js.status_code == 200 and "javascript" in js.headers["content-type"]
    assert len(js.content) > 1_000_000
    css = client.get("/static/vendor/plotly.css")
    assert css.status_code == 200 and ".js-plotly-plot .plotly .main-svg" in css.text
    maplibre = client.get("/static/vendor/maplibre.css")
    assert maplibre.status_code == 200 and ".maplibregl-map" in maplibre.text
    results = client.post("/assess", data=example_form()).text
    # under the ids plotly.js looks for, so it injects no inline <style>
    assert 'id="plotly.js-style-global" class="no-inline-styles"' in results
    assert re.search(r'href="/static/vendor/maplibre.css" id="[0-9a-f]{64}"', results)
    for asset in ("app.css", "print.css", "form.js", "results.js", "map.js"):
        assert client.get(f"/static/{asset}").status_code == 200
    assert client.get("/static/../app/main.py").status_code == 404


def test_plan_json_that_is_not_a_plan_is_refused(client: TestClient) -> None:
    response = client.post("/assess.json", data={"plan_json": '{"rocket": {}}'})
    assert response.status_code == 422
    assert {"rocket.dry_mass_kg", "flight"} <= {e["field"] for e in response.json()["errors"]}


@pytest.mark.parametrize(
    ("text", "fields"),
    [("", {"plan_json"}), ("{bad", {"plan_json"}), ('{"rocket": {}}', {"flight"})],
)
def test_plan_json_that_is_not_a_plan_gives_an_error_page(
    client: TestClient, text: str, fields: set[str]
) -> None:
    response = client.post("/assess", data={"plan_json": text})
    assert response.status_code == 422
    assert response.headers["content-type"].startswith("text/html")
    assert "No plan to assess" in response.text
    for name in fields:
        # Named in the page's words; the API's field in the data attribute.
        words = unitsys.field_words(name)
        assert f'<li data-field="{name}"><strong>{words}</strong>' in response.text


def test_zone_downloads_are_the_api_files(client: TestClient) -> None:
    plan = example_plan()
    plan["site"].update({"lat": 51.45, "lon": -2.58})
    form = {"plan_json": json.dumps(plan)}
    for fmt in ("geojson", "kml"):
        page = client.post(f"/assess/zones.{fmt}", data=form)
        api = client.post(f"/api/v1/assess/zones.{fmt}", json=plan)
        assert page.status_code == api.status_code == 200
        assert page.text == api.text
        assert f'filename="zones.{fmt}"' in page.headers["content-disposition"]


def test_kml_without_coordinates_is_explained_on_a_page(client: TestClient) -> None:
    page = client.post("/assess", data=example_form()).text
    assert "Zones as KML" not in page and "KML needs the site's latitude" in page
    response = client.post("/assess/zones.kml", data={"plan_json": json.dumps(example_plan())})
    assert response.status_code == 422
    assert "text/html" in response.headers["content-type"]
    assert "site.lat" in response.text


def test_plan_pages_refuse_a_missing_plan_with_a_page(client: TestClient) -> None:
    for path in ("/edit", "/assess/map", "/assess/zones.geojson"):
        response = client.post(path, data={})
        assert response.status_code == 422, path
        assert "text/html" in response.headers["content-type"]
        assert "plan_json" in response.text


def test_every_finding_of_the_decision_is_on_the_page(client: TestClient) -> None:
    values = example_form()
    values["features_geojson"] = json.dumps(LOCAL_FEATURES)
    answer = client.post("/assess.json", data=values).json()
    page = client.post("/assess", data=values).text
    decision = answer["decision"]
    words = {"go": "GO", "no_go": "NO GO", "judgement": "RSO JUDGEMENT"}[decision["status"]]
    assert f'<section class="decision {decision["status"]}"' in page
    assert f'id="decision-status">{words}</p>' in page
    assert page.count('<li class="finding">') == len(decision["findings"]) > 0
    for finding in decision["findings"]:
        # The page names a plan path by the form's label (forms.in_form_words), with its
        # numbers in the page's units (US by default) and a rule id as its words.
        assert str(unitsys.words(unitsys.Units("us"), finding["message"])) in page


def test_a_plan_without_wind_shows_the_ballistic_zones_only(client: TestClient) -> None:
    values = {k: v for k, v in example_form().items() if not k.startswith("wind_")}
    values.update({"wind_altitude_0": "", "wind_direction_0": "", "wind_speed_0": ""})
    response = client.post("/assess", data=values)
    assert response.status_code == 200
    assert "No wind profile was given" in response.text
    zones = figures_of(response.text)["zones"]
    drawn = {t["meta"].get("zone") for t in zones["data"] if t["meta"]["role"] == "zone"}
    assert drawn == {"red", "amber", "blue"}
    assert client.post("/assess.json", data=values).json()["drift"] is None


def test_edit_and_map_pages_have_json_twins(client: TestClient) -> None:
    plan = example_plan()
    plan["site"].update({"lat": 51.45, "lon": -2.58})
    form = {"plan_json": json.dumps(plan)}
    accept = {"Accept": "application/json"}
    edit = client.post("/edit", data=form, headers=accept)
    assert edit.status_code == 200
    assert (
        edit.json()["plan"]["site"]
        == Plan.model_validate(plan).model_dump(mode="json", exclude_none=True)["site"]
    )
    map_twin = client.post("/assess/map", data=form, headers=accept)
    assert map_twin.json() == client.post("/api/v1/assess", json=plan).json()
    refused = client.post("/edit", data={}, headers=accept)
    assert refused.status_code == 422 and refused.json()["errors"][0]["field"] == "plan_json"


F214_TEXT = """F214 UPPER WIND AND TEMPERATURE  5130N 00230W
VALID 09-15 UTC 13 JUN 2026
ALT | DIR | SPD | TEMP
24 | 300 | 40 | -37
10 | 280 | 22 | -07
02 | VRB | 06 | +09
01 | 260 | 10 | +11
"""


def test_a_pasted_f214_fills_the_wind_table_and_keeps_the_rest(client: TestClient) -> None:
    values = example_form()
    values.update({"site_name": "Kept", "wind_text_format": "f214", "wind_text": F214_TEXT})
    response = client.post("/form/wind", data=values)
    assert response.status_code == 200
    page = response.text
    assert 'value="Kept"' in field_tag(page, "site_name")
    rows = sorted(set(re.findall(r'name="wind_altitude_(\d+)"', page)), key=int)
    typed = [
        field_value(page, f"wind_{c}_{r}") for r in rows for c in ("altitude", "direction", "speed")
    ]
    assert typed[:3] == ["24000", "300", "40"] and len(rows) == 4
    assert "checked" in field_tag(page, f"wind_variable_{rows[2]}")
    assert 'value="2026-06-13 09:00"' in field_tag(page, "wind_valid_from")
    assert "Read 4 levels" in page
    # the table it filled is the plan that is then assessed
    twin = client.post("/form/wind", data=values, headers={"Accept": "application/json"})
    api = client.post("/api/v1/wind/parse", json={"format": "f214", "text": F214_TEXT})
    assert twin.json() == api.json()


def test_a_bad_wind_text_is_marked_on_the_form(client: TestClient) -> None:
    values = example_form()
    values.update({"wind_text_format": "f214", "wind_text": "this is not a chart"})
    response = client.post("/form/wind", data=values)
    assert response.status_code == 422
    assert 'aria-invalid="true"' in field_tag(response.text, "wind_text")
    assert error_text(response.text, "wind_text")
    assert "this is not a chart" in response.text
    assert 'value="24000"' in field_tag(response.text, "wind_altitude_0")  # table untouched


def test_wind_validity_reaches_the_plan() -> None:
    values = example_form()
    values.update({"wind_valid_from": "2026-06-13T06:00", "wind_valid_to": "2026-06-13 12:00"})
    parsed, _ = forms.plan_from_form(values)
    assert parsed.wind is not None and parsed.wind.valid_from is not None
    assert parsed.wind.valid_from.isoformat() == "2026-06-13T06:00:00+00:00"
    assert parsed.wind.valid_to is not None and parsed.wind.valid_to.hour == 12


def test_an_empty_submission_names_each_required_field_in_form_words(client: TestClient) -> None:
    response = client.post("/assess", data={})
    assert response.status_code == 422
    for name in ("site_elevation", "rocket_mass", "flight_apogee", "main_diameter"):
        assert 'aria-invalid="true"' in field_tag(response.text, name), name
        assert "required" in error_text(response.text, name)
    assert "diameter_m and cd" not in response.text  # no plan-speak for an empty parachute


def test_lon_lat_features_are_drawn_where_they_are(client: TestClient) -> None:
    lat0, lon0 = 51.45, -2.58
    farm = {
        "type": "Feature",
        "properties": {"kind": "dwelling", "name": "Farm"},
        "geometry": {"type": "Point", "coordinates": [-2.60, 51.44]},
    }
    values = example_form()
    values.update({"site_lat": str(lat0), "site_lon": str(lon0), "units": "metric"})
    values["features_geojson"] = json.dumps({"type": "FeatureCollection", "features": [farm]})
    page = client.post("/assess", data=values)
    assert page.status_code == 200
    trace = next(
        t for t in figures_of(page.text)["zones"]["data"] if t["meta"].get("kind") == "dwelling"
    )
    # a flat-earth estimate is good to well under 1 % at 2 km
    east_km = (-2.60 - lon0) * 111.32 * math.cos(math.radians(lat0))
    north_km = (51.44 - lat0) * 111.25
    assert trace["x"][0] == pytest.approx(east_km, rel=0.01)
    assert trace["y"][0] == pytest.approx(north_km, rel=0.01)
    map_data = embedded_json(
        client.post("/assess/map", data={"plan_json": plan_json_of(page.text)}).text, "map-data"
    )
    on_map = next(t for t in map_data["map"]["data"] if t["meta"].get("kind") == "dwelling")
    assert on_map["lon"][0] == pytest.approx(-2.60, abs=1e-6)
    assert on_map["lat"][0] == pytest.approx(51.44, abs=1e-6)


def test_a_plan_edited_on_the_form_keeps_what_the_form_does_not_show(
    client: TestClient, plan: dict[str, Any]
) -> None:
    plan["ballistic"] = {"method": "paper", "angles_deg": [0.0, 10.0, 20.0, 30.0]}
    plan["flight"]["apogee_offset_east_m"] = 150.0
    plan["wind"]["station"] = "EGDM"
    plan["wind"]["levels"][0].update({"sigma_speed": 3.0, "temperature_c": -30.0})
    form_page = client.post("/edit", data={"plan_json": json.dumps(plan)})
    assert form_page.status_code == 200
    banner = "the ballistic settings, the apogee&#39;s offset east, the wind&#39;s station"
    assert banner in form_page.text
    hidden = {
        m.group(1): html.unescape(m.group(2))
        for m in re.finditer(r'<input type="hidden" name="([^"]+)" value="([^"]*)"', form_page.text)
    }
    values = {**example_form(), **hidden}
    values["site_name"] = "Edited on the form"
    values["wind_speed_0"] = "30"  # the row keeps its own sigma and temperature
    parsed, _ = forms.plan_from_form(values)
    assert parsed.ballistic is not None and parsed.ballistic.angles_deg == [0, 10, 20, 30]
    assert parsed.flight.apogee_offset_east_m == 150.0
    assert parsed.wind is not None and parsed.wind.station == "EGDM"
    top = parsed.wind.levels[0]
    assert (top.speed, top.sigma_speed, top.temperature_c) == (30.0, 3.0, -30.0)
    assert parsed.site.name == "Edited on the form"


def test_the_example_carries_no_hidden_extras(client: TestClient) -> None:
    assert 'name="plan_extras"' not in client.get("/").text


MOTOR_ENG = """; made up for the pages tests
M1000-TS 98 900 0 4.0 7.5 RSOTest
   0.10 1200.0
   2.00 1100.0
   4.00  900.0
   4.50    0.0
;
"""


def test_a_motor_file_gives_the_numeric_trajectory(client: TestClient) -> None:
    values = example_form()
    values.update({"flight_rail_length": "20", "ballistic_method": "numeric"})
    files = {"motor_file": ("m1000.eng", MOTOR_ENG, "text/plain")}
    answer = client.post("/assess.json", data=values, files=files)
    assert answer.status_code == 200, answer.text[:500]
    assert answer.json()["ballistic"]["method"] == "numeric"
    page = client.post("/assess", data=values, files=files)
    assert page.status_code == 200
    carried = json.loads(plan_json_of(page.text))
    assert carried["motor"]["eng"].startswith("; made up") and "numeric" in page.text


def test_a_bad_motor_file_is_marked_on_its_field(client: TestClient) -> None:
    values = example_form()
    values["flight_rail_length"] = "20"
    files = {"motor_file": ("bad.eng", "not a motor file\n", "text/plain")}
    response = client.post("/assess", data=values, files=files)
    assert response.status_code == 422
    assert 'aria-invalid="true"' in field_tag(response.text, "motor_file")
    assert error_text(response.text, "motor_file")
    values["motor_designation"] = "K450"  # a designation alone is not a motor
    alone = client.post("/assess", data=values)
    assert "upload the motor's .eng file" in error_text(alone.text, "motor_file")


def test_range_curve_shows_the_nearest_dwelling_and_the_angle_limit(client: TestClient) -> None:
    values = example_form()
    values["site_dwelling"] = "13,123"  # ft: 4.00 km
    values["units"] = "metric"  # the page's unit switch: the range in km
    response = client.post("/assess", data=values)
    assert response.status_code == 200
    curve = figures_of(response.text)["range"]
    names = [t["name"] for t in curve["data"]]
    assert "nearest dwelling (4.00 km)" in names
    limit = client.post("/assess.json", data=values).json()["ballistic"]["max_launch_angle_deg"]
    assert curve["layout"]["shapes"][0]["x0"] == limit
    assert f"max launch angle ({limit:.1f} deg)" in names


@pytest.mark.parametrize("samples", ["1", "2"])
def test_tiny_sample_counts_still_give_a_page(client: TestClient, samples: str) -> None:
    values = example_form()
    values["sim_samples"] = samples
    response = client.post("/assess", data=values)
    assert response.status_code == 200, response.text[:300]
    assert "Traceback" not in response.text and "internal error" not in response.text


def test_safety_codes_and_warnings_name_the_form_fields_on_the_page(client: TestClient) -> None:
    # The example gives no site size or dwelling distance, and with a surface wind but no rail
    # exit velocity: the answer asks for them by plan path (the API's contract); the page
    # asks by the form's labels.
    values = example_form()
    values["flight_surface_wind"] = "10"
    answer = client.post("/assess.json", data=values).json()
    codes = [c["message"] for c in answer["ballistic"]["safety_codes"]]
    asked = [m for m in codes + answer["warnings"] if "give site." in m or "give flight." in m]
    assert any("give site.min_dimension_m" in m for m in asked)
    assert any("give flight.rail_exit_velocity_ms" in m for m in asked)
    page = html.unescape(client.post("/assess", data=values).text)
    for message in asked:
        assert message not in page
        assert html.unescape(str(unitsys.words(unitsys.Units("us"), message))) in page
    assert 'give "Smallest site dimension"' in page
    assert 'give "Nearest dwelling"' in page
    assert 'give "Rail exit velocity"' in page


DEEP = "[" * 40_000 + "]" * 40_000  # past the parser's stack, under the body limit
SURROGATE_FEATURES = (
    '{"type": "FeatureCollection", "frame": "local_m", "features": [{"type": "Feature",'
    ' "properties": {"kind": "dwelling", "name": "\\ud800"},'
    ' "geometry": {"type": "Point", "coordinates": [1, 1]}}]}'
)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (DEEP, "nested deeper than"),
        (SURROGATE_FEATURES, "unpaired UTF-16 surrogate"),
        ('{"type": "FeatureCollection", "features": [], "x": NaN}', "NaN"),
    ],
)
def test_features_json_the_api_refuses_is_marked_on_the_form(
    client: TestClient, text: str, words: str
) -> None:
    # Were 500s (RecursionError; a surrogate that broke the page's plan_json).
    values = example_form()
    values["features_geojson"] = text
    response = client.post("/assess", data=values)
    assert response.status_code == 422
    assert words in html.unescape(error_text(response.text, "features_geojson"))
    twin = client.post("/assess.json", data=values)
    assert twin.status_code == 422
    assert all(e["field"].startswith("features") for e in twin.json()["errors"])


@pytest.mark.parametrize("path", ["/assess", "/edit", "/assess/map", "/assess/zones.geojson"])
def test_plan_json_nested_past_the_parser_is_a_422_page(client: TestClient, path: str) -> None:
    response = client.post(path, data={"plan_json": DEEP})
    assert response.status_code == 422
    # The field in the page's words, its API name in the data attribute.
    assert '<li data-field="plan_json"><strong>The plan</strong>' in response.text
    assert "nested deeper than" in response.text


def test_assess_and_its_twins_need_the_pages_csrf_token(client: TestClient) -> None:
    """Issue 16: POST /assess took no CSRF token, so any web page could make the laptop
    compute. The form and the results page's buttons carry it; without it, 403."""
    no_token = {"X-CSRF-Token": ""}
    plan_json = json.dumps(example_plan())
    for path, data in [
        ("/assess", example_form()),
        ("/assess.json", example_form()),
        ("/assess/map", {"plan_json": plan_json}),
        ("/assess/zones.kml", {"plan_json": plan_json}),
        ("/edit", {"plan_json": plan_json}),
        ("/form/wind", example_form()),
    ]:
        r = client.post(path, data=data, headers=no_token)
        assert r.status_code == 403, path
    assert client.post("/assess.json", data=example_form(), headers=no_token).json()["errors"]
    # The form itself carries the token, and so do the results page's buttons.
    form_page = client.get("/").text
    token = re.search(r'name="csrf_token" value="([0-9a-f]+)"', form_page)
    assert token
    results = client.post(
        "/assess", data={**example_form(), "csrf_token": token.group(1)}, headers=no_token
    )
    assert results.status_code == 200
    assert results.text.count('name="csrf_token"') >= 2


def test_a_latin1_motor_file_is_read_by_the_form_as_by_the_api(client: TestClient) -> None:
    # The API's upload took Latin-1 while the form refused it ("not UTF-8 text"): one decoder.
    values = example_form()
    values.update({"flight_rail_length": "20", "ballistic_method": "numeric"})
    latin1 = MOTOR_ENG.replace("made up", "made up by M\u00fcller").encode("latin-1")
    files = {"motor_file": ("m1000.eng", latin1, "text/plain")}
    answer = client.post("/assess.json", data=values, files=files)
    assert answer.status_code == 200, answer.text[:500]
    assert answer.json()["ballistic"]["method"] == "numeric"
