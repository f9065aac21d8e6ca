"""METAR and TAF text: the sky an RSO reads on the morning of the launch (issue 19).

A METAR is read by the ``metar`` package (the python-metar project, PyPI ``metar``): its
parser knows the real format (calm ``00000KT``, variable ``VRB03KT`` and ``200V280``,
gusts ``24015G28KT``, ``CAVOK``, vertical visibility ``VV002``, statute miles with
fractions ``1 1/2SM`` and ``M1/4SM``, missing groups ``/////KT``) and lists every group it
could not read, which this module turns into an error naming the group.

No maintained package reads a TAF's change groups into periods with times, so the period
logic is ours (on top of the same group parser): the header ``TAF [AMD|COR] CCCC
DDHHMMZ DDHH/DDHH``, then ``FMDDHHMM`` (from that minute on, everything is replaced),
``BECMG DDHH/DDHH`` (a lasting change over the interval: during it the worse of the old
and new conditions, after it the new ones replace the groups they give), ``TEMPO
DDHH/DDHH`` and ``PROB30``/``PROB40`` [``TEMPO``] ``DDHH/DDHH`` (temporary or possible
conditions: during the interval the worse of the prevailing and those). "Worse" is taken
element by element: more cloud cover, lower cloud base, lower visibility, stronger wind
and gust. That is the reading an RSO makes of a TAF (WMO No. 306 FM 51; FAA AC 00-45H
section 5): the conditions that may occur at the launch time, not only the likeliest.

Cloud cover in tenths from the METAR's oktas, the upper end of each category (the
coverage of a layer is the summation at and below it, so the total is the highest
layer's): FEW 1-2/8 -> 2.5/10, SCT 3-4/8 -> 5/10, BKN 5-7/8 -> 8.75/10, OVC 8/8 -> 10/10
and VV (sky obscured) -> 10/10. The cloud base is the lowest layer's (any cover, AGL;
a VV height is the base). Without a layer: SKC says the sky is clear; CLR (automated
stations, none below 12,000 ft), NCD (none detected, same sensor limit) and CAVOK or
NSC (none below 5,000 ft) give ``clear_below_m``, the height up to which the report vouches
for a clear sky.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime, timedelta

from metar import Metar as _metar

from app.errors import FieldError, PlanError
from app.physics.sky import SkyState
from app.units import FT, KT, STATUTE_MILE

KT_MS = KT
STATUTE_MILE_M = STATUTE_MILE
TENTHS = {"FEW": 2.5, "SCT": 5.0, "BKN": 8.75, "OVC": 10.0, "VV": 10.0}
CLR_LIMIT_M = 12_000 * FT  # US automated stations report clouds up to 12,000 ft
CAVOK_LIMIT_M = 5_000 * FT  # CAVOK / NSC: no cloud below 5,000 ft (or the MSA)

_TIME_RE = re.compile(r"^(\d\d)(\d\d)(\d\d)Z$")
_PERIOD_RE = re.compile(r"^(\d\d)(\d\d)/(\d\d)(\d\d)$")
_FM_RE = re.compile(r"^FM(\d\d)(\d\d)(\d\d)$")
_PROB_RE = re.compile(r"^PROB(30|40)$")
# TAF groups the METAR parser does not know and the sky rules do not need.
_TAF_ONLY_RE = re.compile(r"^(NSW|T[XN]M?\d\d/\d{4}Z|WS\d{3}/\d{5}KT|QNH\d{4}INS|AUTO)$")


@dataclass(frozen=True)
class SkyReading(SkyState):
    """The sky of one report or forecast period, SI, heights above the station (AGL)."""

    wind_direction_deg: float | None
    time: datetime | None
    station: str | None
    source: str
    notes: tuple[str, ...] = field(default_factory=tuple)


def _error(field_name: str, message: str) -> PlanError:
    return PlanError(FieldError(field_name, message))


def _tokens(text: str) -> list[str]:
    cleaned = text.replace("=", " ").strip()
    return cleaned.split()


def resolve_day_time(day: int, hour: int, minute: int, reference: datetime) -> datetime:
    """The UTC time of a DDHHMM group: the day of month nearest ``reference``.

    Reports give only the day of the month; of the candidates in the reference's month and
    the months either side, the one nearest the reference wins. Hour 24 is the next day's
    00 (a TAF's period end).
    """
    if not 1 <= day <= 31 or not 0 <= hour <= 24 or not 0 <= minute <= 59:
        raise ValueError(f"day {day}, hour {hour}, minute {minute} is not a time")
    ref = reference.astimezone(UTC)
    candidates = []
    for months in (-1, 0, 1):
        year, month = ref.year, ref.month + months
        if month == 0:
            year, month = year - 1, 12
        elif month == 13:
            year, month = year + 1, 1
        try:
            base = datetime(year, month, day, tzinfo=UTC)
        except ValueError:
            continue  # day 31 in a 30-day month
        candidates.append(base + timedelta(hours=hour, minutes=minute))
    if not candidates:
        raise ValueError(f"day {day} is in none of the months around {ref:%Y-%m}")
    return min(candidates, key=lambda t: abs(t - ref))


def _parse_groups(
    station: str, stamp: str, groups: list[str], field_name: str, what: str
) -> _metar.Metar:
    body = " ".join(g for g in groups if not _TAF_ONLY_RE.match(g))
    code = f"METAR {station} {stamp} {body}".strip()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            parsed = _metar.Metar(code, strict=False)
        except Exception as exc:  # the package raises plain exceptions on odd input
            raise _error(field_name, f"{what}: could not be read ({exc})") from exc
    unread = list(parsed._unparsed_groups)
    if unread:
        names = ", ".join(f"'{g}'" for g in unread)
        raise _error(
            field_name,
            f"{what}: could not read the group{'s' if len(unread) > 1 else ''} {names} "
            "(expected wind like 27015G25KT, visibility like 10SM, 1 1/2SM or 9999, "
            "weather, and cloud like BKN035 or VV002)",
        )
    return parsed


def _sky_of(parsed: _metar.Metar, tokens: list[str], notes: list[str]) -> dict[str, float | None]:
    layers = [(cover, height) for cover, height, _cloud in parsed.sky]
    cover: float | None = None
    base: float | None = None
    clear_below: float | None = None
    given = [c for c, _h in layers if c in TENTHS]
    if given:
        cover = max(TENTHS[c] for c in given)
        heights = [h.value("M") for c, h in layers if c in TENTHS and h is not None]
        if heights:
            base = min(heights)
        else:
            notes.append("a cloud layer has no height (///): its base is not known")
    elif "SKC" in tokens:
        cover = 0.0
    elif "CAVOK" in tokens or "NSC" in tokens:
        cover, clear_below = 0.0, CAVOK_LIMIT_M
        notes.append("CAVOK/NSC: no cloud below 5,000 ft (1,524 m); nothing is said above that")
    elif any(c in ("CLR", "NCD") for c, _h in layers):
        cover, clear_below = 0.0, CLR_LIMIT_M
        notes.append(
            "CLR/NCD (automated): no cloud detected below 12,000 ft (3,658 m); nothing is "
            "said above that"
        )
    return {"cloud_cover_tenths": cover, "cloud_base_m": base, "clear_below_m": clear_below}


def _wind_of(parsed: _metar.Metar, notes: list[str]) -> dict[str, float | None]:
    speed = parsed.wind_speed.value("MPS") if parsed.wind_speed is not None else None
    gust = parsed.wind_gust.value("MPS") if parsed.wind_gust is not None else None
    direction = parsed.wind_dir.value() if parsed.wind_dir is not None else None
    if speed == 0.0:
        notes.append("calm (00000KT)")
    if parsed.wind_dir is None and speed:
        notes.append("variable wind direction (VRB)")
    if parsed.wind_dir_from is not None and parsed.wind_dir_to is not None:
        notes.append(
            f"direction varying {parsed.wind_dir_from.value():03.0f} to "
            f"{parsed.wind_dir_to.value():03.0f} degrees"
        )
    return {"surface_wind_ms": speed, "gust_ms": gust, "wind_direction_deg": direction}


def _visibility_of(parsed: _metar.Metar, tokens: list[str], notes: list[str]) -> float | None:
    if parsed.vis is None:
        return None
    metres = float(parsed.vis.value("M"))
    bound = getattr(parsed.vis, "_gtlt", None)
    if bound == "<":
        notes.append(f"visibility less than {metres:,.0f} m (M prefix)")
    elif bound == ">":
        notes.append(f"visibility more than {metres:,.0f} m (P prefix)")
    if "9999" in tokens or "CAVOK" in tokens:
        notes.append("visibility 10 km or more")
    return metres


def _reading(
    parsed: _metar.Metar,
    tokens: list[str],
    *,
    time: datetime | None,
    station: str | None,
    source: str,
    notes: list[str],
) -> SkyReading:
    visibility = _visibility_of(parsed, tokens, notes)
    sky = _sky_of(parsed, tokens, notes)
    wind = _wind_of(parsed, notes)
    return SkyReading(
        cloud_cover_tenths=sky["cloud_cover_tenths"],
        cloud_base_m=sky["cloud_base_m"],
        clear_below_m=sky["clear_below_m"],
        visibility_m=visibility,
        surface_wind_ms=wind["surface_wind_ms"],
        gust_ms=wind["gust_ms"],
        wind_direction_deg=wind["wind_direction_deg"],
        time=time,
        station=station,
        source=source,
        notes=tuple(notes),
    )


def parse_metar(text: str, reference: datetime, *, field_name: str = "text") -> SkyReading:
    """A METAR (or SPECI) report's sky, wind and visibility.

    ``reference`` (UTC) picks the month of the report's day (the launch time or now). Missing
    groups (``/////KT``, no visibility) give None, never a guess. Anything after ``RMK`` is
    the station's remarks and is not read; a TEMPO/BECMG trend at the end is not applied.
    """
    tokens = _tokens(text)
    if not tokens:
        raise _error(field_name, "empty: paste a METAR such as 'KXYZ 151753Z 27010KT 10SM CLR'")
    if "RMK" in tokens:
        tokens = tokens[: tokens.index("RMK")]
    kind = "METAR"
    if tokens[0] in ("METAR", "SPECI"):
        kind = tokens.pop(0)
    if tokens and tokens[0] in ("COR", "AMD"):
        tokens.pop(0)
    if tokens and tokens[0] == "TAF":
        raise _error(field_name, "this is a TAF, not a METAR: paste it as a TAF")
    if len(tokens) < 2 or not re.match(r"^[A-Z][A-Z0-9]{3}$", tokens[0]):
        raise _error(
            field_name,
            f"could not read the group '{tokens[0]}' as a station: a METAR starts with the "
            "station's four-letter ICAO code (e.g. KXYZ 151753Z ...)",
        )
    station, stamp = tokens[0], tokens[1]
    match = _TIME_RE.match(stamp)
    if match is None:
        raise _error(
            field_name,
            f"could not read the group '{stamp}' as the report time (DDHHMMZ, e.g. 151753Z)",
        )
    day, hour, minute = (int(g) for g in match.groups())
    try:
        when = resolve_day_time(day, hour, minute, reference)
    except ValueError as exc:
        raise _error(field_name, f"the group '{stamp}': {exc}") from exc
    trend: list[str] = []
    body = tokens[2:]
    for i, token in enumerate(body):
        if token in ("TEMPO", "BECMG", "NOSIG"):
            body, trend = body[:i], body[i:]
            break
    parsed = _parse_groups(station, stamp, body, field_name, f"METAR {station}")
    notes: list[str] = []
    if trend and trend != ["NOSIG"]:
        notes.append(f"trend not applied: {' '.join(trend)}")
    return _reading(
        parsed,
        body,
        time=when,
        station=station,
        source=f"{kind} {station} {when:%Y-%m-%d %H:%MZ}",
        notes=notes,
    )


@dataclass(frozen=True)
class TafPeriod:
    """One group of a TAF: ``base`` (the first conditions), FM, BECMG, TEMPO or PROBnn."""

    kind: str
    start: datetime
    end: datetime
    groups: tuple[str, ...]
    reading: SkyReading
    probability: int | None = None
    text: str = ""


@dataclass(frozen=True)
class Taf:
    station: str
    issued: datetime
    valid_from: datetime
    valid_to: datetime
    periods: tuple[TafPeriod, ...]


def _period_times(token: str, reference: datetime) -> tuple[datetime, datetime]:
    match = _PERIOD_RE.match(token)
    if match is None:
        raise ValueError(f"'{token}' is not a period DDHH/DDHH")
    d1, h1, d2, h2 = (int(g) for g in match.groups())
    start = resolve_day_time(d1, h1, 0, reference)
    end = resolve_day_time(d2, h2, 0, start)
    if end <= start:
        raise ValueError(f"'{token}' ends before it starts")
    return start, end


def parse_taf(text: str, reference: datetime, *, field_name: str = "taf") -> Taf:
    """A TAF's header and its groups, each with its times and its sky reading."""
    tokens = _tokens(text)
    if tokens and tokens[0] == "TAF":
        tokens.pop(0)
    while tokens and tokens[0] in ("AMD", "COR"):
        tokens.pop(0)
    if "RMK" in tokens:
        tokens = tokens[: tokens.index("RMK")]
    if len(tokens) < 3:
        raise _error(
            field_name,
            "too short for a TAF: expected 'TAF CCCC DDHHMMZ DDHH/DDHH' and the forecast",
        )
    station, stamp, validity = tokens[0], tokens[1], tokens[2]
    if not re.match(r"^[A-Z][A-Z0-9]{3}$", station):
        raise _error(field_name, f"could not read the group '{station}' as a station")
    match = _TIME_RE.match(stamp)
    if match is None:
        raise _error(field_name, f"could not read the group '{stamp}' as the issue time DDHHMMZ")
    try:
        day, hour, minute = (int(g) for g in match.groups())
        issued = resolve_day_time(day, hour, minute, reference)
        valid_from, valid_to = _period_times(validity, issued)
    except ValueError as exc:
        raise _error(field_name, f"could not read the group '{validity}': {exc}") from exc
    # Split the body at the change groups.
    segments: list[tuple[str, list[str]]] = [("base", [])]
    body = tokens[3:]
    i = 0
    while i < len(body):
        token = body[i]
        if _FM_RE.match(token):
            segments.append((token, []))
        elif token in ("BECMG", "TEMPO"):
            segments.append((token, []))
        elif _PROB_RE.match(token):
            kind = token
            if i + 1 < len(body) and body[i + 1] == "TEMPO":
                kind, i = f"{token} TEMPO", i + 1
            segments.append((kind, []))
        else:
            segments[-1][1].append(token)
        i += 1
    periods: list[TafPeriod] = []
    for head, groups in segments:
        periods.append(_taf_period(head, groups, station, issued, valid_from, valid_to, field_name))
    # An FM period runs to the next FM (or the end of the TAF); so does the base.
    main = [k for k, p in enumerate(periods) if p.kind in ("base", "FM")]
    for a, b in zip(main, [*main[1:], None], strict=True):
        end = valid_to if b is None else periods[b].start
        periods[a] = replace(periods[a], end=end)
    return Taf(station, issued, valid_from, valid_to, tuple(periods))


def _taf_period(
    head: str,
    groups: list[str],
    station: str,
    issued: datetime,
    valid_from: datetime,
    valid_to: datetime,
    field_name: str,
) -> TafPeriod:
    text = " ".join([head, *groups]) if head != "base" else " ".join(groups)
    probability = None
    try:
        fm = _FM_RE.match(head)
        if head == "base":
            kind, start, end = "base", valid_from, valid_to
        elif fm is not None:
            kind = "FM"
            day, hour, minute = (int(g) for g in fm.groups())
            start = resolve_day_time(day, hour, minute, issued)
            end = valid_to
        else:
            kind = head.split()[-1] if head.startswith("PROB") else head
            if head.startswith("PROB"):
                probability = int(head[4:6])
                kind = "PROB TEMPO" if head.endswith("TEMPO") else "PROB"
            if not groups:
                raise ValueError(f"'{head}' has no period DDHH/DDHH after it")
            start, end = _period_times(groups[0], issued)
            groups = groups[1:]
    except ValueError as exc:
        raise _error(field_name, f"could not read the group '{head}': {exc}") from exc
    stamp = f"{start:%d%H%M}Z"
    parsed = _parse_groups(station, stamp, groups, field_name, f"TAF {station} {text}")
    reading = _reading(
        parsed,
        groups,
        time=start,
        station=station,
        source=f"TAF {station} {issued:%d%H%MZ} {kind}",
        notes=[],
    )
    return TafPeriod(kind, start, end, tuple(groups), reading, probability, text)


def _worse(a: SkyReading, b: SkyReading) -> dict[str, float | None]:
    """Element by element, the worse of two readings (None where neither says)."""

    def pick(x: float | None, y: float | None, high_is_worse: bool) -> float | None:
        if x is None:
            return y
        if y is None:
            return x
        return max(x, y) if high_is_worse else min(x, y)

    return {
        "cloud_cover_tenths": pick(a.cloud_cover_tenths, b.cloud_cover_tenths, True),
        "cloud_base_m": pick(a.cloud_base_m, b.cloud_base_m, False),
        "clear_below_m": pick(a.clear_below_m, b.clear_below_m, False),
        "visibility_m": pick(a.visibility_m, b.visibility_m, False),
        "surface_wind_ms": pick(a.surface_wind_ms, b.surface_wind_ms, True),
        "gust_ms": pick(a.gust_ms, b.gust_ms, True),
    }


def _sky_given(reading: SkyReading) -> bool:
    return reading.cloud_cover_tenths is not None or reading.cloud_base_m is not None


def _replace_given(prevailing: SkyReading, change: SkyReading) -> SkyReading:
    """BECMG after its interval: the groups it gives replace the prevailing ones."""
    values: dict[str, object] = {}
    if change.surface_wind_ms is not None:
        values.update(
            surface_wind_ms=change.surface_wind_ms,
            gust_ms=change.gust_ms,
            wind_direction_deg=change.wind_direction_deg,
        )
    if change.visibility_m is not None:
        values["visibility_m"] = change.visibility_m
    if _sky_given(change):
        values.update(
            cloud_cover_tenths=change.cloud_cover_tenths,
            cloud_base_m=change.cloud_base_m,
            clear_below_m=change.clear_below_m,
        )
    return replace(prevailing, **values)  # type: ignore[arg-type]


def taf_at(taf: Taf, when: datetime, *, field_name: str = "flight.launch_time") -> SkyReading:
    """The TAF's conditions at ``when``: the prevailing FM (or base) period, BECMG changes
    done by then, and the worse of those and any BECMG, TEMPO or PROB group whose interval
    holds ``when``. The notes say which groups were used."""
    at = when.astimezone(UTC)
    if not taf.valid_from <= at < taf.valid_to:
        raise _error(
            field_name,
            f"{at:%Y-%m-%d %H:%MZ} is outside the TAF's validity "
            f"({taf.valid_from:%Y-%m-%d %H:%MZ} to {taf.valid_to:%Y-%m-%d %H:%MZ})",
        )
    main = [p for p in taf.periods if p.kind in ("base", "FM") and p.start <= at < p.end]
    prevailing = main[-1] if main else taf.periods[0]
    used = [prevailing.text or "base"]
    applied = [prevailing]
    reading = prevailing.reading
    for p in taf.periods:
        if p.kind == "BECMG" and prevailing.start <= p.start and p.end <= at:
            reading = _replace_given(reading, p.reading)
            used.append(f"{p.text} (done)")
            applied.append(p)
    for p in taf.periods:
        if p.kind in ("base", "FM") or not p.start <= at < p.end:
            continue
        if p.kind == "BECMG" and p.start < prevailing.start:
            continue
        reading = replace(reading, **_worse(reading, p.reading))  # type: ignore[arg-type]
        chance = f" ({p.probability} % chance)" if p.probability else ""
        used.append(f"{p.text}{chance} (worse of the two taken)")
        applied.append(p)
    notes = [f"TAF periods at {at:%d %H:%MZ}: " + "; ".join(used)]
    # Each group's own notes, said as that group's (a worse-of reading may not keep them).
    notes += [
        f"{p.text.split()[0] if p.kind != 'base' else 'base'}: {n}"
        for p in applied
        for n in p.reading.notes
    ]
    return replace(
        reading,
        time=at,
        source=f"TAF {taf.station} issued {taf.issued:%Y-%m-%d %H:%MZ}, for {at:%H:%MZ}",
        notes=tuple(dict.fromkeys(notes)),
    )
