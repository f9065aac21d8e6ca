"""POST /api/v1/ballistic through the real app, and `rsoplan ballistic` on the command line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.cli import main as cli_main

MOTORS = Path(__file__).resolve().parents[1] / "fixtures" / "motors"
K450 = (MOTORS / "k450.eng").read_text()
API_KEYS = {"expected_range_m", "max_range_m", "half_max_range_m", "method", "range_vs_angle"}
NUMERIC_KEYS = {
    "apogee_m_agl",
    "time_to_apogee_s",
    "burnout_velocity_ms",
    "rail_exit_velocity_ms",
    "max_mach",
    "impact",
}


def with_motor(plan: dict[str, Any]) -> dict[str, Any]:
    plan["rocket"].update(dry_mass_kg=3.0, body_diameter_m=0.056)
    plan["flight"].update(apogee_m_agl=2000.0, main_deploy_m_agl=300.0, rail_length_m=3.0)
    plan["motor"] = {"eng": K450}
    return plan


def test_paper_answer_has_the_api_keys(client: TestClient, plan: dict[str, Any]) -> None:
    plan["site"]["distance_to_nearest_dwelling_m"] = 3000.0
    r = client.post("/api/v1/ballistic", json=plan)
    assert r.status_code == 200, r.text
    body = r.json()
    assert API_KEYS <= set(body) and body["method"] == "paper"
    assert body["max_range_m"] == pytest.approx(2 * 7315.2)
    assert {"max_launch_angle_deg", "max_surface_wind_ms", "safety_codes"} <= set(body)
    assert body["max_launch_angle_deg"] is not None
    for code in body["safety_codes"]:
        assert {"code", "required_m", "met"} <= set(code)


def test_numeric_answer_with_an_eng_motor(client: TestClient, plan: dict[str, Any]) -> None:
    body = plan | {"ballistic": {"angles_deg": [0, 10, 20, 30, 40, 50, 60]}}
    r = client.post("/api/v1/ballistic", json=with_motor(body))
    assert r.status_code == 200, r.text
    answer = r.json()
    assert answer["method"] == "numeric"
    assert API_KEYS | NUMERIC_KEYS <= set(answer)
    assert [p["angle_deg"] for p in answer["range_vs_angle"]] == [0, 10, 20, 30, 40, 50, 60]
    assert set(answer["impact"]) == {"east_m", "north_m"}
    assert answer["methods"]["apogee_m_agl"].startswith("numeric")


def test_paper_method_asked_for_with_a_motor(client: TestClient, plan: dict[str, Any]) -> None:
    body = with_motor(plan) | {"ballistic": {"method": "paper"}}
    answer = client.post("/api/v1/ballistic", json=body).json()
    assert answer["method"] == "paper" and answer["apogee_m_agl"] is None


def _field_errors(r: Any) -> dict[str, str]:
    assert r.status_code == 422, r.text
    return {e["field"]: e["message"] for e in r.json()["errors"]}


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda p: p["flight"].update(launch_angle_deg=95.0), "flight.launch_angle_deg"),
        (lambda p: p["flight"].update(launch_angle_deg=-1.0), "flight.launch_angle_deg"),
        (lambda p: p.update(ballistic={"angles_deg": [0, 100]}), "ballistic.angles_deg.1"),
        (lambda p: p["flight"].update(rail_length_m=0.0), "flight.rail_length_m"),
        (lambda p: p["flight"].update(rail_length_m=-2.0), "flight.rail_length_m"),
        (lambda p: p["rocket"].update(drag_coefficient=-0.1), "rocket.drag_coefficient"),
        (lambda p: p["rocket"].update(drag_curve=[[0, 0.5], [1, -0.2]]), "rocket.drag_curve"),
        (lambda p: p["rocket"].update(dry_mass_kg=60.0), "motor"),
        (lambda p: p.update(motor={"eng": "0.1 100\n"}), "motor.eng"),
        (lambda p: p.update(motor={"eng": K450, "motor_id": "x"}), "motor.eng"),
        (lambda p: p["flight"].pop("rail_length_m"), "flight.rail_length_m"),
        (lambda p: p["flight"].update(burnout_velocity_ms=1e308), "flight.burnout_velocity_ms"),
        (lambda p: p["flight"].update(time_to_apogee_s=0.0), "flight.time_to_apogee_s"),
    ],
)
def test_bad_input_is_a_422_naming_the_field(
    client: TestClient, plan: dict[str, Any], change: Any, field: str
) -> None:
    plan = with_motor(plan)
    change(plan)
    errors = _field_errors(client.post("/api/v1/ballistic", json=plan))
    assert field in errors, errors


def test_cannot_lift_off_says_so(client: TestClient, plan: dict[str, Any]) -> None:
    plan = with_motor(plan)
    plan["rocket"]["dry_mass_kg"] = 60.0
    errors = _field_errors(client.post("/api/v1/ballistic", json=plan))
    assert "cannot lift off the rail" in errors["motor"]
    assert "thrust-to-weight" in errors["motor"]


def test_a_broken_eng_says_which_line(client: TestClient, plan: dict[str, Any]) -> None:
    plan = with_motor(plan)
    plan["motor"] = {"eng": K450.replace("   2.000  450.0", "   2.000  lots")}
    errors = _field_errors(client.post("/api/v1/ballistic", json=plan))
    assert errors["motor.eng"].startswith("line 8: thrust_n: expected a number")


def test_cli_ballistic(tmp_path: Path, plan: dict[str, Any], capsys: Any) -> None:
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(with_motor(plan)))
    assert cli_main(["ballistic", str(path)]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["method"] == "numeric" and answer["apogee_m_agl"] > 0
    assert cli_main(["ballistic", str(path), "--summary"]) == 0
    assert "expected" in capsys.readouterr().out
    plan["rocket"]["drag_coefficient"] = -1.0
    path.write_text(json.dumps(plan))
    assert cli_main(["ballistic", str(path)]) == 2
    assert "rocket.drag_coefficient" in capsys.readouterr().err
