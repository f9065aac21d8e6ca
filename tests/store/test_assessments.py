"""Stage 2 with the real assess model: kept with its seed and model version, re-run to the
same bytes, here and on another machine after an export and an import."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from app import MODEL_VERSION
from app.config import Settings
from app.main import create_app
from app.schemas.plan import Plan
from app.services import plans as service
from app.store import Store, canonical_json
from tests.store.conftest import DAY_WIND, fingerprint_of

JSON = {"content-type": "application/json"}


def _store(client: TestClient) -> Store:
    store: Store = client.app.state.store  # type: ignore[attr-defined]
    return store


def _assessed_plan(client: TestClient, plan: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    plan_id: str = client.post("/api/v1/plans", json=plan).json()["id"]
    r = client.post(
        f"/api/v1/plans/{plan_id}/assessments",
        json={"wind": DAY_WIND, "launch_time": "2026-06-13T11:00:00Z"},
    )
    assert r.status_code == 201, r.text
    body: dict[str, Any] = r.json()
    return plan_id, body


def test_assessment_uses_the_day_wind_and_keeps_what_reruns_it(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id, assessment = _assessed_plan(app_client, small_plan)
    assert assessment["plan_id"] == plan_id
    stamp = assessment["model_version"].split()
    assert stamp[0] == MODEL_VERSION
    assert [t.split("/")[0] for t in stamp[1:]] == ["numpy", "scipy", "shapely", "pyproj", "metar"]
    assert assessment["seed"] == small_plan["simulation"]["seed"]
    assert assessment["wind_source"] == "test F214 of the day"
    assert assessment["valid_from"] == "2026-06-13T06:00:00Z"
    assert assessment["launch_time"] == "2026-06-13T11:00:00Z"
    assert assessment["model_status"] == assessment["answer"]["decision"]["status"]

    row = _store(app_client).get_assessment(assessment["id"])
    assert row is not None
    assert row.input["wind"]["levels"][0]["direction_deg"] == 270  # the day's, not the plan's
    assert row.input["flight"]["launch_time"] == "2026-06-13T11:00:00Z"
    # The stored answer is the answer of the same plan through POST /api/v1/assess.
    direct = app_client.post("/api/v1/assess", json=row.input)
    assert direct.status_code == 200
    assert canonical_json(direct.json()) == row.answer_json
    # The saved plan (stage 1) is unchanged.
    saved = app_client.get(f"/api/v1/plans/{plan_id}").json()["plan"]
    assert saved["wind"]["levels"][0]["direction_deg"] == 50


def test_rerun_with_the_seed_gives_the_same_bytes(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    _plan_id, assessment = _assessed_plan(app_client, small_plan)
    r = app_client.get(f"/api/v1/assessments/{assessment['id']}/rerun")
    assert r.status_code == 200 and r.json()["identical"] is True


def test_a_rerun_says_which_version_changed(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    """An assessment made by another numpy (and an older model stamp without the library
    versions): the re-run names what differs; today's row names nothing."""
    _plan_id, assessment = _assessed_plan(app_client, small_plan)
    store = _store(app_client)
    row = store.get_assessment(assessment["id"])
    assert row is not None
    now = app_client.get(f"/api/v1/assessments/{row.id}/rerun").json()
    assert now["changed"] == [] and now["model_version"] == row.model_version
    plan = Plan.model_validate(row.input)
    older = row.model_version.replace("numpy/", "numpy/1.0.0+was-")
    for stamp, says in (
        (older, ["numpy 1.0.0+was-"]),
        ("rso-planner-model/0.1.0", ["model rso-planner-model/0.1.0 -> ", "numpy (not"]),
    ):
        new = dataclasses.replace(service.new_assessment(plan, row.answer), model_version=stamp)
        old = store.add_assessment(row.plan_id, new)
        rerun = app_client.get(f"/api/v1/assessments/{old.id}/rerun").json()
        assert rerun["identical"] is True and rerun["stored_model_version"] == stamp
        assert all(any(s in line for line in rerun["changed"]) for s in says), rerun
        assert len(rerun["changed"]) == (1 if stamp == older else 6)


def test_a_changed_seed_would_be_noticed(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    """The re-run check can fail: the same input with another seed is not identical."""
    _plan_id, assessment = _assessed_plan(app_client, small_plan)
    row = _store(app_client).get_assessment(assessment["id"])
    assert row is not None
    other = json.loads(json.dumps(row.input))
    other["simulation"]["seed"] += 1
    assert canonical_json(service.run_input(Plan.model_validate(other))) != row.answer_json


def test_export_reimported_reruns_to_byte_identical_answers(
    app_client: TestClient,
    small_plan: dict[str, Any],
    make_settings: Callable[..., Settings],
    tmp_path: Path,
) -> None:
    plan_id, first = _assessed_plan(app_client, small_plan)
    app_client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": DAY_WIND})
    exported = app_client.get(f"/api/v1/plans/{plan_id}/export").content
    originals = [a.answer_json for a in _store(app_client).list_assessments(plan_id)]

    with TestClient(
        create_app(
            make_settings(
                db_path=tmp_path / "club.sqlite3", trusted_keys=fingerprint_of(app_client)
            )
        )
    ) as club:
        new_id = club.post("/api/v1/plans/import", content=exported, headers=JSON).json()["id"]
        imported = _store(club).list_assessments(new_id)
        assert [a.answer_json for a in imported] == originals
        for row in imported:
            identical, fresh = service.rerun(row)
            assert identical and fresh == row.answer_json
            assert club.get(f"/api/v1/assessments/{row.id}/rerun").json()["identical"] is True


def test_zones_of_the_latest_and_of_each_assessment(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    small_plan["site"].update(lat=51.45, lon=-2.58)  # KML places by longitude and latitude
    plan_id, first = _assessed_plan(app_client, small_plan)
    r = app_client.get(f"/api/v1/plans/{plan_id}/zones.geojson")
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/geo+json")
    geo = r.json()
    assert geo["type"] == "FeatureCollection" and geo["features"]
    kml = app_client.get(f"/api/v1/assessments/{first['id']}/zones.kml")
    assert kml.status_code == 200 and "<kml" in kml.text
    assert app_client.get(f"/api/v1/assessments/{first['id']}/zones.geojson").json() == geo


def test_a_bad_day_wind_is_a_422_and_stores_nothing(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    plan_id = app_client.post("/api/v1/plans", json=small_plan).json()["id"]
    bad = {**DAY_WIND, "speed_unit": "furlongs"}
    r = app_client.post(f"/api/v1/plans/{plan_id}/assessments", json={"wind": bad})
    assert r.status_code == 422
    assert "wind.speed_unit" in [e["field"] for e in r.json()["errors"]]
    too_many = app_client.post(
        f"/api/v1/plans/{plan_id}/assessments", json={"wind": DAY_WIND, "samples": 5}
    )
    assert too_many.status_code == 422
    assert _store(app_client).counts()["assessments"] == 0


def test_a_plan_with_an_uploaded_motor_reruns_after_import(
    app_client: TestClient,
    small_plan: dict[str, Any],
    make_settings: Callable[..., Settings],
    tmp_path: Path,
) -> None:
    """The motor is looked up in the store for the run, travels in the export, and the
    club laptop re-runs the assessment to the same bytes with its imported copy."""
    eng = (Path(__file__).resolve().parents[1] / "fixtures" / "motors" / "k450.eng").read_text()
    motor_id = _store(app_client).add_motor("K450", eng)
    small_plan["motor"] = {"motor_id": motor_id}
    small_plan["flight"]["rail_length_m"] = 3.0
    plan_id, assessment = _assessed_plan(app_client, small_plan)
    assert assessment["answer"]["ballistic"]["method"] == "numeric"
    exported = app_client.get(f"/api/v1/plans/{plan_id}/export").content
    with TestClient(
        create_app(
            make_settings(
                db_path=tmp_path / "club.sqlite3", trusted_keys=fingerprint_of(app_client)
            )
        )
    ) as club:
        new_id = club.post("/api/v1/plans/import", content=exported, headers=JSON).json()["id"]
        (row,) = _store(club).list_assessments(new_id)
        assert club.get(f"/api/v1/assessments/{row.id}/rerun").json()["identical"] is True


def test_pages_offer_kml_only_for_a_site_with_coordinates(
    app_client: TestClient, small_plan: dict[str, Any]
) -> None:
    """Without lat/lon the KML route answers 422, so no page links to it (GeoJSON stays)."""
    for coordinates, kml_status in (({}, 422), ({"lat": 51.45, "lon": -2.58}, 200)):
        small_plan["site"] = {**small_plan["site"], **coordinates}
        plan_id, assessment = _assessed_plan(app_client, small_plan)
        kml_link = f"/api/v1/assessments/{assessment['id']}/zones.kml"
        assert app_client.get(kml_link).status_code == kml_status
        pack = app_client.get(f"/assessments/{assessment['id']}/datapack").text
        page = app_client.get(f"/plans/{plan_id}").text
        for html in (pack, page):
            assert f"/api/v1/assessments/{assessment['id']}/zones.geojson" in html
            assert (kml_link in html) is (kml_status == 200), (coordinates, html)
        assert ("KML needs the site's latitude and longitude" in pack) is (kml_status == 422)


def test_a_saved_plan_keeps_a_launch_angle_not_given(
    client: TestClient, plan: dict[str, Any]
) -> None:
    # The store keeps every default of a plan; "not given" must survive that, so the
    # ballistic answer still warns and the launcher check still reads "not checked".
    del plan["flight"]["launch_angle_deg"]
    direct = client.post("/api/v1/assess", json=plan).json()["ballistic"]
    _plan_id, assessment = _assessed_plan(client, plan)
    for ballistic in (direct, assessment["answer"]["ballistic"]):
        assert any("launch_angle_deg is not given" in w for w in ballistic["warnings"])
        [launcher] = [c for c in ballistic["safety_codes"] if c["code"] == "LAUNCHER_20_DEG"]
        assert launcher["met"] is None
        assert ballistic["expected_range_m"] == 0.0
