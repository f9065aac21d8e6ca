"""services.wind: dispatch, and the hint when the text is in another format than chosen."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.errors import PlanError
from app.services import wind

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"


@pytest.mark.parametrize(
    ("name", "looks_like"),
    [
        ("f214_bristol.txt", "f214"),
        ("f214_tabs_nodate.txt", "f214"),
        ("fb_kwno_121200.txt", "fb"),
        ("wyoming_larkhill_2026061312.html", "wyoming"),
        ("wyoming_larkhill_2026061312.csv", "wyoming_csv"),
        ("profile_m_ms.csv", "csv"),
        ("openmeteo_bristol_2026-06-13.json", None),
    ],
)
def test_detect(name: str, looks_like: str | None) -> None:
    assert wind.detect((FIXTURES / name).read_text()) == looks_like


def test_wrong_format_error_says_what_the_text_looks_like() -> None:
    text = (FIXTURES / "wyoming_larkhill_2026061312.html").read_text()
    with pytest.raises(PlanError) as info:
        wind.parse("fb", text)
    message = info.value.errors[0].message
    assert message.startswith("not an FB winds aloft bulletin: expected an 'FT  3000")
    assert message.endswith("choose format 'wyoming')")


def test_text_in_no_format_gets_no_hint() -> None:
    with pytest.raises(PlanError) as info:
        wind.parse("f214", "Dear RSO,\nthe forecast is attached.\n")
    message = info.value.errors[0].message
    assert "no F214 level found" in message and "looks like" not in message


def test_unknown_format() -> None:
    with pytest.raises(PlanError) as info:
        wind.parse("grib2", "x")
    assert info.value.errors[0].field == "format"
    assert "f214, fb, wyoming, wyoming_csv, csv" in info.value.errors[0].message
