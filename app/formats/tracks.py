"""GPS tracks: GPX 1.1, NMEA 0183, Altus Metrum AltOS CSV and a plain CSV.

See docs/landings-and-calibration.md.

Each reader turns a file's text into a :class:`Track`: the position fixes in file order
(time, latitude, longitude, altitude AMSL when the file has one, the AltOS flight state) and
the notes of what was dropped and why (a bad NMEA checksum, a fix quality of 0, too few
satellites, a line that is not a fix). A file with no usable fix is a 422 on ``file``
naming the file. Formats:

- GPX 1.1 (topografix.com/GPX/1/1): ``trkpt`` / ``rtept`` (``lat``, ``lon``, ``ele``,
  ``time``) and ``wpt`` waypoints. Read with defusedxml: no entity expansion, no external
  entities.
- NMEA 0183: ``$--GGA`` (time of day, position, fix quality, satellites, altitude above
  mean sea level) and ``$--RMC`` (time, status A/V, position, date). The checksum (XOR of
  the characters between ``$`` and ``*``, two hex digits) is checked on every line; a line
  without one or with a wrong one is dropped and counted. GGA with fix quality 0 and RMC
  with status V are dropped and counted. Positions are ``ddmm.mmmm`` / ``dddmm.mmmm``.
- AltOS CSV (the "Export CSV" of AltosUI for TeleMetrum / TeleMega / EasyMega): a header
  line starting ``#version`` naming the columns; ``time`` (s from boost), ``state_name``
  (pad, boost, fast, coast, drogue, main, landed), ``height`` (barometric, m above the
  pad), ``nsat``, ``latitude``, ``longitude`` and the SECOND ``altitude`` column (the GPS
  altitude, AMSL; the first is the barometric one). A row with fewer than 4 satellites or
  a 0/0 position is not a fix.
- Plain CSV: ``time, lat, lon[, alt]`` (a header naming them, in any order; ``latitude``,
  ``longitude``, ``altitude`` / ``alt_m`` / ``ele`` are accepted), time as ISO 8601 or
  seconds.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from datetime import UTC, date, datetime, time, timedelta
from typing import Literal

from app.errors import PlanError

TrackFormat = Literal["gpx", "nmea", "altos", "csv"]

MIN_SATELLITES = 4


@dataclass(frozen=True)
class Fix:
    """One position fix. ``t_s`` is seconds on the file's own clock (UTC seconds since the
    epoch when the file gives dates and times, AltOS's seconds from boost otherwise);
    ``alt_m`` is AMSL (GPS); ``state`` the AltOS flight state; ``line`` counts from 1 (the
    file's line; in GPX, the point's number among its kind)."""

    lat_deg: float
    lon_deg: float
    t_s: float | None
    alt_m: float | None
    line: int
    when: datetime | None = None
    state: str | None = None
    height_m: float | None = None


@dataclass(frozen=True)
class Track:
    format: TrackFormat
    filename: str
    fixes: tuple[Fix, ...]
    waypoints: tuple[Fix, ...] = ()
    notes: tuple[str, ...] = field(default_factory=tuple)


def _counted(*counts: tuple[int, str]) -> list[str]:
    """``"<n> <what>"`` for each count above zero, in order: what a reader dropped."""
    return [f"{n} {what}" for n, what in counts if n]


def _no_fix(filename: str, why: str) -> PlanError:
    return PlanError.single("file", f"{filename}: {why}")


def detect_format(text: str) -> TrackFormat:
    """The format of a track file from its content (not its name)."""
    head = text.lstrip("\ufeff \t\r\n")[:2000]
    if head.startswith("<") or "<gpx" in head:
        return "gpx"
    first = head.splitlines()[0] if head else ""
    if first.startswith("#version") or "state_name" in first:
        return "altos"
    lines = [ln.strip() for ln in head.splitlines() if ln.strip()]
    if lines and sum(ln.startswith("$") for ln in lines) * 2 >= len(lines):
        return "nmea"
    return "csv"


def read_track(text: str, filename: str = "file", fmt: TrackFormat | None = None) -> Track:
    """Read a track in ``fmt`` (detected from the content when None)."""
    fmt = fmt or detect_format(text)
    readers = {"gpx": read_gpx, "nmea": read_nmea, "altos": read_altos, "csv": read_csv}
    return readers[fmt](text, filename)


# -- GPX ---------------------------------------------------------------------------------


def _parse_time(value: str | None) -> datetime | None:
    if not value:
        return None
    text = value.strip().replace("Z", "+00:00")
    try:
        moment = datetime.fromisoformat(text)
    except ValueError:
        return None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=UTC)
    return moment.astimezone(UTC)


def _epoch(moment: datetime | None) -> float | None:
    return None if moment is None else moment.timestamp()


def read_gpx(text: str, filename: str = "file") -> Track:
    from defusedxml import ElementTree
    from defusedxml.common import DefusedXmlException

    try:
        root = ElementTree.fromstring(text.lstrip("\ufeff"))
    except (ElementTree.ParseError, DefusedXmlException) as exc:
        raise _no_fix(filename, f"not a readable GPX file ({exc})") from exc
    if not root.tag.endswith("gpx"):
        raise _no_fix(filename, f"not a GPX file (its root element is {root.tag!r})")
    ns = root.tag[: -len("gpx")]
    notes: list[str] = []

    def points(tag: str) -> list[Fix]:
        found: list[Fix] = []
        bad = 0
        for n, el in enumerate(root.iter(f"{ns}{tag}"), start=1):
            try:
                lat = float(el.get("lat", "nan"))
                lon = float(el.get("lon", "nan"))
            except ValueError:
                lat = lon = math.nan
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                bad += 1
                continue
            ele_el = el.find(f"{ns}ele")
            try:
                ele = float(ele_el.text) if ele_el is not None and ele_el.text else None
            except ValueError:
                ele = None
            time_el = el.find(f"{ns}time")
            when = _parse_time(time_el.text if time_el is not None else None)
            found.append(Fix(lat, lon, _epoch(when), ele, n, when=when))
        if bad:
            notes.append(f"{bad} {tag} element(s) without a valid lat/lon dropped")
        return found

    fixes = points("trkpt") or points("rtept")
    waypoints = points("wpt")
    if not fixes and not waypoints:
        raise _no_fix(filename, "the GPX file has no track point, route point or waypoint")
    return Track("gpx", filename, tuple(fixes), tuple(waypoints), tuple(notes))


# -- NMEA 0183 ---------------------------------------------------------------------------

_NMEA = re.compile(r"^\$(?P<body>[^*$]+)(?:\*(?P<sum>[0-9A-Fa-f]{2}))?\s*$")


def nmea_checksum(body: str) -> str:
    """The NMEA 0183 checksum of a sentence's body (between ``$`` and ``*``): XOR, 2 hex."""
    value = 0
    for ch in body.encode("ascii", "replace"):
        value ^= ch
    return f"{value:02X}"


def _nmea_angle(value: str, hemisphere: str, degree_digits: int) -> float:
    if not value or hemisphere not in "NSEW" or not hemisphere:
        raise ValueError("no position")
    degrees = float(value[:degree_digits])
    minutes = float(value[degree_digits:])
    if not 0 <= minutes < 60:
        raise ValueError("minutes out of range")
    angle = degrees + minutes / 60.0
    return -angle if hemisphere in "SW" else angle


def _nmea_time(value: str) -> time:
    hours, minutes, seconds = int(value[0:2]), int(value[2:4]), float(value[4:])
    whole = int(seconds)
    return time(hours, minutes, whole, int(round((seconds - whole) * 1e6)) % 1_000_000)


def read_nmea(text: str, filename: str = "file") -> Track:
    bad_sum = no_sum = quality0 = void = unreadable = other = 0
    gga: list[tuple[int, time, float, float, float | None]] = []
    rmc: list[tuple[int, time, date | None, float, float]] = []
    for line_no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        match = _NMEA.match(line)
        if match is None:
            unreadable += 1
            continue
        body = match["body"]
        if match["sum"] is None:
            no_sum += 1
            continue
        if nmea_checksum(body) != match["sum"].upper():
            bad_sum += 1
            continue
        parts = body.split(",")
        kind = parts[0][2:] if len(parts[0]) == 5 else ""
        try:
            if kind == "GGA":
                if len(parts) < 10:
                    raise ValueError("short")
                if parts[6] in ("", "0"):
                    quality0 += 1
                    continue
                if parts[7] and int(parts[7]) < MIN_SATELLITES:
                    quality0 += 1
                    continue
                lat = _nmea_angle(parts[2], parts[3], 2)
                lon = _nmea_angle(parts[4], parts[5], 3)
                alt = float(parts[9]) if parts[9] else None
                gga.append((line_no, _nmea_time(parts[1]), lat, lon, alt))
            elif kind == "RMC":
                if len(parts) < 10:
                    raise ValueError("short")
                if parts[2] != "A":
                    void += 1
                    continue
                lat = _nmea_angle(parts[3], parts[4], 2)
                lon = _nmea_angle(parts[5], parts[6], 3)
                day = datetime.strptime(parts[9], "%d%m%y").date() if len(parts[9]) == 6 else None
                rmc.append((line_no, _nmea_time(parts[1]), day, lat, lon))
            else:
                other += 1
        except (ValueError, IndexError):
            unreadable += 1
    notes = _counted(
        (bad_sum, "line(s) with a wrong checksum dropped"),
        (no_sum, "line(s) without a checksum dropped"),
        (
            quality0,
            f"GGA line(s) with fix quality 0 (no fix) or fewer than {MIN_SATELLITES} "
            "satellites dropped",
        ),
        (void, "RMC line(s) with status V (no valid fix) dropped"),
        (unreadable, "line(s) that are not a readable GGA/RMC sentence dropped"),
        (other, "sentence(s) other than GGA and RMC ignored"),
    )
    day = next((d for *_x, d, _la, _lo in rmc if d is not None), None)
    fixes: list[Fix] = []
    if gga:
        # The date comes from an RMC line when the log has one; times of day that go
        # backwards have passed midnight.
        offset = 0.0
        last = -1.0
        for line_no, tod, lat, lon, alt in gga:
            seconds = tod.hour * 3600 + tod.minute * 60 + tod.second + tod.microsecond / 1e6
            if seconds + offset < last - 43_200:
                offset += 86_400.0
            t = seconds + offset
            last = t
            when = None
            if day is not None:
                when = datetime.combine(day, time(), UTC) + timedelta(seconds=t)
            fixes.append(Fix(lat, lon, _epoch(when) if when else t, alt, line_no, when=when))
    else:
        for line_no, tod, d, lat, lon in rmc:
            when = datetime.combine(d, tod, UTC) if d is not None else None
            seconds = tod.hour * 3600 + tod.minute * 60 + tod.second + tod.microsecond / 1e6
            fixes.append(Fix(lat, lon, _epoch(when) if when else seconds, None, line_no, when))
        if fixes:
            notes.append("no GGA line: positions from RMC, without altitude")
    if not fixes:
        raise _no_fix(
            filename,
            "no valid GPS fix in the NMEA log" + (f" ({'; '.join(notes)})" if notes else ""),
        )
    return Track("nmea", filename, tuple(fixes), (), tuple(notes))


# -- AltOS CSV ---------------------------------------------------------------------------


def read_altos(text: str, filename: str = "file") -> Track:
    lines = text.lstrip("\ufeff").splitlines()
    if not lines:
        raise _no_fix(filename, "empty file")
    header = [h.strip().lstrip("#") for h in lines[0].split(",")]
    index: dict[str, int] = {}
    altitudes = [i for i, h in enumerate(header) if h == "altitude"]
    for i, h in enumerate(header):
        index.setdefault(h, i)
    missing = [c for c in ("time", "state_name", "latitude", "longitude") if c not in index]
    if missing:
        raise _no_fix(filename, f"not an AltOS CSV: no column {', '.join(missing)}")
    gps_alt = altitudes[1] if len(altitudes) >= 2 else None
    notes: list[str] = []
    if gps_alt is None:
        notes.append("no second 'altitude' column (GPS): altitudes left out")
    few_sats = no_position = unreadable = 0
    fixes: list[Fix] = []
    for line_no, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            t = float(cells[index["time"]])
            lat = float(cells[index["latitude"]])
            lon = float(cells[index["longitude"]])
            nsat = int(float(cells[index["nsat"]])) if "nsat" in index else None
            alt = float(cells[gps_alt]) if gps_alt is not None else None
            height = float(cells[index["height"]]) if "height" in index else None
            state = cells[index["state_name"]].lower()
        except (ValueError, IndexError):
            unreadable += 1
            continue
        if nsat is not None and nsat < MIN_SATELLITES:
            few_sats += 1
            continue
        if (lat == 0 and lon == 0) or not (-90 <= lat <= 90 and -180 <= lon <= 180):
            no_position += 1
            continue
        when = None
        if all(k in index for k in ("year", "month", "day", "hour", "minute", "second")):
            try:
                y, mo, dd, hh, mi, ss = (
                    int(float(cells[index[k]]))
                    for k in ("year", "month", "day", "hour", "minute", "second")
                )
                if y > 2000:
                    when = datetime(y, mo, dd, hh, mi, ss, tzinfo=UTC)
            except (ValueError, IndexError):
                when = None
        fixes.append(Fix(lat, lon, t, alt, line_no, when=when, state=state, height_m=height))
    notes += _counted(
        (few_sats, f"row(s) with fewer than {MIN_SATELLITES} satellites dropped"),
        (no_position, "row(s) without a position (0, 0) dropped"),
        (unreadable, "row(s) that could not be read dropped"),
    )
    if not fixes:
        raise _no_fix(filename, "no valid GPS fix in the AltOS log")
    return Track("altos", filename, tuple(fixes), (), tuple(notes))


# -- plain CSV ---------------------------------------------------------------------------

_CSV_NAMES = {
    "time": "time",
    "t": "time",
    "time_s": "time",
    "timestamp": "time",
    "lat": "lat",
    "latitude": "lat",
    "lat_deg": "lat",
    "lon": "lon",
    "lng": "lon",
    "long": "lon",
    "longitude": "lon",
    "lon_deg": "lon",
    "alt": "alt",
    "altitude": "alt",
    "alt_m": "alt",
    "altitude_m": "alt",
    "ele": "alt",
    "elevation": "alt",
}


def read_csv(text: str, filename: str = "file") -> Track:
    rows = [r for r in csv.reader(io.StringIO(text.lstrip("\ufeff"))) if any(c.strip() for c in r)]
    if not rows:
        raise _no_fix(filename, "empty file")
    first = [c.strip().lower() for c in rows[0]]
    named = [_CSV_NAMES.get(c) for c in first]
    if "lat" in named and "lon" in named:
        cols = {name: i for i, name in enumerate(named) if name}
        body = list(enumerate(rows[1:], start=2))
    else:
        width = len(rows[0])
        if width < 3:
            raise _no_fix(filename, "a plain CSV track needs the columns time, lat, lon[, alt]")
        cols = {"time": 0, "lat": 1, "lon": 2} | ({"alt": 3} if width >= 4 else {})
        body = list(enumerate(rows, start=1))
    fixes: list[Fix] = []
    unreadable = 0
    for line_no, row in body:
        try:
            lat = float(row[cols["lat"]])
            lon = float(row[cols["lon"]])
            alt = float(row[cols["alt"]]) if "alt" in cols and row[cols["alt"]].strip() else None
            when: datetime | None = None
            t: float | None = None
            if "time" in cols:
                raw = row[cols["time"]].strip()
                try:
                    t = float(raw)
                except ValueError:
                    when = _parse_time(raw)
                    if when is None:
                        raise
                    t = when.timestamp()
        except (ValueError, IndexError):
            unreadable += 1
            continue
        if not (-90 <= lat <= 90 and -180 <= lon <= 180) or not all(
            math.isfinite(v) for v in (lat, lon)
        ):
            unreadable += 1
            continue
        fixes.append(Fix(lat, lon, t, alt, line_no, when=when))
    notes = (
        [f"{unreadable} row(s) that are not time, lat, lon[, alt] dropped"] if unreadable else []
    )
    if not fixes:
        raise _no_fix(filename, "no valid position in the CSV (columns time, lat, lon[, alt])")
    return Track("csv", filename, tuple(fixes), (), tuple(notes))


# -- the landing -------------------------------------------------------------------------


@dataclass(frozen=True)
class LandingFix:
    fix: Fix
    how: str


def landing_fix(track: Track) -> LandingFix:
    """The last valid fix on the ground: an AltOS log's last fix in state ``landed`` (its
    last fix when it has none); a GPX file's last waypoint (where someone marked the
    rocket) or else its last track point; the last fix of an NMEA or plain CSV log."""
    if track.format == "altos":
        landed = [f for f in track.fixes if f.state == "landed"]
        if landed:
            return LandingFix(
                landed[-1], f"last GPS fix in state 'landed' (line {landed[-1].line})"
            )
        last = track.fixes[-1]
        return LandingFix(
            last, f"no fix in state 'landed': the last GPS fix (line {last.line}, {last.state})"
        )
    if track.format == "gpx" and track.waypoints:
        return LandingFix(track.waypoints[-1], "the GPX file's last waypoint")
    last = track.fixes[-1]
    if track.format == "gpx":
        return LandingFix(last, f"the file's last track point (point {last.line})")
    return LandingFix(last, f"the last fix of the file (line {last.line})")
