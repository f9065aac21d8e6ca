"""F214 pasted text -> the plan's Wind."""

from __future__ import annotations

from datetime import UTC, date, datetime
from pathlib import Path

import pytest

from app.errors import PlanError
from app.formats import f214

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"


def _text(name: str) -> str:
    return (FIXTURES / name).read_text()


def test_chart_box_with_validity() -> None:
    wind = f214.parse(_text("f214_bristol.txt"))
    assert (wind.altitude_unit, wind.speed_unit, wind.direction) == ("ft", "kt", "from")
    got = [(lv.altitude, lv.direction_deg, lv.speed, lv.temperature_c) for lv in wind.levels]
    assert got == [
        (24_000, 270, 45, -37),
        (18_000, 265, 38, -23),
        (10_000, 250, 25, -7),
        (5_000, 240, 18, 2),
        (2_000, 220, 5, 9),  # VRB: the 1,000 ft level is nearer than the 5,000 ft one
        (1_000, 220, 8, 11),
    ]
    assert [lv.variable for lv in wind.levels] == [False] * 4 + [True, False]
    assert wind.valid_from == datetime(2026, 6, 13, 9, tzinfo=UTC)
    assert wind.valid_to == datetime(2026, 6, 13, 15, tzinfo=UTC)
    assert wind.source is not None and "09-15 UTC 2026-06-13" in wind.source
    assert any("2000 ft: variable" in n for n in wind.notes)


def test_tabs_m_and_ps_temperatures_and_no_date() -> None:
    wind = f214.parse(_text("f214_tabs_nodate.txt"))
    temps = {lv.altitude: lv.temperature_c for lv in wind.levels}
    assert temps[24_000] == -33 and temps[5_000] == 3
    one = next(lv for lv in wind.levels if lv.altitude == 1_000)
    assert one.variable and one.direction_deg == 110  # the only neighbour: 2,000 ft
    # no VALID line at all: validity unknown, and the notes say so
    assert wind.valid_from is None and wind.valid_to is None
    assert any("validity window is not known" in n for n in wind.notes)


def test_valid_without_date_uses_the_reference_date_or_says_it_cannot() -> None:
    text = "VALID 09-15 UTC\n24 | 270 | 45 | -37\n10 | 250 | 25 | -07\n"
    undated = f214.parse(text)
    assert undated.valid_from is None
    assert any("has no date" in n for n in undated.notes)
    dated = f214.parse(text, reference_date=date(2026, 7, 1))
    assert dated.valid_from == datetime(2026, 7, 1, 9, tzinfo=UTC)


@pytest.mark.parametrize(
    ("line", "start", "end"),
    [
        ("VALID 21-03 UTC 2026-06-13", datetime(2026, 6, 13, 21), datetime(2026, 6, 14, 3)),
        ("VALID 0900-1500Z 13/06/2026", datetime(2026, 6, 13, 9), datetime(2026, 6, 13, 15)),
        ("valid 18-24 utc 13 June 2026", datetime(2026, 6, 13, 18), datetime(2026, 6, 14, 0)),
    ],
)
def test_window_forms(line: str, start: datetime, end: datetime) -> None:
    wind = f214.parse(f"{line}\n24 270 45 -37\n1, 220, 8, +11\n")
    assert wind.valid_from == start.replace(tzinfo=UTC)
    assert wind.valid_to == end.replace(tzinfo=UTC)


def test_slash_form_and_no_temperature() -> None:
    wind = f214.parse("24 270/45\n02 VRB/05\n01 220/08\n")
    assert [(lv.direction_deg, lv.speed) for lv in wind.levels] == [(270, 45), (220, 5), (220, 8)]
    assert all(lv.temperature_c is None for lv in wind.levels)


def test_vrb_tie_takes_the_lower_level() -> None:
    wind = f214.parse("6 | 300 | 10\n5 | VRB | 5\n4 | 200 | 10\n")
    assert next(lv for lv in wind.levels if lv.altitude == 5_000).direction_deg == 200


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("FT  3000    6000\nMSP 3332 3229+07\n", "no F214 level found"),
        ("24000 | 270 | 45 | -37\n", "line 1: altitude: 24000 is not in thousands of ft"),
        ("24 | 270 | 45 | -37\n18 | 400 | 38 | -23\n", "line 2: direction: expected degrees"),
        ("24 | 270 | fast | -37\n", "line 1: speed: expected knots"),
        ("24 | 270 | 45 | cold\n", "line 1: temperature: expected degC"),
        ("24 | 270 | 45 | -37 | 1\n", "line 1: expected a row"),
        (
            "10 | 270 | 45\n10 | 250 | 25\n",
            "line 2: altitude 10000 ft is given twice (first on line 1)",
        ),
        ("10 | VRB | 5\n5 | VRB | 3\n", "every level is variable"),
        ("VALID 09-15 UTC 2026-02-30\n10 | 270 | 45\n", "is not a date"),
    ],
)
def test_bad_text_names_the_line_and_what_was_expected(text: str, expected: str) -> None:
    with pytest.raises(PlanError) as info:
        f214.parse(text)
    [error] = info.value.errors
    assert error.field == "text"
    assert expected in error.message


def test_flight_levels() -> None:
    wind = f214.parse("FL240 | 270 | 45 | -37\nfl050 | 240 | 18 | +02\n")
    assert [lv.altitude for lv in wind.levels] == [24_000, 5_000]


def test_many_notes_are_capped_with_a_count() -> None:
    rows = "\n".join(f"{k} | VRB | 5" for k in range(1, 60)) + "\n60 | 270 | 10\n"
    wind = f214.parse(rows)
    assert len(wind.notes) == 50
    assert wind.notes[-1] == "... and 11 more notes"  # 59 VRB notes + 'no VALID line'
