"""CSV wind profiles -> the plan's Wind, units from the header or the parameters."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.errors import PlanError
from app.formats import csv_wind

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"


def test_profile_with_units_in_the_header() -> None:
    wind = csv_wind.parse((FIXTURES / "profile_m_ms.csv").read_text())
    assert (wind.altitude_unit, wind.speed_unit, wind.direction) == ("m", "ms", "from")
    got = [(lv.altitude, lv.speed, lv.direction_deg, lv.sigma_speed) for lv in wind.levels]
    assert got == [
        (6000, 18.0, 260, 2.0),
        (3000, 12.0, 245, 1.5),
        (1000, 7.5, 220, 1.3),
        (120, 3.0, 200, 1.0),
    ]
    assert wind.source == "CSV wind profile, 4 levels"


def test_header_forms_semicolons_and_sigma_in_another_unit() -> None:
    text = "Altitude (ft);Speed [kt];Direction_toward;Sigma_ms;Temperature;Variable\n"
    text += "0;10;90;0.5144444;12.5;no\n1000;20;95;1;;yes\n"
    wind = csv_wind.parse(text)
    assert (wind.altitude_unit, wind.speed_unit, wind.direction) == ("ft", "kt", "toward")
    low, high = wind.levels[1], wind.levels[0]
    assert low.sigma_speed == pytest.approx(1.0, rel=1e-6)  # 0.514 m/s = 1 kt
    assert high.sigma_speed == pytest.approx(3600 / 1852, rel=1e-9)
    assert (low.temperature_c, high.temperature_c) == (12.5, None)
    assert (low.variable, high.variable) == (False, True)


def test_units_from_parameters() -> None:
    wind = csv_wind.parse(
        "altitude,speed,direction\n0,5,180\n", altitude_unit="m", speed_unit="mph"
    )
    assert (wind.altitude_unit, wind.speed_unit) == ("m", "mph")


@pytest.mark.parametrize(
    ("text", "kwargs", "expected"),
    [
        ("", {}, "empty"),
        ("altitude,speed_kt,direction\n0,1,2\n", {}, "the altitude column gives no unit"),
        ("altitude_ft,speed,direction\n0,1,2\n", {}, "the speed column gives no unit"),
        ("altitude_ft,speed_kt\n0,1\n", {}, "no direction column"),
        ("alt_ft,speed_kt,direction,gust\n0,1,2,3\n", {}, "header cell 'gust' is not a known"),
        ("altitude_yd,speed_kt,direction\n0,1,2\n", {}, "altitude unit 'yd' is not one of"),
        (
            "altitude_ft,speed_kt,direction\n0,1,2\n",
            {"speed_unit": "ms"},
            "header says speed in kt",
        ),
        ("altitude_ft,speed_kt,direction\n0,1\n", {}, "line 2: expected 3 cells"),
        ("altitude_ft,speed_kt,direction\n0,1,south\n", {}, "line 2: direction: expected a number"),
        (
            "altitude_ft,speed_kt,direction\n0,1,2\n0,3,4\n",
            {},
            "line 3: altitude 0 ft is given twice",
        ),
        ("altitude_ft,speed_kt,direction\n0,1,400\n", {}, "line 2: direction_deg"),
        ("altitude_ft,speed_kt,direction\n", {}, "no rows under it"),
    ],
)
def test_bad_csv(text: str, kwargs: dict[str, str], expected: str) -> None:
    with pytest.raises(PlanError) as info:
        csv_wind.parse(text, **kwargs)
    [error] = info.value.errors
    assert error.field == "text"
    assert expected in error.message
