"""US winds aloft forecast (FB, formerly FD) as issued by the NWS (FBUS31 KWNO ...).

The table is fixed-width: the ``FT`` header gives the altitudes (ft MSL) and each station
row has one group per altitude, right-aligned under it; a group is left blank when the
level is too near the station (below 1,500 ft AGL) or has no temperature (3,000 ft).
Groups decode as:

- ``DDss``: direction DD x 10 deg true (from), speed ss kt, no temperature;
- ``DDss+TT`` / ``DDss-TT``: with the temperature in degC;
- ``DDssTT`` (above ``TEMPS NEG ABV 24000``): temperature -TT, the sign left out;
- DD 51-86: the speed is 100 kt or more: direction (DD - 50) x 10, speed ss + 100;
- ``9900``: light and variable (under 5 kt): taken here as 5 kt (the upper bound, so the
  drift is not understated) with the variable flag and a neighbour level's direction;
- ``7799``: 270 deg at 199 kt *or more* (the code's ceiling): flagged in ``notes``.

The window is the bulletin's ``FOR USE hhmm-hhmmZ`` around its ``VALID ddhhmmZ`` time.
The bulletin gives only the day of the month: it is resolved to the date nearest the
reference date (today in UTC unless given), see :func:`resolve_day`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from datetime import UTC, date, datetime, time, timedelta

from app.errors import PlanError
from app.formats.wind_common import (
    RawLevel,
    build_wind,
    check_repeated,
    fill_variable_directions,
    numbered_lines,
    resolve_day,
    text_error,
)
from app.schemas.plan import Wind

LIGHT_AND_VARIABLE_KT = 5.0
_HEADER = re.compile(r"^\s*FT\s+\d")
_STATION_ROW = re.compile(r"^([A-Z0-9]{3,4})(?:\s|$)")
_VALID = re.compile(r"\bVALID\s+(\d{2})(\d{2})(\d{2})Z", re.IGNORECASE)
_FOR_USE = re.compile(r"\bFOR\s+USE\s+(\d{2})(\d{2})-(\d{2})(\d{2})Z", re.IGNORECASE)
_BASED_ON = re.compile(r"\bDATA\s+BASED\s+ON\s+(\d{6}Z)", re.IGNORECASE)
_NEG_ABOVE = re.compile(r"\bTEMPS\s+NEG\s+ABV\s+(\d+)", re.IGNORECASE)
_GROUP = re.compile(r"^(\d{2})(\d{2})(?:([+-])(\d{2})|(\d{2}))?$")
_ALIGN_TOLERANCE = 1


@dataclass(frozen=True)
class _Column:
    altitude_ft: int
    end: int  # index of the label's last character


@dataclass(frozen=True)
class _Row:
    station: str
    line_no: int
    line: str
    header_line_no: int
    columns: tuple[_Column, ...]


def parse(text: str, *, station: str | None = None, reference_date: date | None = None) -> Wind:
    """Read one station's row of an FB bulletin into the plan's Wind (ft MSL, kt)."""
    lines = numbered_lines(text)
    rows = _station_rows(lines)
    row = _choose(rows, station)
    neg_above = _neg_above(text)
    notes: list[str] = []
    levels = _decode_row(row, neg_above, notes)
    if not levels:
        raise text_error(row.line_no, f"station {row.station}: no wind group in its row")
    check_repeated(levels, "ft")
    fill_variable_directions(levels, notes, "ft")
    valid_from, valid_to, valid_text = _window(lines, reference_date, notes)
    based = _BASED_ON.search(text)
    source = f"FB winds aloft, station {row.station}"
    if based:
        source += f", data based on {based.group(1)}"
    if valid_text:
        source += f", {valid_text}"
    return build_wind(
        levels,
        altitude_unit="ft",
        speed_unit="kt",
        source=source,
        station=row.station,
        valid_from=valid_from,
        valid_to=valid_to,
        notes=notes,
    )


def stations(text: str) -> list[str]:
    """The station identifiers of the bulletin, in their order."""
    return [r.station for r in _station_rows(numbered_lines(text))]


def _station_rows(lines: list[tuple[int, str]]) -> list[_Row]:
    rows: list[_Row] = []
    columns: tuple[_Column, ...] | None = None
    header_line_no = 0
    for line_no, raw in lines:
        line = raw.expandtabs()
        if _HEADER.match(line):
            columns = tuple(
                _Column(int(m.group(0)), m.end() - 1) for m in re.finditer(r"\d+", line)
            )
            header_line_no = line_no
            continue
        match = _STATION_ROW.match(line)
        if columns is None or not match or not line[len(match.group(1)) :].strip():
            continue
        rows.append(_Row(match.group(1), line_no, line, header_line_no, columns))
    if not rows:
        raise text_error(
            None,
            "not an FB winds aloft bulletin: expected an 'FT  3000    6000 ...' header line "
            "followed by station rows such as 'MSP 3332 3229+07'; no such header or row "
            f"in the {len(lines)} lines given",
        )
    return rows


def _choose(rows: list[_Row], station: str | None) -> _Row:
    present = ", ".join(r.station for r in rows)
    if station is None or not station.strip():
        if len(rows) == 1:
            return rows[0]
        raise PlanError.single(
            "station",
            f"choose the station to read: the bulletin has {len(rows)} stations ({present})",
        )
    wanted = station.strip().upper()
    for candidate in (wanted, wanted[1:] if len(wanted) == 4 and wanted[0] == "K" else None):
        for row in rows:
            if row.station == candidate:
                return row
    raise PlanError.single(
        "station",
        f"{station.strip()} not found in the bulletin: expected a row starting with "
        f"{wanted} under the FT header (line {rows[0].header_line_no}); stations present: "
        f"{present}",
    )


def _neg_above(text: str) -> int:
    match = _NEG_ABOVE.search(text)
    return int(match.group(1)) if match else 24_000


def _decode_row(row: _Row, neg_above: int, notes: list[str]) -> list[RawLevel]:
    station_end = len(row.station)
    taken: dict[int, str] = {}
    levels: list[RawLevel] = []
    for match in re.finditer(r"\S+", row.line):
        if match.start() < station_end:
            continue
        column = _column_for(match.end() - 1, row.columns)
        if column is None:
            raise text_error(
                row.line_no,
                f"group {match.group(0)!r} at column {match.start() + 1} lines up with no "
                f"altitude of the FT header on line {row.header_line_no} (groups are "
                "right-aligned under their altitude)",
            )
        if column.altitude_ft in taken:
            raise text_error(
                row.line_no,
                f"groups {taken[column.altitude_ft]!r} and {match.group(0)!r} both fall under "
                f"{column.altitude_ft} ft of the FT header on line {row.header_line_no}",
            )
        taken[column.altitude_ft] = match.group(0)
        levels.append(_decode_group(match.group(0), column.altitude_ft, row, neg_above, notes))
    return levels


def _column_for(end: int, columns: tuple[_Column, ...]) -> _Column | None:
    best = min(columns, key=lambda c: abs(c.end - end))
    return best if abs(best.end - end) <= _ALIGN_TOLERANCE else None


def _decode_group(
    group: str, altitude_ft: int, row: _Row, neg_above: int, notes: list[str]
) -> RawLevel:
    match = _GROUP.match(group)
    where = f"{altitude_ft} ft group {group!r}"
    if not match:
        raise text_error(
            row.line_no, f"{where}: expected DDss, DDss+TT, DDss-TT or DDssTT (digits)"
        )
    dd, ss, sign, signed_tt, unsigned_tt = match.groups()
    temperature: float | None = None
    if signed_tt is not None:
        temperature = float(signed_tt) * (-1.0 if sign == "-" else 1.0)
    elif unsigned_tt is not None:
        if altitude_ft <= neg_above:
            raise text_error(
                row.line_no,
                f"{where}: a temperature without a sign is only used above {neg_above} ft "
                "(TEMPS NEG ABV); expected DDss+TT or DDss-TT here",
            )
        temperature = -float(unsigned_tt)
    code, speed = int(dd), float(ss)
    if code == 99 and speed == 0:
        notes.append(
            f"{altitude_ft} ft: 9900 light and variable, taken as {LIGHT_AND_VARIABLE_KT:g} kt"
        )
        return RawLevel(altitude_ft, None, LIGHT_AND_VARIABLE_KT, row.line_no, True, temperature)
    if 51 <= code <= 86:
        code -= 50
        speed += 100
    elif not 1 <= code <= 36:
        raise text_error(
            row.line_no,
            f"{where}: direction code {dd} is not 01-36, 51-86 (+100 kt) or 9900",
        )
    if speed >= 199:
        notes.append(
            f"{altitude_ft} ft: {group[:4]} means 199 kt or more (the code's ceiling); "
            "taken as 199 kt, the real wind may be stronger"
        )
    return RawLevel(altitude_ft, code * 10.0, speed, row.line_no, False, temperature)


def _window(
    lines: list[tuple[int, str]], reference_date: date | None, notes: list[str]
) -> tuple[datetime | None, datetime | None, str | None]:
    for line_no, line in lines:
        valid = _VALID.search(line)
        if not valid:
            continue
        day, hour, minute = (int(g) for g in valid.groups())
        if day < 1 or day > 31 or hour > 23 or minute > 59:
            raise text_error(line_no, f"VALID {valid.group(0)!r}: expected ddhhmmZ")
        valid_day = resolve_day(day, reference_date)
        valid_at = datetime.combine(valid_day, time(hour, minute), tzinfo=UTC)
        notes.append(
            f"VALID day {day:02d} read as {valid_day.isoformat()} (the date with that day "
            "nearest the reference date)"
        )
        use = _FOR_USE.search(line)
        stamp = f"{day:02d}{hour:02d}{minute:02d}Z"
        if not use:
            notes.append(f"VALID {stamp} without FOR USE hhmm-hhmmZ: the window is not known")
            return None, None, f"valid {stamp}"
        h0, m0, h1, m1 = (int(g) for g in use.groups())
        if h0 > 24 or h1 > 24 or m0 > 59 or m1 > 59:
            raise text_error(line_no, f"{use.group(0)!r}: expected FOR USE hhmm-hhmmZ")
        midnight = datetime.combine(valid_day, time(0, 0), tzinfo=UTC)
        start = midnight + timedelta(hours=h0, minutes=m0)
        end = midnight + timedelta(hours=h1, minutes=m1)
        if start > valid_at:  # the window opened the day before (e.g. 2100-0600Z)
            start -= timedelta(days=1)
        if end < valid_at:
            end += timedelta(days=1)
        return start, end, f"valid {stamp} for use {h0:02d}{m0:02d}-{h1:02d}{m1:02d}Z"
    notes.append("no VALID line: the bulletin's validity window is not known")
    return None, None, None
