"""The waiver and the sky in the decision (issue 19): each rule a :class:`Finding` with its
numbers.

The waiver (FAA 14 CFR 101 waiver or CAA permission):

- the apogee's upper tail under the ceiling. The tail is the 99.7th percentile of the
  flight's apogee, ``mean + z sd`` with z = Phi^-1(0.997) = 2.7478 (normal apogee), when a
  flight model gives the apogee's spread; otherwise the plan's apogee plus
  ``APOGEE_MARGIN_FRACTION`` (20 %, the gap between a simulated and a flown apogee that the
  ballistic service already warns about);
- every zone inside the waiver circle; otherwise the share of the zone's area outside (and,
  for green, the share of the simulated landings outside);
- the launch time inside the waiver's window.

The sky (14 CFR 101.25, Class 2 high-power rockets):

- (a) no launch with more than five-tenths cloud cover;
- (b) no launch with a horizontal visibility under five statute miles (8,046.72 m);
- (c) no launch into any cloud: a cloud base below the apogee's upper tail is no go;
- the 20 mph surface-wind rule (NAR, Tripoli, UKRA), on the gust when there is one.

And the safety-code checks of app.physics.ballistic (NAR site size, FAA 101.25(g), the
launcher angle) as findings: ``no_go`` when not met, ``warning`` when not checked (a figure
missing), ``info`` with the numbers when met.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from app.physics.ballistic import MAX_SURFACE_WIND_MS, MPH, SafetyCheck
from app.physics.decision import Finding, Severity
from app.physics.errors import ModelInputError
from app.physics.zones import ZONE_NAMES
from app.units import FT, STATUTE_MILE

Z_997 = 2.7477813854449926  # Phi^-1(0.997), the one-sided 99.7th percentile of a normal
APOGEE_MARGIN_FRACTION = 0.20
STATUTE_MILE_M = STATUTE_MILE
MIN_VISIBILITY_M = 5 * STATUTE_MILE_M
MAX_CLOUD_COVER_TENTHS = 5.0
WAIVER_VERTICES = 720
# A sliver below this share of a zone's area is a drawing error of the polygons, not land.
OUTSIDE_SHARE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class ApogeeTail:
    """The apogee the ceiling and the cloud base are compared with (m above the site)."""

    mean_m_agl: float
    upper_m_agl: float
    method: str


def apogee_tail(
    mean_m_agl: float,
    sd_m: float | None = None,
    *,
    margin_fraction: float = APOGEE_MARGIN_FRACTION,
) -> ApogeeTail:
    """The 99.7th percentile ``mean + 2.7478 sd`` when ``sd_m`` is given (a flight model's
    apogee distribution, taken as normal), else ``mean (1 + margin_fraction)``."""
    if not math.isfinite(mean_m_agl) or mean_m_agl <= 0:
        raise ModelInputError("apogee_m_agl", "must be a finite height > 0")
    if sd_m is not None:
        if not math.isfinite(sd_m) or sd_m < 0:
            raise ModelInputError("apogee_sd_m", "must be a finite spread >= 0")
        return ApogeeTail(
            mean_m_agl,
            mean_m_agl + Z_997 * sd_m,
            f"99.7th percentile of the flight's apogee: mean {mean_m_agl:,.0f} m + "
            f"{Z_997:.3f} x sd {sd_m:,.0f} m",
        )
    if not math.isfinite(margin_fraction) or margin_fraction < 0:
        raise ModelInputError("margin_fraction", "must be a finite fraction >= 0")
    return ApogeeTail(
        mean_m_agl,
        mean_m_agl * (1.0 + margin_fraction),
        f"no flight model: the plan's apogee {mean_m_agl:,.0f} m + {margin_fraction:.0%} margin",
    )


def _finding(rule: str, severity: Severity, text: str, **kw: object) -> Finding:
    zone = kw.get("zone")
    probability = kw.get("probability")
    return Finding(
        rule,
        zone if isinstance(zone, str) else None,  # type: ignore[arg-type]
        None,
        severity,
        float(probability) if isinstance(probability, float | int) else None,
        text,
    )


def _m(value: float) -> str:
    return f"{value:,.0f} m"


def _ft(value_m: float) -> str:
    return f"{value_m / FT:,.0f} ft"


def _ref(reference: str | None) -> str:
    return f"waiver {reference}" if reference else "the waiver"


# -- the waiver -----------------------------------------------------------------------------


def ceiling_findings(
    apogee: ApogeeTail, ceiling_m_agl: float, reference: str | None = None
) -> list[Finding]:
    """No go when the apogee's upper tail (or its mean) is above the waiver's ceiling."""
    if not math.isfinite(ceiling_m_agl):
        raise ModelInputError("waiver.ceiling_m", "must be a finite height")
    where = (
        f"the apogee's upper tail {_m(apogee.upper_m_agl)} AGL ({apogee.method}) against "
        f"{_ref(reference)}'s ceiling {_m(ceiling_m_agl)} ({_ft(ceiling_m_agl)}) AGL"
    )
    if apogee.mean_m_agl > ceiling_m_agl:
        return [
            _finding(
                "waiver_ceiling",
                "no_go",
                f"The expected apogee {_m(apogee.mean_m_agl)} AGL is above {_ref(reference)}'s "
                f"ceiling {_m(ceiling_m_agl)} ({_ft(ceiling_m_agl)}) AGL. No launch.",
            )
        ]
    if apogee.upper_m_agl > ceiling_m_agl:
        return [
            _finding(
                "waiver_ceiling",
                "no_go",
                f"The expected apogee {_m(apogee.mean_m_agl)} is under the ceiling, but "
                f"{where} is {_m(apogee.upper_m_agl - ceiling_m_agl)} over it: the flight "
                "may break the waiver's altitude. No launch.",
            )
        ]
    return [
        _finding(
            "waiver_ceiling",
            "info",
            f"Under the ceiling: {where}, {_m(ceiling_m_agl - apogee.upper_m_agl)} to spare.",
        )
    ]


def waiver_circle(center_east_m: float, center_north_m: float, radius_m: float) -> Polygon:
    """The waiver circle in local metres, its vertices ON the circle (an inscribed polygon:
    a zone inside it is inside the true circle, never the other way round)."""
    if not (math.isfinite(radius_m) and radius_m > 0):
        raise ModelInputError("waiver.radius_m", "must be a finite distance > 0")
    angle = np.linspace(0.0, 2.0 * math.pi, WAIVER_VERTICES, endpoint=False)
    ring = np.column_stack(
        [center_east_m + radius_m * np.cos(angle), center_north_m + radius_m * np.sin(angle)]
    )
    return Polygon(ring)


def circle_findings(
    zones: Sequence[tuple[str, BaseGeometry, float | None]],
    center_east_m: float,
    center_north_m: float,
    waiver_radius_m: float,
    *,
    landing_east_m: NDArray[np.float64] | None = None,
    landing_north_m: NDArray[np.float64] | None = None,
    reference: str | None = None,
) -> list[Finding]:
    """Every zone inside the waiver circle; else its share outside.

    ``zones`` holds (name, polygon in local metres, radius for a circle around the site or
    None); a name that is not a zone's (a failure footprint such as ``main_fails``) is the
    finding's ``feature``. A circle zone around the site is inside the waiver circle
    exactly when the centre's distance plus its radius is at most the waiver's radius;
    other shapes are tested against the inscribed polygon. Green and blue (the expected
    landing and a failed deployment) outside the circle are no go; amber, red (misfires)
    and failure footprints are the RSO's judgement, as the paper leaves the rare cases.
    """
    out: list[Finding] = []
    circle = waiver_circle(center_east_m, center_north_m, waiver_radius_m)
    shapely.prepare(circle)
    waiver_radius = waiver_radius_m
    inside_names: list[str] = []
    for name, polygon, radius in zones:
        if polygon.is_empty:
            if circle.covers(Point(0.0, 0.0)):
                inside_names.append(name)
                continue
            area_share = 1.0
        elif radius is not None:
            reach = math.hypot(center_east_m, center_north_m) + radius
            if reach <= waiver_radius:
                inside_names.append(name)
                continue
            area_share = float(polygon.difference(circle).area / polygon.area)
        else:
            area_share = float(polygon.difference(circle).area / polygon.area)
            if area_share <= OUTSIDE_SHARE_TOLERANCE:
                inside_names.append(name)
                continue
        share: float | None = None
        landings = ""
        if name == "green" and landing_east_m is not None and landing_north_m is not None:
            if len(landing_east_m):
                hits = shapely.intersects_xy(circle, landing_east_m, landing_north_m)
                share = float(1.0 - np.mean(hits))
                landings = f" {share:.1%} of the simulated landings come down outside it."
        severity: Severity = "no_go" if name in ("green", "blue") else "judgement"
        verdict = "No launch." if severity == "no_go" else "RSO judgement."
        is_zone = name in ZONE_NAMES
        what = f"the {name} zone" if is_zone else f"the {name.replace('_', ' ')} footprint"
        found = _finding(
            "waiver_circle",
            severity,
            f"{area_share:.1%} of {what} lies outside {_ref(reference)}'s "
            f"circle ({_m(waiver_radius)} radius).{landings} {verdict}",
            zone=name if is_zone else None,
            probability=share,
        )
        out.append(found if is_zone else replace(found, feature=name))
    if inside_names:
        out.append(
            _finding(
                "waiver_circle",
                "info",
                f"Inside {_ref(reference)}'s circle ({_m(waiver_radius)} radius): "
                + ", ".join(
                    f"the {n} zone" if n in ZONE_NAMES else f"the {n.replace('_', ' ')} footprint"
                    for n in inside_names
                )
                + ".",
            )
        )
    return out


def window_findings(
    launch_time_s: float | None,
    valid_from_s: float | None,
    valid_to_s: float | None,
    reference: str | None = None,
    *,
    launch_text: str = "",
    window_text: str = "",
) -> list[Finding]:
    """The launch time inside the waiver's window (POSIX seconds, UTC)."""
    if valid_from_s is None and valid_to_s is None:
        return []
    if launch_time_s is None:
        return [
            _finding(
                "waiver_window",
                "judgement",
                f"No launch time was given, so {_ref(reference)}'s window {window_text} could "
                "not be checked (RSO judgement).",
            )
        ]
    early = valid_from_s is not None and launch_time_s < valid_from_s
    late = valid_to_s is not None and launch_time_s > valid_to_s
    if early or late:
        return [
            _finding(
                "waiver_window",
                "no_go",
                f"The launch time {launch_text} is {'before' if early else 'after'} "
                f"{_ref(reference)}'s window {window_text}. No launch.",
            )
        ]
    return [
        _finding(
            "waiver_window",
            "info",
            f"The launch time {launch_text} is inside {_ref(reference)}'s window {window_text}.",
        )
    ]


# -- the sky --------------------------------------------------------------------------------


@dataclass(frozen=True)
class SkyState:
    """What the sky rules read, SI, heights above the ground (None: not reported): the
    cover, the cloud base, the height known clear, the visibility, the surface wind and its
    gusts. :class:`Sky` adds where it came from; app.formats.metar's SkyReading is one too."""

    cloud_cover_tenths: float | None
    cloud_base_m: float | None
    clear_below_m: float | None
    visibility_m: float | None
    surface_wind_ms: float | None
    gust_ms: float | None


@dataclass(frozen=True)
class Sky(SkyState):
    """The sky at the launch, SI, heights above the site; ``origin`` says source and time."""

    origin: str


def sky_findings(sky: Sky, apogee: ApogeeTail) -> list[Finding]:
    """14 CFR 101.25 (a), (b), (c) on ``sky``: cover, visibility and cloud base."""
    out: list[Finding] = []
    told = f" ({sky.origin})"
    tail = f"the apogee's upper tail {_m(apogee.upper_m_agl)} AGL"
    # (c) into any cloud
    if sky.cloud_base_m is not None:
        if sky.cloud_base_m < apogee.upper_m_agl:
            out.append(
                _finding(
                    "cloud",
                    "no_go",
                    f"Cloud base {_m(sky.cloud_base_m)} ({_ft(sky.cloud_base_m)}) AGL is below "
                    f"{tail}: no launch into cloud (14 CFR 101.25(c)). No launch.{told}",
                )
            )
        else:
            out.append(
                _finding(
                    "cloud",
                    "info",
                    f"Cloud base {_m(sky.cloud_base_m)} AGL is above {tail}.{told}",
                )
            )
    elif sky.clear_below_m is not None and sky.clear_below_m < apogee.upper_m_agl:
        out.append(
            _finding(
                "cloud",
                "judgement",
                f"The report says the sky is clear only up to {_m(sky.clear_below_m)} "
                f"({_ft(sky.clear_below_m)}) AGL, below {tail}: look for cloud above that "
                f"before launch (RSO judgement).{told}",
            )
        )
    elif sky.cloud_cover_tenths == 0.0:
        out.append(_finding("cloud", "info", f"No cloud reported up to {tail}.{told}"))
    elif sky.cloud_cover_tenths is not None:
        out.append(
            _finding(
                "cloud",
                "judgement",
                f"Cloud cover {sky.cloud_cover_tenths:g}/10 is given without its base: whether "
                f"the flight would enter cloud below {tail} is not known (RSO judgement).{told}",
            )
        )
    else:
        out.append(
            _finding(
                "cloud",
                "warning",
                "Cloud base and cover not given: check the sky by hand (14 CFR 101.25(a) "
                f"and (c)).{told}",
            )
        )
    # (a) more than five-tenths cover
    if sky.cloud_cover_tenths is not None:
        if sky.cloud_cover_tenths > MAX_CLOUD_COVER_TENTHS:
            out.append(
                _finding(
                    "cloud_cover",
                    "no_go",
                    f"Cloud cover {sky.cloud_cover_tenths:g}/10 is more than five-tenths "
                    f"(14 CFR 101.25(a)). No launch.{told}",
                )
            )
        else:
            out.append(
                _finding(
                    "cloud_cover",
                    "info",
                    f"Cloud cover {sky.cloud_cover_tenths:g}/10, at most five-tenths.{told}",
                )
            )
    # (b) visibility under five statute miles
    if sky.visibility_m is None:
        out.append(
            _finding(
                "visibility",
                "warning",
                f"Visibility not given: check it is at least 5 statute miles by hand.{told}",
            )
        )
    elif sky.visibility_m < MIN_VISIBILITY_M:
        out.append(
            _finding(
                "visibility",
                "no_go",
                f"Visibility {_m(sky.visibility_m)} ({sky.visibility_m / STATUTE_MILE_M:.2f} "
                "statute miles) is under 5 statute miles (8,047 m; 14 CFR 101.25(b)). "
                f"No launch.{told}",
            )
        )
    else:
        out.append(
            _finding(
                "visibility",
                "info",
                f"Visibility {_m(sky.visibility_m)} "
                f"({sky.visibility_m / STATUTE_MILE_M:.1f} statute miles), at least 5.{told}",
            )
        )
    return out


def surface_wind_findings(
    surface_wind_ms: float | None, gust_ms: float | None, origin: str
) -> list[Finding]:
    """The 20 mph rule (NAR, Tripoli, UKRA) on the gust when there is one, else the wind."""
    told = f" ({origin})" if origin else ""
    if gust_ms is None and surface_wind_ms is None:
        return [
            _finding(
                "surface_wind",
                "warning",
                "Surface wind not given (flight.surface_wind_ms or the weather block): check "
                "it against the 20 mph limit by hand.",
            )
        ]
    value = gust_ms if gust_ms is not None else surface_wind_ms
    assert value is not None
    what = "gust" if gust_ms is not None else "surface wind"
    steady = (
        f" (steady {surface_wind_ms:.1f} m/s)"
        if gust_ms is not None and surface_wind_ms is not None
        else ""
    )
    figures = f"{what} {value:.1f} m/s ({value / MPH:.1f} mph){steady}"
    if value > MAX_SURFACE_WIND_MS:
        return [
            _finding(
                "surface_wind",
                "no_go",
                f"The {figures} is above the 20 mph ({MAX_SURFACE_WIND_MS:.2f} m/s) limit of "
                f"the safety codes. No launch.{told}",
            )
        ]
    return [
        _finding(
            "surface_wind",
            "info",
            f"The {figures} is within the 20 mph ({MAX_SURFACE_WIND_MS:.2f} m/s) limit.{told}",
        )
    ]


def safety_code_findings(checks: Sequence[SafetyCheck]) -> list[Finding]:
    """The safety-code checks as findings: NOT met ``no_go``, not checked ``warning``, met
    ``info``; the message keeps the check's numbers."""
    out: list[Finding] = []
    for check in checks:
        if check.met is False:
            severity: Severity = "no_go"
            tail = " No launch."
        elif check.met is None:
            severity, tail = "warning", ""
        else:
            severity, tail = "info", ""
        out.append(
            _finding(
                "safety_code",
                severity,
                f"{check.code} ({check.rule}): {check.message}.{tail}",
            )
        )
    return out
