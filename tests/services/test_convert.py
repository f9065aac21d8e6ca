"""Plan -> physics: units converted once, directions turned once, errors named by field."""

from __future__ import annotations

import math
from typing import Any

import pytest

from app.errors import PlanError
from app.schemas.plan import Plan
from app.services.convert import (
    atmosphere_from_plan,
    descent_body_from_plan,
    flight_from_plan,
    wind_profile_from_plan,
)


def _plan(data: dict[str, Any]) -> Plan:
    return Plan.model_validate(data)


def test_example_converts_to_si(plan: dict[str, Any]) -> None:
    p = _plan(plan)
    profile = wind_profile_from_plan(p)
    # Sorted bottom-up whatever the input order; 24,000 ft and 25 kt in SI.
    assert [lv.altitude_m_amsl for lv in profile.levels] == sorted(
        lv.altitude_m_amsl for lv in profile.levels
    )
    top = profile.levels[-1]
    assert top.altitude_m_amsl == pytest.approx(24_000 * 0.3048)
    assert top.speed_ms == pytest.approx(25 * 1852 / 3600)
    assert top.direction_from_deg == 50
    body = descent_body_from_plan(p)
    assert body.main is not None
    assert body.main.value == pytest.approx(2.0 * math.pi * (60 * 0.0254) ** 2 / 4)
    assert body.mass_kg == 8.0
    atm = atmosphere_from_plan(p)
    assert atm.rho0_kgm3 == 1.25 and atm.r_j_per_kgk == 287.04
    flight = flight_from_plan(p)
    assert flight.apogee_m_amsl == pytest.approx((24_000 + 750) * 0.3048)
    assert flight.main_deploy_m_agl == pytest.approx(304.8)


@pytest.mark.parametrize(
    ("unit", "factor"), [("kt", 0.514444), ("mph", 0.44704), ("ms", 1.0), ("kmh", 1 / 3.6)]
)
def test_speed_units(plan: dict[str, Any], unit: str, factor: float) -> None:
    plan["wind"]["speed_unit"] = unit
    profile = wind_profile_from_plan(_plan(plan))
    assert profile.levels[-1].speed_ms == pytest.approx(25 * factor, rel=1e-5)


def test_metre_altitudes_and_toward_directions(plan: dict[str, Any]) -> None:
    plan["wind"] = {
        "altitude_unit": "m",
        "speed_unit": "ms",
        "direction": "toward",
        "levels": [
            {"altitude": 3000, "direction_deg": 270, "speed": 10},
            {"altitude": 0, "direction_deg": 350, "speed": 2},
        ],
    }
    profile = wind_profile_from_plan(_plan(plan))
    assert [lv.altitude_m_amsl for lv in profile.levels] == [0.0, 3000.0]
    # Air moving toward 270 (west) blows FROM 090; toward 350 is from 170.
    assert [lv.direction_from_deg for lv in profile.levels] == [170.0, 90.0]


def test_site_temperature_sets_t0(plan: dict[str, Any]) -> None:
    plan["atmosphere"]["site_temperature_c"] = 20.0
    atm = atmosphere_from_plan(_plan(plan))
    assert atm.t0_k == pytest.approx(293.15 + 0.008 * 750 * 0.3048)
    assert float(atm.temperature_k(750 * 0.3048)) == pytest.approx(293.15)


def test_missing_wind_names_wind(plan: dict[str, Any]) -> None:
    del plan["wind"]
    with pytest.raises(PlanError) as info:
        wind_profile_from_plan(_plan(plan))
    assert info.value.errors[0].field == "wind"


def test_direction_360_is_north(plan: dict[str, Any]) -> None:
    plan["wind"]["levels"][0]["direction_deg"] = 360
    profile = wind_profile_from_plan(_plan(plan))
    assert profile.levels[-1].direction_from_deg == 0.0


def test_flight_without_main_has_no_deployment(plan: dict[str, Any]) -> None:
    del plan["rocket"]["main"]
    assert flight_from_plan(_plan(plan)).main_deploy_m_agl is None
