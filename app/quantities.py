"""Numbers with their units in the chosen system (US or metric): what pages and the data pack
write. The API always answers in SI; only what a person reads is converted.

US: ft for heights and short distances, mi for long ones, ft/s for vertical and flight
speeds, kt for winds aloft, mph for the surface wind (the safety codes' unit), lb, in, ft·lbf
for an impact's energy. Metric: m, km, m/s, kg, cm, J.

:class:`Units` formats one SI number; :meth:`Units.text` rewrites a service's sentence (its
warnings and findings are SI text such as "the blue zone (expected ballistic range 1,234 m)
is larger ...") so every "number unit" in it is in the chosen system. Why a page-side
rewriter of "number unit" and not a structured warning per message: the services build
about forty such sentences and the API's contract is their text; the rewriter depends only
on the one convention they all follow (a number, a space, an SI or US unit word), so a new
warning is converted the day it is written, with no second template to keep in step. A
sentence giving both ("5.0 m/s (11.2 mph)") keeps only the chosen system's half.

The safety codes' rule ids (``NAR_HPR_SITE``) at the start of a finding become the rule's
words (:func:`split_rule_id`): a page keeps the id in a title attribute.

Foundation layer (numbers and words only): the pages (app/web/unitsys.py) and the data pack
PDF (app/services) both use it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any, Literal

from app.units import FT, INCH, KMH, KT, LB, MPH, NMI, STATUTE_MILE

System = Literal["us", "metric"]
SYSTEMS: dict[str, str] = {"us": "US (ft, mi, mph, kt, lb)", "metric": "metric (m, km, m/s, kg)"}
MILE = STATUTE_MILE  # m in one statute mile
# The pound-force is the weight of a pound under standard gravity (9.80665 m/s², exact by
# the 1901 CGPM's definition), so a foot-pound-force is exactly FT * LB * 9.80665 J.
STANDARD_GRAVITY = 9.80665  # m/s²
FT_LBF = FT * LB * STANDARD_GRAVITY  # J in one foot-pound-force (1.3558179483314004)


def _n(value: float, digits: int) -> str:
    return f"{value:,.{digits}f}"


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and value == value


@dataclass(frozen=True)
class Units:
    """Formatters from SI to the chosen system; each returns the number and its unit."""

    system: System

    @property
    def us(self) -> bool:
        return self.system == "us"

    @property
    def other(self) -> System:
        return "metric" if self.us else "us"

    @property
    def name(self) -> str:
        return SYSTEMS[self.system]

    # unit words, for table headers
    @property
    def height_unit(self) -> str:
        return "ft" if self.us else "m"

    @property
    def far_unit(self) -> str:
        return "mi" if self.us else "km"

    @property
    def speed_unit(self) -> str:
        return "ft/s" if self.us else "m/s"

    @property
    def wind_unit(self) -> str:
        return "kt" if self.us else "m/s"

    @property
    def surface_wind_unit(self) -> str:
        return "mph" if self.us else "m/s"

    @property
    def mass_unit(self) -> str:
        return "lb" if self.us else "kg"

    @property
    def energy_unit(self) -> str:
        return "ft·lbf" if self.us else "J"

    def height(self, m: Any, digits: int = 0) -> str:
        """A height or short distance: ft or m."""
        if not _is_number(m):
            return "–"
        return f"{_n(m / FT if self.us else m, digits)} {self.height_unit}"

    def height_number(self, m: Any, digits: int = 0) -> str:
        if not _is_number(m):
            return "–"
        return _n(m / FT if self.us else m, digits)

    def far(self, m: Any, digits: int = 2) -> str:
        """A long distance: mi or km."""
        if not _is_number(m):
            return "–"
        return f"{_n(m / MILE if self.us else m / 1000, digits)} {self.far_unit}"

    def distance(self, m: Any) -> str:
        """A distance of any size: ft or m under a kilometre, mi or km beyond."""
        if not _is_number(m):
            return "–"
        return self.height(m) if abs(m) < 1000 else self.far(m)

    def speed(self, ms: Any, digits: int = 1) -> str:
        """A vertical or flight speed: ft/s or m/s."""
        if not _is_number(ms):
            return "–"
        return f"{_n(ms / FT if self.us else ms, digits)} {self.speed_unit}"

    def speed_number(self, ms: Any, digits: int = 1) -> str:
        if not _is_number(ms):
            return "–"
        return _n(ms / FT if self.us else ms, digits)

    def wind(self, ms: Any, digits: int = 1) -> str:
        """A wind speed aloft: kt or m/s."""
        if not _is_number(ms):
            return "–"
        return f"{_n(ms / KT if self.us else ms, digits)} {self.wind_unit}"

    def wind_number(self, ms: Any, digits: int | None = None) -> str:
        """A wind table's number: whole knots, or m/s to a tenth (unless ``digits``)."""
        if not _is_number(ms):
            return "–"
        places = digits if digits is not None else (0 if self.us else 1)
        return _n(ms / KT if self.us else ms, places)

    def surface_wind(self, ms: Any, digits: int = 1) -> str:
        """The wind at the pad and its gusts: mph (the safety codes' unit) or m/s."""
        if not _is_number(ms):
            return "–"
        return f"{_n(ms / MPH if self.us else ms, digits)} {self.surface_wind_unit}"

    def road_speed(self, ms: Any, digits: int = 0) -> str:
        if not _is_number(ms):
            return "–"
        return f"{_n(ms / MPH, digits)} mph" if self.us else f"{_n(ms * 3.6, digits)} km/h"

    def mass(self, kg: Any, digits: int = 2) -> str:
        if not _is_number(kg):
            return "–"
        return f"{_n(kg / LB, digits)} lb" if self.us else f"{_n(kg, digits)} kg"

    def energy(self, j: Any, digits: int = 0) -> str:
        """An impact's kinetic energy: ft·lbf (foot-pound-force) or J."""
        if not _is_number(j):
            return "–"
        return f"{_n(j / FT_LBF if self.us else j, digits)} {self.energy_unit}"

    def small(self, m: Any, digits: int = 1) -> str:
        if not _is_number(m):
            return "–"
        return f"{_n(m / INCH, digits)} in" if self.us else f"{_n(m * 100, digits)} cm"

    def zone_size(self, zone: Any) -> str:
        """A zone's real size: a circle's radius, the ellipse's full length x width (twice
        the semi-axes) and the true bearing of its long axis."""
        if not isinstance(zone, dict):
            return "–"
        if _is_number(zone.get("radius_m")):
            return f"radius {self.far(float(zone['radius_m']))}"
        ellipse = zone.get("ellipse")
        if not isinstance(ellipse, dict):
            ellipse = zone if "semi_major_m" in zone else None
        if isinstance(ellipse, dict) and _is_number(ellipse.get("semi_major_m")):
            length = self.far(2 * float(ellipse["semi_major_m"]))
            width = self.far(2 * float(ellipse["semi_minor_m"]))
            axis = ellipse.get("major_axis_bearing_deg")
            along = f", long axis {axis:03.0f}° true" if _is_number(axis) else ""
            return f"{length} long × {width} wide{along}"
        return "–"

    def text(self, message: str) -> str:
        """A service's sentence with each "number unit" in this system (see the module)."""
        return _QUANTITY_PAIR.sub(lambda m: self._pair(m, message), message)

    # -- the rewriter --------------------------------------------------------------------

    def _pair(self, match: re.Match[str], message: str) -> str:
        first = _Quantity.of(match, "a")
        if match.group("b_num") is not None:
            second = _Quantity.of(match, "b")
            mine = [q for q in (first, second) if q.system in (self.system, None)]
            if mine and first.system != second.system:
                return mine[0].grouped
        context = message[max(0, match.start() - 60) : match.start()].lower()
        out = self._convert(first, context)
        if match.group("b_num") is not None:
            return f"{out} ({self._convert(_Quantity.of(match, 'b'), context)})"
        return out

    def _convert(self, q: _Quantity, context: str) -> str:
        if q.system in (self.system, None):
            return q.grouped
        si = q.value * _TO_SI[q.unit]
        digits = q.digits
        kind = _KIND[q.unit]
        if kind == "height" and _VISIBILITY.search(context):
            # A visibility is a long distance: statute miles in US, as a METAR says it.
            kind = "far"
        if kind == "speed" and q.unit == "m/s":
            # A speed in m/s is a wind at the pad, a wind aloft or a vertical speed: the
            # sentence says which.
            if re.search(r"gust|surface wind|wind at the pad|wind \d", context):
                kind = "surface"
            elif "wind" in context:
                kind = "wind"
        if kind == "far":
            digits = max(digits, 1)
        # The source was rounded: say the roundest number of the target unit inside its
        # rounding interval ("457 m" is 1,500 ft, not 1,499 ft).
        factor = _TARGET[kind][0 if self.us else 1]
        half = 0.5 * 10.0**-q.digits * _TO_SI[q.unit] / factor
        target, digits = _roundest(si / factor, half, digits)
        si = target * factor
        sign = "-" if q.negative else ""
        formats = {
            "height": self.height,
            "far": self.far,
            "speed": self.speed,
            "wind": self.wind,
            "surface": self.surface_wind,
            "mass": self.mass,
            "road": self.road_speed,
            "energy": self.energy,
        }
        return sign + formats[kind](si, digits)


_NUM = r"(?P<{p}_sign>[-−])?(?P<{p}_num>\d{{1,3}}(?:,\d{{3}})+|\d+)(?P<{p}_dec>\.\d+)?"
_UNIT = (
    r"(?P<{p}_unit>statute miles|ft·lbf|ft/s|m/s|km/h|mph|km|kg|ft|mi|kt|lb|NM|SM|m|J)"
    r"(?![\w/²³^])"
)
_VISIBILITY = re.compile(r"visibility\b[^.;:()]{0,24}$")
_ONE = r"(?<![\w.,/])" + _NUM + r"[ \u00a0]" + _UNIT
_QUANTITY_PAIR = re.compile(
    _ONE.format(p="a") + r"(?: \((?:about )?" + _ONE.format(p="b") + r"\))?"
)
_TO_SI: dict[str, float] = {
    "m": 1.0,
    "km": 1000.0,
    "m/s": 1.0,
    "km/h": KMH,
    "kg": 1.0,
    "ft": FT,
    "mi": MILE,
    "statute miles": MILE,
    "SM": MILE,
    "NM": NMI,
    "ft/s": FT,
    "mph": MPH,
    "kt": KT,
    "lb": LB,
    "J": 1.0,
    "ft·lbf": FT_LBF,
}
_KIND: dict[str, str] = {
    "m": "height",
    "ft": "height",
    "km": "far",
    "mi": "far",
    "statute miles": "far",
    "SM": "far",
    "NM": "far",
    "m/s": "speed",
    "ft/s": "speed",
    "kt": "wind",
    "mph": "surface",
    "km/h": "road",
    "kg": "mass",
    "lb": "mass",
    "J": "energy",
    "ft·lbf": "energy",
}
# The system each unit belongs to; nautical miles are both (the aviation unit of a waiver).
_SYSTEM: dict[str, System | None] = {
    **dict.fromkeys(("m", "km", "m/s", "km/h", "kg", "J"), "metric"),
    **dict.fromkeys(("ft", "mi", "statute miles", "SM", "ft/s", "mph", "kt", "lb", "ft·lbf"), "us"),
    "NM": None,
}


# The unit each kind is written in: (US, metric), in SI units.
_TARGET: dict[str, tuple[float, float]] = {
    "height": (FT, 1.0),
    "far": (MILE, 1000.0),
    "speed": (FT, 1.0),
    "wind": (KT, 1.0),
    "surface": (MPH, 1.0),
    "mass": (LB, 1.0),
    "road": (MPH, KMH),
    "energy": (FT_LBF, 1.0),
}


def _roundest(value: float, half: float, digits: int) -> tuple[float, int]:
    """The number with the fewest significant digits within ``half`` of ``value`` (never
    finer than ``digits`` decimals), and the decimals it needs."""
    if half <= 0 or value == 0:
        return value, digits
    power = 10 ** int(math.floor(math.log10(abs(value)))) if value else 1
    step = float(power)
    while step >= 10.0**-digits:
        candidate = round(value / step) * step
        if abs(candidate - value) <= half:
            needed = max(0, -int(math.floor(math.log10(step) + 1e-9)))
            return candidate, needed
        step /= 10.0
    return value, digits


@dataclass(frozen=True)
class _Quantity:
    raw: str
    value: float
    digits: int
    unit: str
    negative: bool

    @property
    def system(self) -> System | None:
        return _SYSTEM[self.unit]

    @property
    def grouped(self) -> str:
        """The quantity as written, its number grouped by thousands as every number of the
        pages is ("3658 m" is "3,658 m", as "12,000 ft" is), its decimals kept."""
        places = len(self.raw.split(" ")[0].partition(".")[2])
        sign = self.raw[0] if self.negative else ""
        return f"{sign}{_n(self.value, places)} {self.unit}"

    @classmethod
    def of(cls, match: re.Match[str], p: str) -> _Quantity:
        whole = match.group(f"{p}_num").replace(",", "")
        dec = match.group(f"{p}_dec") or ""
        unit = match.group(f"{p}_unit")
        sign = match.group(f"{p}_sign")
        raw = f"{sign or ''}{match.group(f'{p}_num')}{dec} {unit}"
        return cls(raw, float(whole + dec), max(0, len(dec) - 1), unit, sign is not None)


# -- times -------------------------------------------------------------------------------


def utc_moment(value: Any) -> datetime | None:
    """A stored or typed time (a datetime or ISO 8601 text, ``Z`` allowed) in UTC; None for
    a text that is not a time. A naive time is taken as UTC."""
    if isinstance(value, datetime):
        moment = value
    else:
        try:
            moment = datetime.fromisoformat(str(value).strip().replace("Z", "+00:00"))
        except ValueError:
            return None
    return moment.astimezone(UTC) if moment.tzinfo is not None else moment


def utc_minutes(value: Any, missing: str = "") -> str:
    """A stored time as the pages and the data pack write it: ``2026-12-16 02:58 UTC``
    (to the minute, in UTC); ``missing`` for none, a text that is not a time as it is."""
    if value is None or value == "":
        return missing
    moment = utc_moment(value)
    return str(value) if moment is None else f"{moment:%Y-%m-%d %H:%M} UTC"


# -- rule ids in words -------------------------------------------------------------------

_RULE_ID = re.compile(r"^(?P<id>[A-Z][A-Z0-9]*(?:_[A-Z0-9]+)+) \((?P<rule>.+?)\): (?P<rest>.*)$")


def split_rule_id(message: str) -> tuple[str | None, str]:
    """A finding that starts with a safety code's id and rule ("NAR_HPR_SITE (smallest
    site dimension >= ...): met: ...") as (the id, the words without it: "Smallest site
    dimension >= ...: met: ..."); (None, the message) for any other message."""
    match = _RULE_ID.match(message)
    if match is None:
        return None, message
    rule = match.group("rule")
    return match.group("id"), f"{rule[:1].upper()}{rule[1:]}: {match.group('rest')}"


# An answer's or a plan's key in a sentence ("max_surface_wind_ms", "rocket.cg_from_nose_m"):
# lowercase words joined by "_" (at least one), maybe after dotted parts; not part of a path
# or a file name.
_KEY = re.compile(
    r"(?<![\w/.-])(?:[a-z][a-z0-9]*\.)*[a-z][a-z0-9]*(?:_[a-z0-9]+)+(?![\w/-])(?!\.\w)"
)
_UNIT_SUFFIXES = (
    "_m_agl",
    "_m_amsl",
    "_ms2",
    "_m2",
    "_ms",
    "_m",
    "_deg",
    "_kg",
    "_s",
    "_j",
    "_k",
    "_kgm3",
)


def key_words(message: str) -> str:
    """A sentence with each internal key in words ("max_surface_wind_ms" -> "max surface
    wind"): what is left after the form's labels have replaced the plan paths they know."""

    def words(match: re.Match[str]) -> str:
        key = match.group(0)
        for suffix in _UNIT_SUFFIXES:
            if key.endswith(suffix) and len(key) > len(suffix):
                key = key[: -len(suffix)]
                break
        return key.replace(".", " ").replace("_", " ")

    return _KEY.sub(words, message)


def plain_words(message: str, units: Units, labels: Callable[[str], str] | None = None) -> str:
    """A message for paper (the PDF): plan paths by ``labels`` (the form's, given by the
    web), other keys in words, the rule id left out, numbers in ``units``."""
    text = labels(message) if labels is not None else message
    return units.text(key_words(split_rule_id(text)[1]))
