"""POST /api/v1/drift through the real app: the answer, the sample cap and every bad input."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient

Edit = Callable[[dict[str, Any]], None]


def test_example_answer(client: TestClient, plan: dict[str, Any]) -> None:
    response = client.post("/api/v1/drift", json=plan)
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["samples"] == 200 and body["seed"] == 1
    assert len(body["landing_points"]) == 200
    assert len(body["ellipses"]) == 6
    assert any("extension" in w for w in body["warnings"])


def test_same_request_same_bytes(client: TestClient, plan: dict[str, Any]) -> None:
    a = client.post("/api/v1/drift", json=plan)
    b = client.post("/api/v1/drift", json=plan)
    assert a.content == b.content


def _set(path: str, value: Any) -> Edit:
    def edit(plan: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node: Any = plan
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value

    return edit


def _delete(path: str) -> Edit:
    def edit(plan: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node: Any = plan
        for key in parents:
            node = node[key]
        del node[last]

    return edit


def _duplicate_level(plan: dict[str, Any]) -> None:
    plan["wind"]["levels"].append(copy.deepcopy(plan["wind"]["levels"][0]))


BAD: list[tuple[str, Edit, str]] = [
    ("mass zero", _set("rocket.dry_mass_kg", 0), "rocket.dry_mass_kg"),
    ("mass negative", _set("rocket.dry_mass_kg", -8), "rocket.dry_mass_kg"),
    ("chute with neither", _set("rocket.main", {}), "rocket.main"),
    ("chute with cd only", _set("rocket.main", {"cd": 2.0}), "rocket.main.diameter_m"),
    (
        "direction above 360",
        _set("wind.levels.0.direction_deg", 361),
        "wind.levels.0.direction_deg",
    ),
    ("direction negative", _set("wind.levels.2.direction_deg", -5), "wind.levels.2.direction_deg"),
    ("negative speed", _set("wind.levels.1.speed", -3), "wind.levels.1.speed"),
    ("duplicate level", _duplicate_level, "wind.levels"),
    ("no levels", _set("wind.levels", []), "wind.levels"),
    ("levels missing", _delete("wind.levels"), "wind.levels"),
    ("no wind", _delete("wind"), "wind"),
    ("apogee below main", _set("flight.apogee_m_agl", 200.0), "flight.main_deploy_m_agl"),
    ("layer too thin", _set("simulation.layer_m", 9 * 0.3048), "simulation.layer_m"),
    ("layer too thick", _set("simulation.layer_m", 1001 * 0.3048), "simulation.layer_m"),
    ("samples zero", _set("simulation.samples", 0), "simulation.samples"),
    ("samples over the cap", _set("simulation.samples", 200_001), "simulation.samples"),
    ("unknown speed unit", _set("wind.speed_unit", "knots"), "wind.speed_unit"),
    ("unknown altitude unit", _set("wind.altitude_unit", "km"), "wind.altitude_unit"),
    ("unknown direction", _set("wind.direction", "to"), "wind.direction"),
    ("unknown error model", _set("simulation.error_model", "gauss"), "simulation.error_model"),
    ("string for a number", _set("rocket.dry_mass_kg", "8"), "rocket.dry_mass_kg"),
    ("list for an object", _set("rocket", [1, 2]), "rocket"),
    ("bool for a number", _set("wind.levels.0.speed", True), "wind.levels.0.speed"),
    ("misspelt key", _set("simulation.sample", 10), "simulation.sample"),
]


@pytest.mark.parametrize(("edit", "field"), [(e, f) for _, e, f in BAD], ids=[n for n, _, _ in BAD])
def test_bad_input_is_422_naming_the_field(
    client: TestClient, plan: dict[str, Any], edit: Edit, field: str
) -> None:
    edit(plan)
    response = client.post("/api/v1/drift", json=plan)
    assert response.status_code == 422, response.text
    errors = response.json()["errors"]
    assert field in [e["field"] for e in errors], errors
    assert all(e["message"] for e in errors)


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity"])
@pytest.mark.parametrize(
    ("path", "field"),
    [
        ('"dry_mass_kg": 8.0', "rocket.dry_mass_kg"),
        ('"speed": 25', "wind.levels.0.speed"),
        ('"layer_m": 30.48', "simulation.layer_m"),
    ],
)
def test_nan_and_infinity_tokens_in_the_raw_body(
    client: TestClient, plan: dict[str, Any], token: str, path: str, field: str
) -> None:
    text = json.dumps(plan)
    key = path.split(":")[0]
    assert path in text
    text = text.replace(path, f"{key}: {token}", 1)
    response = client.post(
        "/api/v1/drift", content=text.encode(), headers={"content-type": "application/json"}
    )
    assert response.status_code == 422, response.text
    assert field in [e["field"] for e in response.json()["errors"]]


def test_body_that_is_not_json(client: TestClient) -> None:
    response = client.post(
        "/api/v1/drift", content=b"{not json", headers={"content-type": "application/json"}
    )
    assert response.status_code == 422
    assert response.json()["errors"]


def test_server_sample_cap_is_a_setting(plan: dict[str, Any], tmp_path: Any) -> None:
    from app.config import get_settings
    from app.main import create_app

    settings = get_settings(db_path=tmp_path / "x.sqlite3", max_samples=100, workers=1)
    with TestClient(create_app(settings)) as small:
        response = small.post("/api/v1/drift", json=plan)  # the example asks for 200
    assert response.status_code == 422
    assert response.json()["errors"][0]["field"] == "simulation.samples"


@pytest.mark.parametrize(
    ("chute", "field"),
    [
        ({"diameter_m": 1e306, "cd": 1.5}, "rocket.drogue.diameter_m"),
        ({"diameter_m": 1.0, "cd": 1e300}, "rocket.drogue.cd"),
        ({"cd_area_m2": 1e308}, "rocket.drogue.cd_area_m2"),
        ({"descent_rate_ms": 1e308}, "rocket.drogue.descent_rate_ms"),
    ],
)
def test_absurd_parachute_sizes_are_refused_not_a_500(
    client: TestClient, plan: dict[str, Any], chute: dict[str, float], field: str
) -> None:
    plan["rocket"]["drogue"] = chute
    response = client.post("/api/v1/drift", json=plan)
    assert response.status_code == 422, response.text
    assert field in [e["field"] for e in response.json()["errors"]]
