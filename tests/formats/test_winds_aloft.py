"""US winds aloft (FB) bulletin -> one station's Wind."""

from __future__ import annotations

from datetime import UTC, date, datetime
from pathlib import Path

import pytest

from app.errors import PlanError
from app.formats import winds_aloft
from app.formats.wind_common import resolve_day

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures" / "wind"
BULLETIN = (FIXTURES / "fb_kwno_121200.txt").read_text()
JUNE = date(2026, 6, 12)


def _levels(station: str) -> dict[float, tuple[float, float, bool, float | None]]:
    wind = winds_aloft.parse(BULLETIN, station=station, reference_date=JUNE)
    return {
        lv.altitude: (lv.direction_deg, lv.speed, lv.variable, lv.temperature_c)
        for lv in wind.levels
    }


def test_stations_in_order() -> None:
    assert winds_aloft.stations(BULLETIN) == ["BRL", "DEN", "OKC", "BOS"]


def test_plain_row_all_group_forms() -> None:
    levels = _levels("BRL")
    assert levels[3000] == (270, 14, False, None)  # DDss, no temperature at 3000 ft
    assert levels[6000] == (280, 22, False, 11)  # DDss+TT
    assert levels[18000] == (300, 52, False, -11)  # DDss-TT
    assert levels[30000] == (300, 84, False, -40)  # DDssTT above 24,000 ft: negative
    assert levels[39000] == (300, 89, False, -55)
    assert len(levels) == 9


def test_high_station_blank_fields_and_100_kt_codes() -> None:
    wind = winds_aloft.parse(BULLETIN, station="DEN", reference_date=JUNE)
    levels = {lv.altitude: (lv.direction_deg, lv.speed, lv.temperature_c) for lv in wind.levels}
    assert sorted(levels) == [9000, 12000, 18000, 24000, 30000, 34000, 39000]
    assert levels[24000] == (260, 105, -27)  # 76 -> 260 deg, 05 + 100 kt
    assert levels[30000] == (270, 110, -43)
    assert levels[34000] == (270, 121, -50)
    assert levels[39000] == (270, 199, -56)  # 7799: 199 kt or more
    assert any("199 kt or more" in n and "39000 ft" in n for n in wind.notes)


def test_light_and_variable_takes_5_kt_and_a_neighbour_direction() -> None:
    okc = _levels("OKC")
    assert okc[3000] == (180, 5, True, None)  # 9900: the 6,000 ft level's direction
    bos = winds_aloft.parse(BULLETIN, station="BOS", reference_date=JUNE)
    nine = next(lv for lv in bos.levels if lv.altitude == 9000)
    # equidistant neighbours 6,000 and 12,000 ft: the lower one's direction
    assert (nine.direction_deg, nine.speed, nine.variable, nine.temperature_c) == (60, 5, True, 1)
    assert any("9900 light and variable" in n for n in bos.notes)


def test_validity_window_source_and_station() -> None:
    wind = winds_aloft.parse(BULLETIN, station="kokc", reference_date=JUNE)
    assert wind.station == "OKC"
    assert wind.valid_from == datetime(2026, 6, 12, 14, tzinfo=UTC)
    assert wind.valid_to == datetime(2026, 6, 12, 21, tzinfo=UTC)
    assert wind.source is not None
    assert "OKC" in wind.source and "121200Z" in wind.source and "1400-2100Z" in wind.source
    assert (wind.altitude_unit, wind.speed_unit) == ("ft", "kt")


def test_window_across_midnight() -> None:
    text = BULLETIN.replace(
        "VALID 121800Z   FOR USE 1400-2100Z", "VALID 130000Z   FOR USE 2100-0600Z"
    )
    wind = winds_aloft.parse(text, station="BRL", reference_date=JUNE)
    assert wind.valid_from == datetime(2026, 6, 12, 21, tzinfo=UTC)
    assert wind.valid_to == datetime(2026, 6, 13, 6, tzinfo=UTC)


@pytest.mark.parametrize(
    ("day", "reference", "expected"),
    [
        (12, date(2026, 6, 12), date(2026, 6, 12)),
        (31, date(2026, 7, 1), date(2026, 7, 31)),
        (30, date(2026, 7, 1), date(2026, 6, 30)),
        (1, date(2026, 12, 31), date(2027, 1, 1)),
        (31, date(2026, 3, 2), date(2026, 3, 31)),
        (29, date(2026, 3, 1), date(2026, 3, 29)),  # no 29 February in 2026
    ],
)
def test_day_of_month_resolves_to_the_nearest_date(
    day: int, reference: date, expected: date
) -> None:
    assert resolve_day(day, reference) == expected


def test_station_choice_errors_name_the_stations_present() -> None:
    with pytest.raises(PlanError) as info:
        winds_aloft.parse(BULLETIN, station="LAX")
    [error] = info.value.errors
    assert error.field == "station"
    assert "LAX not found" in error.message and "BRL, DEN, OKC, BOS" in error.message
    with pytest.raises(PlanError) as info:
        winds_aloft.parse(BULLETIN)
    assert info.value.errors[0].field == "station"
    assert "4 stations" in info.value.errors[0].message


def test_single_station_needs_no_choice() -> None:
    lines = BULLETIN.splitlines()
    one = "\n".join(line for line in lines if not line.startswith(("DEN", "OKC", "BOS")))
    assert winds_aloft.parse(one, reference_date=JUNE).station == "BRL"


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (("2822+11", "2822X11"), "6000 ft group '2822X11': expected DDss"),
        (("3068-24", "4568-24"), "direction code 45"),
        (("2931+06", "293106"), "temperature without a sign is only used above 24000 ft"),
        (("BRL 2714 ", "BRL   2714 "), "lines up with no altitude"),
    ],
)
def test_bad_groups_name_the_line(change: tuple[str, str], expected: str) -> None:
    text = BULLETIN.replace(*change)
    with pytest.raises(PlanError) as info:
        winds_aloft.parse(text, station="BRL", reference_date=JUNE)
    [error] = info.value.errors
    assert error.field == "text"
    assert error.message.startswith("line 7: ")
    assert expected in error.message


def test_not_a_bulletin() -> None:
    with pytest.raises(PlanError) as info:
        winds_aloft.parse("24 | 270 | 45 | -37\n18 | 265 | 38 | -23\n", station="BRL")
    assert "expected an 'FT  3000    6000 ...' header" in info.value.errors[0].message
