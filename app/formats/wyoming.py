"""Radiosonde soundings from the University of Wyoming (weather.uwyo.edu/upperair).

Two forms:

- TEXT:LIST, the HTML page: an ``<H2>`` naming the station and time ("72357 OUN Norman
  Observations at 00Z 04 May 1999") and a ``<PRE>`` table of 7-character right-aligned
  columns (PRES hPa, HGHT m MSL, TEMP C, ..., DRCT deg from, SKNT knot, ...). A cell with no
  value is blank. The table alone (pasted without the page) is accepted too.
- TEXT:CSV, the newer service: a header ``time,longitude,latitude,pressure_hPa,
  geopotential height_m,...,wind direction_degree,wind speed_m/s`` and one row per level.

Levels without a wind (DRCT or speed blank) are skipped and counted in ``notes``. Two rows
at one height are merged when they carry the same wind (noted) and rejected otherwise. A
sounding is an observation, not a forecast: its validity is taken as the observation time
to 12 h later (the next of the 00Z / 12Z soundings), which ``notes`` says.
"""

from __future__ import annotations

import csv
import html
import re
from collections.abc import Callable, Iterator
from datetime import UTC, datetime, timedelta

from app.formats.wind_common import RawLevel, build_wind, numbered_lines, text_error, thin
from app.schemas.plan import Wind

SOUNDING_VALID_H = 12
COLUMN_WIDTH = 7
_H2 = re.compile(
    r"<H2>\s*(.*?)\s+Observations\s+at\s+(\d{2})Z\s+(\d{1,2})\s+([A-Za-z]{3})\s+(\d{4})\s*</H2>",
    re.IGNORECASE | re.DOTALL,
)
_PRE = re.compile(r"<PRE>(.*?)</PRE>", re.IGNORECASE | re.DOTALL)
_MONTHS = {
    m: i
    for i, m in enumerate(
        ["JAN", "FEB", "MAR", "APR", "MAY", "JUN", "JUL", "AUG", "SEP", "OCT", "NOV", "DEC"], 1
    )
}
_LIST_NEEDS = ("HGHT", "DRCT", "SKNT")
_EXPECTED_LIST = (
    "a Wyoming TEXT:LIST sounding: a table whose header line names PRES HGHT ... DRCT SKNT "
    "in 7-character columns"
)


def parse_list(text: str, *, station: str | None = None) -> Wind:
    """The TEXT:LIST page (or its table) into the plan's Wind (m MSL, kt)."""
    notes: list[str] = []
    heading = _H2.search(text)
    observed: datetime | None = None
    name = station
    if heading:
        name = station or " ".join(html.unescape(heading.group(1)).split())
        observed = _heading_time(heading)
    else:
        notes.append("no <H2> heading: the station and observation time are not known")
    block_start, block = _table_block(text)
    rows = _list_rows(block, block_start, notes)
    return _finish(rows, "Wyoming sounding TEXT:LIST", name, observed, "kt", notes)


def parse_csv(text: str, *, station: str | None = None) -> Wind:
    """The TEXT:CSV service's answer into the plan's Wind (m MSL, m/s)."""
    lines = text.splitlines()
    if not lines:
        raise text_error(None, "empty: expected a Wyoming TEXT:CSV header line")
    # one list item a line (splitlines knows every line end), so line numbers stay true
    reader = csv.reader(lines, strict=True)
    try:
        header = [h.strip().lower() for h in next(reader)]
    except csv.Error as exc:
        raise text_error(1, f"not CSV: {exc}") from exc
    height = _find_column(header, ("geopotential height",), "geopotential height_m")
    direction = _find_column(header, ("wind direction",), "wind direction_degree")
    speed = _find_column(header, ("wind speed",), "wind speed_m/s")
    speed_unit = _csv_speed_unit(header[speed])
    temp = _optional_column(header, "temperature_c")
    when, lat, lon = (_optional_column(header, n) for n in ("time", "latitude", "longitude"))
    notes: list[str] = []
    rows: list[RawLevel] = []
    skipped = 0
    observed: datetime | None = None
    where: str | None = None
    for line_no, raw_cells in enumerate(_rows(reader), start=2):
        cells = [c.strip() for c in raw_cells]
        if not any(cells):
            continue
        if len(cells) < len(header):
            raise text_error(
                line_no, f"expected {len(header)} comma-separated cells, found {len(cells)}"
            )
        if observed is None and when is not None and cells[when]:
            observed = _csv_time(line_no, cells[when])
        if where is None and lat is not None and lon is not None and cells[lat]:
            where = f"lat {cells[lat]}, lon {cells[lon]}"
        if not cells[height] or not cells[direction] or not cells[speed]:
            skipped += 1
            continue
        rows.append(
            RawLevel(
                altitude=_number(line_no, cells[height], "geopotential height"),
                direction_deg=_number(line_no, cells[direction], "wind direction"),
                speed=_number(line_no, cells[speed], "wind speed"),
                line_no=line_no,
                temperature_c=_number(line_no, cells[temp], "temperature")
                if temp is not None and cells[temp]
                else None,
            )
        )
    if skipped:
        notes.append(f"{skipped} levels without a wind skipped")
    return _finish(rows, "Wyoming sounding TEXT:CSV", station or where, observed, speed_unit, notes)


def _rows(reader: Iterator[list[str]]) -> Iterator[list[str]]:
    line_no = 1
    while True:
        line_no += 1
        try:
            yield next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            raise text_error(line_no, f"not CSV: {exc}") from exc


def _heading_time(heading: re.Match[str]) -> datetime:
    hour, day, month_name, year = heading.group(2, 3, 4, 5)
    month = _MONTHS.get(month_name.upper())
    if month is None:
        raise text_error(None, f"<H2>: month {month_name!r} is not a month name")
    try:
        return datetime(int(year), month, int(day), int(hour), tzinfo=UTC)
    except ValueError as exc:
        raise text_error(None, f"<H2>: the observation time is not a date ({exc})") from exc


def _table_block(text: str) -> tuple[int, str]:
    """The first <PRE> holding the sounding table, and the line number it starts on."""
    for match in _PRE.finditer(text):
        if all(name in match.group(1) for name in _LIST_NEEDS):
            return text.count("\n", 0, match.start(1)) + 1, match.group(1)
    if all(name in text for name in _LIST_NEEDS):
        return 1, text
    raise text_error(
        None,
        f"expected {_EXPECTED_LIST}; no line naming {', '.join(_LIST_NEEDS)} was found "
        f"in the {len(text.splitlines())} lines given",
    )


def _list_rows(block: str, first_line: int, notes: list[str]) -> list[RawLevel]:
    columns: dict[str, int] | None = None
    rows: list[RawLevel] = []
    skipped = 0
    for offset, line in numbered_lines(block):
        line_no = first_line + offset - 1
        if columns is None:
            if all(re.search(rf"\b{n}\b", line) for n in _LIST_NEEDS):
                # a column is named by the word right-aligned at its end
                columns = {
                    m.group(0): (m.end() - 1) // COLUMN_WIDTH
                    for m in re.finditer(r"[A-Za-z]+", line)
                }
            continue
        stripped = line.strip()
        if not stripped or stripped.startswith("-") or not re.match(r"^[\d.+-]", stripped):
            continue  # the units line, the dashed rules
        cell = _cells(line)
        height, drct, sknt = (cell(columns[n]) for n in _LIST_NEEDS)
        if not drct or not sknt or not height:
            skipped += 1
            continue
        temp = cell(columns["TEMP"]) if "TEMP" in columns else ""
        rows.append(
            RawLevel(
                altitude=_number(line_no, height, "HGHT"),
                direction_deg=_number(line_no, drct, "DRCT"),
                speed=_number(line_no, sknt, "SKNT"),
                line_no=line_no,
                temperature_c=_number(line_no, temp, "TEMP") if temp else None,
            )
        )
    if columns is None:
        raise text_error(first_line, f"expected {_EXPECTED_LIST}; no header line found")
    if skipped:
        notes.append(f"{skipped} levels without a wind (DRCT or SKNT blank) skipped")
    return rows


def _cells(line: str) -> Callable[[int], str]:
    def cell(index: int) -> str:
        return line[index * COLUMN_WIDTH : (index + 1) * COLUMN_WIDTH].strip()

    return cell


def _finish(
    rows: list[RawLevel],
    form: str,
    station: str | None,
    observed: datetime | None,
    speed_unit: str,
    notes: list[str],
) -> Wind:
    if not rows:
        raise text_error(
            None,
            f"the sounding has no winds: expected levels with a direction and a speed "
            f"({form}); every level's wind is blank",
        )
    merged = thin(_merge_repeated(rows, notes), notes, "m")
    valid_to = None
    if observed is not None:
        valid_to = observed + timedelta(hours=SOUNDING_VALID_H)
        notes.append(
            f"a sounding is an observation: taken as valid for {SOUNDING_VALID_H} h after "
            f"{observed:%Y-%m-%d %H:%MZ} (until the next 00Z / 12Z sounding)"
        )
    source = f"{form}, {len(merged)} levels"
    if station:
        source += f", {station}"
    if observed is not None:
        source += f", observed {observed:%Y-%m-%d %H:%MZ}"
    return build_wind(
        merged,
        altitude_unit="m",
        speed_unit=speed_unit,
        source=source,
        station=station,
        valid_from=observed,
        valid_to=valid_to,
        notes=notes,
    )


def _merge_repeated(rows: list[RawLevel], notes: list[str]) -> list[RawLevel]:
    by_height: dict[float, RawLevel] = {}
    merged: list[str] = []
    for row in rows:
        first = by_height.get(row.altitude)
        if first is None:
            by_height[row.altitude] = row
            continue
        if (first.direction_deg, first.speed) != (row.direction_deg, row.speed):
            raise text_error(
                row.line_no,
                f"height {row.altitude:g} m is repeated with a different wind (line "
                f"{first.line_no}: {first.direction_deg:g} deg {first.speed:g}; here "
                f"{row.direction_deg:g} deg {row.speed:g}): one wind per height expected",
            )
        merged.append(f"{row.altitude:g} m (lines {first.line_no} and {row.line_no})")
    if merged:
        shown = ", ".join(merged[:5]) + (f" and {len(merged) - 5} more" if len(merged) > 5 else "")
        notes.append(f"height given twice with the same wind, merged: {shown}")
    return list(by_height.values())


def _number(line_no: int, value: str, name: str) -> float:
    try:
        number = float(value)
    except ValueError as exc:
        raise text_error(line_no, f"{name}: expected a number, got {value!r}") from exc
    if number != number or number in (float("inf"), float("-inf")):
        raise text_error(line_no, f"{name}: expected a finite number, got {value!r}")
    return number


def _find_column(header: list[str], starts: tuple[str, ...], expected: str) -> int:
    for index, name in enumerate(header):
        if name.startswith(starts):
            return index
    raise text_error(
        1,
        f"expected a Wyoming TEXT:CSV header with a column {expected!r}; the header line "
        f"has {', '.join(repr(h) for h in header[:14])}",
    )


def _optional_column(header: list[str], name: str) -> int | None:
    return header.index(name) if name in header else None


def _csv_speed_unit(name: str) -> str:
    unit = name.rsplit("_", 1)[-1] if "_" in name else ""
    units = {"m/s": "ms", "ms": "ms", "knot": "kt", "kt": "kt", "kn": "kt", "km/h": "kmh"}
    if unit not in units:
        raise text_error(1, f"wind speed column {name!r}: expected a unit _m/s or _knot")
    return units[unit]


def _csv_time(line_no: int, value: str) -> datetime:
    try:
        parsed = datetime.fromisoformat(value.replace("Z", "+00:00"))
    except ValueError as exc:
        raise text_error(line_no, f"time: expected YYYY-MM-DD HH:MM:SS, got {value!r}") from exc
    return parsed.replace(tzinfo=UTC) if parsed.tzinfo is None else parsed.astimezone(UTC)
