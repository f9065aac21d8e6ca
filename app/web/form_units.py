"""The plan form's unit system (docs/launch-day.md, "The form's units"): the form's numbers
are typed in one system, US or metric, named by its hidden ``form_units`` field.

- :func:`switched`: the typed form in the other system (the form's "Show in metric" button
  and the footer's switch on the form page): every number converted, to the roundest number
  within the precision it was typed with (3,000 ft is 914.4 m and back 3,000 ft), the unit
  choices beside the numbers (mass, shape lengths, wind table) moved to the system's own.
  A text that is not a number is left as typed, to be marked on Assess.
- :func:`wind_in_system`: a plan's wind block with its levels in the system's units when
  they are in the other system's (a metric form shows a F214's ft and kt as m and m/s).
- :func:`normalised`: a form posted with the old unit-suffixed names (``site_elevation_ft``,
  kept by a browser tab before the rename) read under the new names, in US units.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from app.units import ALTITUDE_TO_M, FT, SPEED_TO_MS
from app.web.form_fields import (
    CHUTE_FIELDS,
    CHUTES,
    FIELDS,
    MASS_UNITS,
    SHAPE_KEYS,
    SHAPE_LENGTHS,
    SHAPE_UNIT_NAME,
    SHAPE_UNITS,
    SYSTEM_CHOICES,
    SYSTEM_FIELD,
    WIND_NAME,
    System,
    chute_unit,
    system_of,
)
from app.web.form_spec import DECIMALS, base_unit
from app.web.form_values import fmt_number, parse_number

# The form's names before they lost their units (round 2): a form kept by a browser tab
# (static/form_memory.js) or posted by an older page still reads. Each old name's unit is
# the US unit of the new name, except the few in metres (their numbers are converted).
LEGACY_NAMES: dict[str, str] = {
    **{
        f"{old}": new
        for old, new in (
            ("site_elevation_ft", "site_elevation"),
            ("rocket_body_diameter_in", "rocket_body_diameter"),
            ("rocket_body_length_in", "rocket_body_length"),
            ("rocket_fin_area_sqin", "rocket_fin_area"),
            ("flight_apogee_ft", "flight_apogee"),
            ("flight_main_deploy_ft", "flight_main_deploy"),
            ("flight_burnout_velocity_fps", "flight_burnout_velocity"),
            ("flight_rail_length_ft", "flight_rail_length"),
            ("flight_rail_exit_velocity_fps", "flight_rail_exit_velocity"),
            ("flight_surface_wind_kt", "flight_surface_wind"),
            ("atm_tropopause_ft", "atm_tropopause"),
            ("sim_layer_ft", "sim_layer"),
            ("waiver_ceiling_ft", "waiver_ceiling"),
            ("waiver_radius_nm", "waiver_radius"),
            ("weather_cloud_base_ft", "weather_cloud_base"),
            ("weather_visibility_sm", "weather_visibility"),
            ("weather_surface_wind_kt", "weather_surface_wind"),
            ("weather_gust_kt", "weather_gust"),
            ("rocket_cg_from_nose_in", "rocket_cg_from_nose"),
            ("motor_position_in", "motor_position"),
            ("disp_main_deploy_ft", "disp_main_deploy"),
        )
    },
    **{f"geometry_{key}_in": f"geometry_{key}" for key in SHAPE_KEYS},
    **{
        f"{c}_{old}": f"{c}_{new}"
        for c in ("drogue", "main")
        for old, new in (
            ("diameter_in", "diameter"),
            ("rate_fps", "rate"),
            ("cd_area_sqft", "cd_area"),
        )
    },
}
LEGACY_IN_METRES = {
    "site_dwelling_m": "site_dwelling",
    "site_min_dimension_m": "site_min_dimension",
    "sim_correlation_length_m": "sim_correlation_length",
    "zones_green_margin_m": "zones_green_margin",
    "zones_feature_distance_m": "zones_feature_distance",
}


# Which system each unit choice of the form belongs to.
_US_CHOICES = {"lb", "in", "ft", "kt", "mph"}
_WIND_DECIMALS = {"ft": 0, "m": 0, "kt": 1, "mph": 1, "ms": 1, "kmh": 1}


def _system_of_unit(unit: str) -> System:
    return "us" if unit in _US_CHOICES else "metric"


def wind_in_system(wind: Mapping[str, Any], system: System) -> dict[str, Any]:
    """A plan ``wind`` block (JSON data) with its altitudes and speeds (and each level's
    speed error) in ``system``'s units when the block's are the other system's; rounded to
    1 ft or 1 m and 0.1 of a speed unit. The same block when its units are the system's."""
    out = dict(wind)
    if not wind.get("levels"):
        return out
    alt_from = str(wind.get("altitude_unit") or "ft")
    speed_from = str(wind.get("speed_unit") or "kt")
    choices = SYSTEM_CHOICES[system]
    alt_to = alt_from if _system_of_unit(alt_from) == system else choices["wind_altitude_unit"]
    speed_to = speed_from if _system_of_unit(speed_from) == system else choices["wind_speed_unit"]
    if (alt_to, speed_to) == (alt_from, speed_from):
        return out
    alt_ratio = ALTITUDE_TO_M.get(alt_from, 1.0) / ALTITUDE_TO_M[alt_to]
    speed_ratio = SPEED_TO_MS.get(speed_from, 1.0) / SPEED_TO_MS[speed_to]
    levels = []
    for level in wind["levels"]:
        level = dict(level)
        if isinstance(level.get("altitude"), int | float):
            level["altitude"] = round(level["altitude"] * alt_ratio, _WIND_DECIMALS[alt_to])
        for key in ("speed", "sigma_speed"):
            if isinstance(level.get(key), int | float):
                level[key] = round(level[key] * speed_ratio, _WIND_DECIMALS[speed_to])
        levels.append(level)
    out.update(altitude_unit=alt_to, speed_unit=speed_to, levels=levels)
    return out


def _roundest(value: float, half: float) -> float:
    """The number with the fewest decimals (a whole number at least) within ``half`` of
    ``value``: what a number typed to some precision is in another unit."""
    for decimals in range(7):
        candidate = round(value, decimals)
        if abs(candidate - value) <= half:
            return candidate
    return value


def _typed_decimals(text: str) -> int:
    cleaned = text.strip().replace(",", "").replace(" ", "")
    mantissa = cleaned.lower().split("e")[0]
    return len(mantissa.partition(".")[2])


def converted(text: str, from_factor: float, to_factor: float, from_decimals: int = 3) -> str:
    """A typed number (``from_factor`` SI per unit) in another unit (``to_factor``), as
    precise as it was typed but never coarser than its unit's step (``from_decimals``: "8"
    kg is 17.637 lb, not 18 lb, and 17.637 lb is 8 kg again); a blank or a text that is no
    number is returned as it is."""
    if not text.strip() or from_factor == to_factor:
        return text
    try:
        value = parse_number(text)
    except ValueError:
        return text
    decimals = max(_typed_decimals(text), from_decimals)
    half = 0.5 * 10.0**-decimals * from_factor / to_factor
    return fmt_number(_roundest(value * from_factor / to_factor, half))


def switched(values: Mapping[str, str], target: System) -> dict[str, str]:
    """The typed form with its numbers in ``target``'s units (see the module)."""
    values = normalised(values)
    source = system_of(values)
    out = dict(values)
    out[SYSTEM_FIELD] = target
    if source == target:
        return out
    choices = SYSTEM_CHOICES[target]
    for spec in FIELDS:
        if spec.converts and spec.name not in SHAPE_LENGTHS:
            text = values.get(spec.name, "")
            step = DECIMALS.get(base_unit(spec.unit_in(source)), 3)
            factors = spec.factor_in(source), spec.factor_in(target)
            out[spec.name] = converted(text, *factors, step)
    for chute in CHUTES:
        for suffix in CHUTE_FIELDS:
            name = f"{chute}_{suffix}"
            (unit, from_f), to_f = chute_unit(suffix, source), chute_unit(suffix, target)[1]
            out[name] = converted(values.get(name, ""), from_f, to_f, DECIMALS.get(unit, 3))
    _choice(out, values, "rocket_mass_unit", ("rocket_mass",), MASS_UNITS, choices)
    _choice(out, values, SHAPE_UNIT_NAME, tuple(SHAPE_LENGTHS), SHAPE_UNITS, choices)
    rows = {m.group(2) for name in values if (m := WIND_NAME.match(name))}
    altitudes = tuple(f"wind_altitude_{row}" for row in rows)
    speeds = tuple(f"wind_{c}_{row}" for row in rows for c in ("speed", "sigma"))
    _choice(out, values, "wind_altitude_unit", altitudes, ALTITUDE_TO_M, choices)
    _choice(out, values, "wind_speed_unit", speeds, SPEED_TO_MS, choices)
    return out


def _choice(
    out: dict[str, str],
    values: Mapping[str, str],
    choice: str,
    names: tuple[str, ...],
    factors: Mapping[str, float],
    choices: Mapping[str, str],
) -> None:
    """A unit chosen beside some numbers: moved to the target system's own when it is the
    other system's (the numbers converted with it); a choice of the target's kept."""
    unit = (values.get(choice) or "").strip()
    if unit not in factors or _system_of_unit(unit) == _system_of_unit(choices[choice]):
        return
    to_unit = choices[choice]
    out[choice] = to_unit
    step = _WIND_DECIMALS.get(unit, DECIMALS.get(unit, 3))
    for name in names:
        out[name] = converted(values.get(name, ""), factors[unit], factors[to_unit], step)


def normalised(values: Mapping[str, str]) -> dict[str, str]:
    """The form's values under the current names (see the module); a form with an old
    name and no ``form_units`` field is a US one, and the old names in metres are converted to
    the new US fields' feet."""
    out = dict(values)
    old = [name for name in (*LEGACY_NAMES, *LEGACY_IN_METRES) if name in out]
    if not old:
        return out
    if SYSTEM_FIELD not in out:
        out[SYSTEM_FIELD] = "us"
    metric = system_of(out) == "metric"
    for name in old:
        text = out.pop(name)
        new = LEGACY_NAMES.get(name) or LEGACY_IN_METRES[name]
        if new in out:
            continue  # the new name wins
        if name in LEGACY_IN_METRES and not metric:
            text = converted(text, 1.0, FT, 3)
        out[new] = text
    return out


__all__ = ["converted", "normalised", "switched", "wind_in_system"]
