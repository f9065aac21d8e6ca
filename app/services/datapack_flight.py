"""The data pack PDF's whole-flight page (issue 11 points 5 and 6, issue 15 point 4): the
flight to apogee, the recovery outcomes and the limits over every rail azimuth, from the
stored answer, in the unit system asked for (app/quantities.py), the same rows as the
results page and the HTML data pack show (templates/_flight.html).

The rows are plain lists of strings (:func:`flight_rows`, :func:`outcome_rows`,
:func:`azimuth_rows`) so a test reads them without a PDF; :func:`page_flight` draws them
with matplotlib's object API (no pyplot), as app/services/datapack_pdf.py draws the rest.
"""

from __future__ import annotations

import math
import textwrap
from typing import Any

from matplotlib.figure import Figure

from app.quantities import Units

A4_IN = (8.27, 11.69)
MODE_WORDS = {
    "nominal": "nominal",
    "main_fails": "main fails",
    "drogue_fails": "drogue fails",
    "no_recovery": "no recovery",
}


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _float(value: Any) -> float | None:
    return float(value) if _is_number(value) else None


def _num(value: Any, digits: int = 0) -> str:
    return f"{value:,.{digits}f}" if _is_number(value) else "–"


def _bearing(value: Any) -> str:
    return f"{value:03.0f}°" if _is_number(value) else "–"


def _get(block: Any, *keys: str) -> Any:
    for key in keys:
        block = block.get(key) if isinstance(block, dict) else None
    return block


def flight_rows(flight: dict[str, Any], samples: Any, u: Units) -> list[list[str]]:
    """The flight to apogee: [what, nominal flight, Monte Carlo] rows in ``u``."""
    point = flight.get("nominal_apogee_point") or {}
    mean_point = flight.get("apogee_point") or {}
    east, north = point.get("east_m"), point.get("north_m")
    e, n = _float(east), _float(north)
    offset = math.hypot(e, n) if e is not None and n is not None else None
    covariance = flight.get("apogee_covariance_m2") or [[None, None], [None, None]]
    sd_east = covariance[0][0] ** 0.5 if _is_number(covariance[0][0]) else None
    sd_north = covariance[1][1] ** 0.5 if _is_number(covariance[1][1]) else None
    velocity = flight.get("nominal_apogee_velocity_ms") or {}
    mean, sd = _get(flight, "apogee_m_agl", "mean"), _get(flight, "apogee_m_agl", "sd")
    model = str(flight.get("model") or "").replace("_", " ")
    return [
        ["Ascent model", model, f"{_num(samples)} whole flights"],
        [
            "Apogee (AGL)",
            u.height(flight.get("nominal_apogee_m_agl")),
            f"{u.height(mean)} ± {u.height(sd)} (1σ)",
        ],
        [
            "Apogee point east / north",
            f"{u.height(east)} / {u.height(north)}",
            f"{u.height(mean_point.get('east_m'))} / {u.height(mean_point.get('north_m'))}",
        ],
        [
            "Apogee offset from the site",
            u.height(offset),
            f"σ east {u.height(sd_east)}, σ north {u.height(sd_north)}",
        ],
        [
            "Velocity at apogee east / north",
            f"{u.speed(velocity.get('east_m'))} / {u.speed(velocity.get('north_m'))}",
            "–",
        ],
        ["Time to apogee", f"{_num(flight.get('time_to_apogee_s'), 1)} s", "–"],
        ["Rail exit speed", u.speed(flight.get("rail_exit_speed_ms")), "–"],
        ["Weathercock angle at rail exit", f"{_num(flight.get('weathercock_deg'), 1)}°", "–"],
        [
            "Burnout / max Mach",
            f"{_num(flight.get('burnout_time_s'), 2)} s / Mach {_num(flight.get('max_mach'), 2)}",
            "–",
        ],
        [
            "Static margin liftoff / burnout",
            f"{_num(flight.get('static_margin_liftoff_cal'), 2)} / "
            f"{_num(flight.get('static_margin_burnout_cal'), 2)} cal",
            "–",
        ],
    ]


def dispersion_words(dispersion: dict[str, Any], u: Units) -> str:
    """The 1σ dispersions flown, as the results page says them ("impulse 3 %, main deploy
    33 ft"): each plan key's unit suffix read, a length in ``u``."""
    parts = []
    for key, value in sorted(dispersion.items()):
        if not _is_number(value):
            continue
        if key.endswith("_percent"):
            parts.append(f"{key[:-8].replace('_', ' ')} {value:g} %")
        elif key.endswith("_deg"):
            parts.append(f"{key[:-4].replace('_', ' ')} {value:g}°")
        elif key.endswith("_s"):
            parts.append(f"{key[:-2].replace('_', ' ')} {value:g} s")
        elif key.endswith("_m"):
            parts.append(f"{key[:-2].replace('_', ' ')} {u.height(value)}")
        else:
            parts.append(f"{key.replace('_', ' ')} {value:g}")
    return ", ".join(parts)


def outcome_rows(modes: list[dict[str, Any]], u: Units) -> list[list[str]]:
    """Every sample under each recovery outcome: [outcome, probability, mean landing,
    farthest, impact speed (max), impact energy] in ``u`` (energy ft·lbf or J)."""
    rows = []
    for m in modes:
        if not isinstance(m, dict):
            continue
        landing = m.get("mean_landing") or {}
        probability = _float(m.get("probability"))
        rows.append(
            [
                MODE_WORDS.get(str(m.get("mode")), str(m.get("mode")).replace("_", " ")),
                f"{_num(100 * probability, 1)} %" if probability is not None else "–",
                f"{u.far(landing.get('range_m'))} at {_bearing(landing.get('bearing_deg'))}",
                u.far(m.get("max_distance_m")),
                f"{u.speed(m.get('impact_speed_ms'))} ({u.speed(m.get('impact_speed_max_ms'))})",
                u.energy(m.get("impact_energy_j")),
            ]
        )
    return rows


def azimuth_rows(limits: dict[str, Any], u: Units) -> list[list[str]]:
    """The limits over every rail azimuth: [leans toward, largest launch angle, largest
    surface wind (mph or m/s), rail exit speed, note] in ``u``."""
    worst = limits.get("worst_azimuth_deg")
    rows = []
    for a in limits.get("azimuths") or []:
        if not isinstance(a, dict):
            continue
        if not a.get("feasible", True):
            note = "a vertical launch lands beyond the dwelling"
        elif not a.get("bounded", True):
            note = "no angle reaches the dwelling"
        else:
            note = "worst" if a.get("azimuth_deg") == worst else ""
        rows.append(
            [
                _bearing(a.get("azimuth_deg")),
                f"{_num(a.get('max_launch_angle_deg'), 1)}°",
                u.surface_wind(a.get("max_surface_wind_ms")),
                u.speed(a.get("rail_exit_velocity_ms")),
                note,
            ]
        )
    return rows


def worst_azimuth_words(limits: dict[str, Any], dwelling_m: Any, u: Units) -> str:
    """The sentence above the azimuth table: the worst azimuth and its limits."""
    words = (
        f"Worst azimuth: leaning toward {_bearing(limits.get('worst_azimuth_deg'))} true, a "
        f"launch angle of at most {_num(limits.get('max_launch_angle_deg'), 1)}°"
    )
    if _is_number(limits.get("max_surface_wind_ms")):
        words += (
            f"; the surface wind at most {u.surface_wind(limits['max_surface_wind_ms'])}, "
            f"from {_bearing(limits.get('worst_wind_azimuth_deg'))}"
        )
    if _is_number(dwelling_m):
        words += f" (nearest dwelling at {u.far(dwelling_m)})"
    return words + "."


def _table(ax: Any, head: list[str], body: list[list[str]], title: str, size: float) -> None:
    ax.axis("off")
    ax.set_title(title, fontsize=8.5, loc="left")
    table = ax.table(cellText=body, colLabels=head, loc="upper left", cellLoc="left")
    table.auto_set_font_size(False)
    table.set_fontsize(size)
    table.scale(1, 1.05)


def page_flight(answer: dict[str, Any], u: Units, number: int) -> Figure | None:
    """The whole flight's page of the PDF in ``u`` (None when the answer flew no ascent
    and has no azimuth limits)."""
    drift = answer.get("drift") or {}
    flight = drift.get("flight")
    modes = drift.get("failure_modes") or []
    ballistic = answer.get("ballistic") or {}
    limits = ballistic.get("azimuth_limits")
    if not isinstance(flight, dict) and not isinstance(limits, dict):
        return None
    fig = Figure(figsize=A4_IN)
    fig.text(0.05, 0.975, "The whole flight", fontsize=12, fontweight="bold", va="top")
    top = 0.94
    if isinstance(flight, dict):
        ax = fig.add_axes((0.05, top - 0.2, 0.9, 0.2))
        head = ["", "nominal flight", "Monte Carlo"]
        _table(ax, head, flight_rows(flight, drift.get("samples"), u), "The flight to apogee", 6.5)
        spread = dispersion_words(flight.get("dispersion") or {}, u)
        if spread:
            words = textwrap.fill(f"Dispersions flown (1σ): {spread}.", 160)
            fig.text(0.05, top - 0.215, words, fontsize=6.5, va="top")
        top -= 0.26
    if isinstance(flight, dict) and modes:
        ax = fig.add_axes((0.05, top - 0.1, 0.9, 0.1))
        head = ["outcome", "probability", "mean landing", "farthest", "impact speed (max)"]
        head.append("impact energy")
        _table(ax, head, outcome_rows(modes, u), "Recovery outcomes (every sample)", 6.5)
        top -= 0.14
    if isinstance(limits, dict):
        rows = azimuth_rows(limits, u)
        fig.text(0.05, top, "Limits over every rail azimuth", fontsize=8.5, va="top")
        words = worst_azimuth_words(limits, ballistic.get("nearest_dwelling_m"), u)
        fig.text(0.05, top - 0.016, words, fontsize=6.5, va="top")
        height = min(top - 0.1, 0.012 * (len(rows) + 1))
        ax = fig.add_axes((0.05, top - 0.035 - height, 0.9, height))
        head = ["leans toward (true)", "launch angle", "surface wind", "rail exit", "note"]
        _table(ax, head, rows, "", 5.5)
    fig.text(0.05, 0.018, f"Page {number}", fontsize=5.5, color="#555555")
    return fig
