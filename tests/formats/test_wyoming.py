"""University of Wyoming soundings (TEXT:LIST page and TEXT:CSV) -> the plan's Wind."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

import pytest

from app.errors import PlanError
from app.formats import wyoming

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"
KT = 1852.0 / 3600.0


def _text(name: str) -> str:
    return (FIXTURES / name).read_text()


def test_text_list_page() -> None:
    wind = wyoming.parse_list(_text("wyoming_larkhill_2026061312.html"))
    assert (wind.altitude_unit, wind.speed_unit, wind.direction) == ("m", "kt", "from")
    assert wind.station == "03743 Larkhill"
    assert wind.valid_from == datetime(2026, 6, 13, 12, tzinfo=UTC)
    assert wind.valid_to == datetime(2026, 6, 14, 0, tzinfo=UTC)
    heights = [lv.altitude for lv in wind.levels]
    # 1000 hPa (no wind) and 800 hPa (DRCT, SKNT blank) skipped; 769 m given twice: merged
    assert heights == [10470, 9250, 5620, 3034, 1478, 1001, 769, 541, 317, 158]
    low = wind.levels[-1]
    assert (low.direction_deg, low.speed, low.temperature_c) == (230, 8, 18.4)
    assert any("2 levels without a wind" in n for n in wind.notes)
    assert "height given twice with the same wind, merged: 769 m (lines 14 and 15)" in wind.notes
    assert wind.source is not None and "observed 2026-06-13 12:00Z" in wind.source


def test_the_table_pasted_without_the_page() -> None:
    page = _text("wyoming_larkhill_2026061312.html")
    table = page.split("<PRE>")[1].split("</PRE>")[0]
    wind = wyoming.parse_list(table, station="Larkhill")
    assert wind.station == "Larkhill" and wind.valid_from is None
    assert len(wind.levels) == 10
    assert any("no <H2> heading" in n for n in wind.notes)


def test_text_csv_in_metres_per_second() -> None:
    wind = wyoming.parse_csv(_text("wyoming_larkhill_2026061312.csv"))
    assert (wind.altitude_unit, wind.speed_unit) == ("m", "ms")
    assert wind.valid_from == datetime(2026, 6, 13, 11, 4, tzinfo=UTC)
    assert wind.station == "lat 51.2000, lon -1.8000"
    by_height = {lv.altitude: lv for lv in wind.levels}
    assert 1977 not in by_height  # blank wind
    assert by_height[10470].speed == pytest.approx(81 * KT, abs=0.05)
    # the two forms of one sounding agree level by level (within the CSV's 0.1 m/s rounding)
    listed = wyoming.parse_list(_text("wyoming_larkhill_2026061312.html"))
    for level in listed.levels:
        twin = by_height[level.altitude]
        assert twin.direction_deg == level.direction_deg
        assert twin.speed == pytest.approx(level.speed * KT, abs=0.06)


def test_sounding_without_winds_is_an_error() -> None:
    with pytest.raises(PlanError) as info:
        wyoming.parse_list(_text("wyoming_nowind.html"))
    [error] = info.value.errors
    assert error.field == "text" and "the sounding has no winds" in error.message


def test_repeated_height_with_another_wind_is_rejected() -> None:
    with pytest.raises(PlanError) as info:
        wyoming.parse_list(_text("wyoming_repeated_clash.html"))
    message = info.value.errors[0].message
    assert message.startswith("line 15: height 769 m is repeated with a different wind (line 14")


def test_not_a_sounding() -> None:
    with pytest.raises(PlanError) as info:
        wyoming.parse_list("24 | 270 | 45 | -37\n")
    message = info.value.errors[0].message
    assert "expected a Wyoming TEXT:LIST sounding" in message and "HGHT" in message
    with pytest.raises(PlanError) as info:
        wyoming.parse_csv("altitude_ft,speed_kt,direction\n0,1,2\n")
    assert "column 'geopotential height_m'" in info.value.errors[0].message


def test_bad_cell_names_its_line() -> None:
    page = _text("wyoming_larkhill_2026061312.html").replace("   1478", "   14x8")
    with pytest.raises(PlanError) as info:
        wyoming.parse_list(page)
    assert info.value.errors[0].message == "line 17: HGHT: expected a number, got '14x8'"


def test_a_high_resolution_sounding_is_thinned_to_the_plans_cap() -> None:
    head = "time,geopotential height_m,wind direction_degree,wind speed_m/s\n"
    rows = "".join(
        f"2026-06-13 11:00:00,{100 + 5 * i},{i % 360},{i / 500:.3f}\n" for i in range(5001)
    )
    wind = wyoming.parse_csv(head + rows)
    heights = sorted(lv.altitude for lv in wind.levels)
    assert len(heights) == 2000 and heights[0] == 100 and heights[-1] == 100 + 5 * 5000
    assert max(b - a for a, b in zip(heights, heights[1:], strict=False)) <= 15
    assert any("5001 levels thinned to 2000" in n for n in wind.notes)
