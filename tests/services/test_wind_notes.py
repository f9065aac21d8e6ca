"""What a wind parser assumed or flagged (``wind.notes``) reaches the RSO: the drift answer's
warnings carry each note ("wind data: ..."), and so the assessment and its stored record."""

from __future__ import annotations

from datetime import date
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.examples import example_plan
from app.schemas.plan import Plan
from app.services import drift
from app.services import wind as wind_service

FB = (Path(__file__).resolve().parents[1] / "fixtures" / "wind" / "fb_kwno_121200.txt").read_text()


def _fb_wind(station: str) -> dict[str, Any]:
    wind = wind_service.parse("fb", FB, station, reference_date=date(2026, 6, 12))
    return wind.model_dump(mode="json")


@pytest.fixture
def noted_plan() -> dict[str, Any]:
    """The example flown in Denver's FB winds: 7799 at 39,000 ft, so a note."""
    plan = example_plan()
    plan["wind"] = _fb_wind("DEN")
    plan["site"]["elevation_m"] = 1600.0
    plan["flight"]["launch_time"] = "2026-06-12T15:00:00Z"
    return plan


def test_the_fixture_wind_has_the_notes_we_expect() -> None:
    notes = _fb_wind("DEN")["notes"]
    assert any(n.startswith("39000 ft: 7799 means 199 kt or more") for n in notes)
    okc = _fb_wind("OKC")["notes"]
    assert "3000 ft: 9900 light and variable, taken as 5 kt" in okc


def test_drift_answer_warns_with_each_note(noted_plan: dict[str, Any]) -> None:
    answer = drift.run(Plan.model_validate(noted_plan))
    carried = [w for w in answer.warnings if w.startswith("wind data: ")]
    assert carried == [f"wind data: {n}" for n in noted_plan["wind"]["notes"]]


def test_a_wind_without_notes_adds_no_warning() -> None:
    answer = drift.run(Plan.model_validate(example_plan()))
    assert not any(w.startswith("wind data: ") for w in answer.warnings)


def test_post_drift_carries_the_notes(client: TestClient, noted_plan: dict[str, Any]) -> None:
    r = client.post("/api/v1/drift", json=noted_plan)
    assert r.status_code == 200, r.text
    warnings = r.json()["warnings"]
    assert any(w.startswith("wind data: 39000 ft: 7799 means 199 kt or more") for w in warnings)
    assert len([w for w in warnings if w.startswith("wind data: ")]) == len(
        noted_plan["wind"]["notes"]
    )


def test_post_assess_carries_the_notes(client: TestClient) -> None:
    plan = example_plan()
    plan["wind"] = _fb_wind("OKC")
    plan["site"]["elevation_m"] = 400.0
    r = client.post("/api/v1/assess", json=plan)
    assert r.status_code == 200, r.text
    answer = r.json()
    light = "wind data: 3000 ft: 9900 light and variable, taken as 5 kt"
    assert light in answer["drift"]["warnings"]
    assert f"drift: {light}" in answer["warnings"]


def test_the_stored_assessment_and_export_carry_the_notes(
    client: TestClient, noted_plan: dict[str, Any]
) -> None:
    wind = noted_plan.pop("wind")
    plan_id = client.post("/api/v1/plans", json={**noted_plan, "wind": example_plan()["wind"]})
    assert plan_id.status_code == 201, plan_id.text
    pid = plan_id.json()["id"]
    made = client.post(
        f"/api/v1/plans/{pid}/assessments",
        json={"wind": wind, "launch_time": "2026-06-12T15:00:00Z"},
    )
    assert made.status_code == 201, made.text
    flag = "drift: wind data: 39000 ft: 7799 means 199 kt or more"
    assert any(w.startswith(flag) for w in made.json()["answer"]["warnings"])
    export = client.get(f"/api/v1/plans/{pid}/export")
    assert export.status_code == 200
    [assessment] = export.json()["assessments"]
    assert any(w.startswith(flag) for w in assessment["answer"]["warnings"])
