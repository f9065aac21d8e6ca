"""The plan form's field table: each input's form name, the plan path it fills, its label,
its unit and the factor to SI (issue 17 point 3: the table in its own module).

The form is a flat set of text fields (``site_elevation``, ``wind_speed_3``, ...), their
numbers typed in the form's unit system (the hidden ``form_units`` field; each field's unit in
both systems is in its :class:`FormField`). Every
number field is a text input on purpose: a browser's number input silently sends an empty
string for "12,5" or "abc", and the RSO's typing would be lost. Here the server reads what
was typed, keeps it, and explains what is wrong with it.

:data:`FIELDS` is the one table that ties a form field to its plan path and its unit
factor; it drives both directions (:mod:`app.web.forms`) and the mapping of plan errors
back to form fields (:mod:`app.web.form_errors`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from app.units import MASS_TO_KG
from app.web.form_fields_flight import (
    DISPERSION,
    FAILURES,
    SHAPE,
    SHAPE_KEYS,
    SHAPE_LENGTHS,
    SHAPE_REQUIRED,
    SHAPE_UNIT_NAME,
    SHAPE_UNITS,
)
from app.web.form_spec import QUANTITIES, SYSTEM_FIELD, FormField, Kind, System, quantity
from app.web.form_spec import field as _f

__all__ = [
    "DISPERSION",
    "FAILURES",
    "SHAPE",
    "SHAPE_KEYS",
    "SHAPE_LENGTHS",
    "SHAPE_REQUIRED",
    "SHAPE_UNITS",
    "SHAPE_UNIT_NAME",
    "SYSTEM_FIELD",
    "FormField",
    "Kind",
    "System",
]


SITE = (
    _f("site_name", "site.name", "Site name", kind="text"),
    _f("site_lat", "site.lat", "Latitude", "deg N", hint="optional; with longitude"),
    _f("site_lon", "site.lon", "Longitude", "deg E", hint="optional; west is negative"),
    _f(
        "site_elevation",
        "site.elevation_m",
        "Elevation",
        required=True,
        **quantity("height", "AMSL"),
    ),
    _f(
        "site_dwelling",
        "site.distance_to_nearest_dwelling_m",
        "Nearest dwelling",
        **quantity("height"),
        hint="optional; for the launch-angle limit",
    ),
    _f(
        "site_min_dimension",
        "site.min_dimension_m",
        "Smallest site dimension",
        **quantity("height"),
    ),
)
ROCKET = (
    _f("rocket_name", "rocket.name", "Rocket name", kind="text"),
    _f("rocket_mass", "rocket.dry_mass_kg", "Mass without propellant", required=True),
    _f(
        "rocket_body_diameter",
        "rocket.body_diameter_m",
        "Body diameter",
        **quantity("small"),
        required=True,
    ),
    _f(
        "rocket_body_length",
        "rocket.body_length_m",
        "Body length",
        **quantity("small"),
        required=True,
    ),
    _f("rocket_fin_area", "rocket.fin_area_m2", "Area of one fin", **quantity("small_area")),
    _f(
        "rocket_drag_coefficient",
        "rocket.drag_coefficient",
        "Body Cd (ballistic)",
        hint="default 0.5",
    ),
)
FLIGHT = (
    _f(
        "flight_apogee", "flight.apogee_m_agl", "Apogee", **quantity("height", "AGL"), required=True
    ),
    _f(
        "flight_main_deploy",
        "flight.main_deploy_m_agl",
        "Main deployment",
        **quantity("height", "AGL"),
    ),
    _f("flight_launch_angle_deg", "flight.launch_angle_deg", "Launch angle", "deg from vertical"),
    _f(
        "flight_launch_azimuth_deg",
        "flight.launch_azimuth_deg",
        "Rail leans toward",
        "deg true",
    ),
    _f(
        "flight_burnout_velocity",
        "flight.burnout_velocity_ms",
        "Burnout velocity V",
        **quantity("speed"),
        hint="optional, from your own simulation",
    ),
    _f(
        "flight_time_to_apogee_s",
        "flight.time_to_apogee_s",
        "Time to apogee t",
        "s",
        hint="optional, from your own simulation",
    ),
    _f("flight_rail_length", "flight.rail_length_m", "Rail length", **quantity("length")),
    _f(
        "flight_rail_exit_velocity",
        "flight.rail_exit_velocity_ms",
        "Rail exit velocity",
        **quantity("speed"),
        hint="optional, for the surface-wind limit",
    ),
    _f(
        "flight_surface_wind",
        "flight.surface_wind_ms",
        "Surface wind",
        **quantity("wind"),
        hint="optional",
    ),
    _f(
        "flight_launch_time",
        "flight.launch_time",
        "Launch time",
        "UTC",
        kind="datetime",
        hint="optional",
    ),
)
MOTOR = (
    _f(
        "motor_designation",
        "motor.designation",
        "Motor designation",
        kind="text",
        hint="picks one motor of a file holding several",
    ),
    _f(
        "ballistic_method",
        "ballistic.method",
        "Ballistic method",
        kind="select",
        options=(
            ("", "automatic: numeric with a motor, else the paper's"),
            ("paper", "the paper's formula (V and t, or apogee)"),
            ("numeric", "numeric trajectory (needs a motor and a rail length)"),
        ),
    ),
)
ATMOSPHERE = (
    _f("atm_rho0", "atmosphere.rho0_kgm3", "Sea-level density", "kg/m³", hint="default 1.225"),
    _f("atm_t0_k", "atmosphere.t0_k", "Sea-level temperature", "K", hint="default 288.15"),
    _f(
        "atm_site_temperature_c",
        "atmosphere.site_temperature_c",
        "Site temperature",
        "°C",
        hint="optional; sets the sea-level temperature",
    ),
    _f(
        "atm_lapse_k_per_km",
        "atmosphere.lapse_k_per_m",
        "Lapse rate",
        "K/km",
        0.001,
        hint="default 8",
    ),
    _f("atm_r", "atmosphere.r_j_per_kgk", "Gas constant R", "J/(kg·K)", hint="default 287.05"),
    _f("atm_g", "atmosphere.g_ms2", "Gravity g", "m/s²", hint="default 9.80665"),
    _f(
        "atm_tropopause",
        "atmosphere.tropopause_m",
        "Tropopause",
        **quantity("height", "AMSL"),
        hint="default 36,089",
        metric_hint="default 11,000",
    ),
)
SIMULATION = (
    _f("sim_samples", "simulation.samples", "Monte Carlo samples", kind="int", hint="default 2000"),
    _f("sim_seed", "simulation.seed", "Random seed", kind="int", hint="same seed, same answer"),
    _f(
        "sim_layer",
        "simulation.layer_m",
        "Layer thickness",
        **quantity("height"),
        hint="default 100",
        metric_hint="default 30.48",
    ),
    _f(
        "sim_error_model",
        "simulation.error_model",
        "Wind error model",
        kind="select",
        options=(("correlated", "correlated with altitude"), ("layer", "independent layers")),
    ),
    _f(
        "sim_correlation_length",
        "simulation.correlation_length_m",
        "Correlation length",
        **quantity("height"),
        hint="default 3,281",
        metric_hint="default 1,000",
    ),
    _f("sim_k_random", "simulation.k_random", "Random error factor", hint="default 1"),
    _f("sim_k_variability", "simulation.k_variability", "VRB error factor", hint="default 1"),
    _f(
        "zones_green_probability",
        "zones.green_probability",
        "Green zone probability",
        hint="default 0.997",
    ),
    _f(
        "zones_green_margin",
        "zones.green_margin_m",
        "Green zone margin",
        **quantity("height"),
        hint="default 0",
    ),
    _f(
        "zones_feature_distance",
        "zones.feature_distance_m",
        "Near-feature distance",
        **quantity("height"),
        hint="default 0",
    ),
)
# The waiver and the sky (issue 19; docs/waiver-and-sky.md).
WAIVER = (
    _f("waiver_reference", "waiver.reference", "Waiver / NOTAM", kind="text", hint="optional"),
    _f("waiver_ceiling", "waiver.ceiling_m", "Waiver ceiling", **quantity("height")),
    _f(
        "waiver_ceiling_ref",
        "waiver.ceiling_ref",
        "Ceiling above",
        kind="select",
        options=(("agl", "the ground (AGL)"), ("msl", "sea level (MSL)")),
    ),
    _f("waiver_radius", "waiver.radius_m", "Waiver radius", **quantity("far")),
    _f(
        "waiver_center_lat",
        "waiver.center_lat",
        "Circle centre latitude",
        "deg N",
        hint="blank: the launch site",
    ),
    _f("waiver_center_lon", "waiver.center_lon", "Circle centre longitude", "deg E"),
    _f("waiver_valid_from", "waiver.valid_from", "Waiver from", "UTC", kind="datetime"),
    _f("waiver_valid_to", "waiver.valid_to", "Waiver to", "UTC", kind="datetime"),
)
WEATHER = (
    _f(
        "weather_cloud_cover_tenths",
        "weather.cloud_cover_tenths",
        "Cloud cover",
        "tenths",
        hint="more than 5 is no go",
    ),
    _f("weather_cloud_base", "weather.cloud_base_m", "Cloud base", **quantity("height", "AGL")),
    _f(
        "weather_visibility",
        "weather.visibility_m",
        "Visibility",
        **quantity("visibility"),
        hint="under 5 is no go",
        metric_hint="under 8.05 km is no go",
    ),
    _f("weather_surface_wind", "weather.surface_wind_ms", "Wind at the pad", **quantity("wind")),
    _f(
        "weather_gust",
        "weather.gust_ms",
        "Gusts",
        **quantity("wind"),
        hint="over 17.4 kt (20 mph) is no go",
        metric_hint="over 8.9 m/s is no go",
    ),
    _f("weather_source", "weather.source", "Weather source", kind="text", hint="optional"),
    _f("weather_time", "weather.time", "Observed at", "UTC", kind="datetime"),
    _f(
        "weather_metar",
        "weather.metar",
        "METAR",
        kind="textarea",
        hint="the nearest airport's report; typed numbers above win over it",
    ),
    _f(
        "weather_taf",
        "weather.taf",
        "TAF",
        kind="textarea",
        hint="read at the launch time (FM, BECMG, TEMPO, PROB)",
    ),
)
# The wind's speed units: plan value -> what the pages write.
SPEED_LABELS = {"kt": "kt", "mph": "mph", "ms": "m/s", "kmh": "km/h"}
WIND_CHOICES = (
    _f(
        "wind_altitude_unit",
        "wind.altitude_unit",
        "Altitude unit",
        kind="select",
        options=(("ft", "ft AMSL"), ("m", "m AMSL")),
    ),
    _f(
        "wind_speed_unit",
        "wind.speed_unit",
        "Speed unit",
        kind="select",
        options=tuple(SPEED_LABELS.items()),
    ),
    _f(
        "wind_direction",
        "wind.direction",
        "Heading is the wind's",
        kind="select",
        options=(("from", "from (as F214)"), ("toward", "toward")),
    ),
    _f("wind_source", "wind.source", "Source", kind="text", hint="optional"),
    _f(
        "wind_valid_from",
        "wind.valid_from",
        "Valid from",
        "UTC",
        kind="datetime",
        hint="the forecast's validity; without it the decision needs the RSO",
    ),
    _f("wind_valid_to", "wind.valid_to", "Valid to", "UTC", kind="datetime"),
)
FIELDS: tuple[FormField, ...] = (
    SITE + ROCKET + FLIGHT + MOTOR + ATMOSPHERE + SIMULATION + WIND_CHOICES + WAIVER + WEATHER
) + (SHAPE + DISPERSION + FAILURES)
BY_NAME = {f.name: f for f in FIELDS}

MASS_UNITS = MASS_TO_KG
CHUTES = ("drogue", "main")
CHUTE_WAYS = (
    ("size", "size and Cd"),
    ("rate", "descent rate"),
    ("sea_level_rate", "descent rate at sea level"),
    ("cd_area", "drag area CdS"),
    ("none", "none"),
)
# parachute form fields: suffix -> (plan key, label, quantity of QUANTITIES or "" for none)
CHUTE_FIELDS = {
    "diameter": ("diameter_m", "Diameter", "small"),
    "cd": ("cd", "Cd", ""),
    "rate": ("descent_rate_ms", "Descent rate", "speed"),
    "cd_area": ("cd_area_m2", "Drag area CdS", "area"),
}
WIND_COLUMNS = ("altitude", "direction", "speed")  # plus the VRB tick "variable"
# A level's own speed error and temperature (CSV profiles, soundings) ride along in hidden
# fields of its row, so editing the table never drops them.
WIND_HIDDEN = {"sigma": "sigma_speed", "temperature": "temperature_c"}
WIND_COLUMN_WORDS = {
    "altitude": "altitude",
    "direction": "direction",
    "speed": "speed",
    "variable": "variable (VRB)",
    "sigma": "speed error",
    "temperature": "temperature",
}
WIND_NAME = re.compile(r"^wind_(altitude|direction|speed|variable|sigma|temperature)_(\d{1,4})$")
# Parts of a plan the form does not show: they travel in the hidden ``plan_extras`` field
# (JSON) and are put back on submit, so a plan edited here loses nothing.
EXTRA_PATHS = (
    "motor",
    "ballistic",
    "rocket.drag_curve",
    "flight.apogee_offset_east_m",
    "flight.apogee_offset_north_m",
    "zones.green_margin_percent",
    "zones.amber_edge_percent",
    "zones.amber_edge_max_dwellings",
    "wind.station",
    "wind.extension",
    "wind.notes",
    "wind.members",
    "simulation.k_residual",
    "site.waiver",
    "weather.clear_below_m",
    # the OpenRocket file a rocket was read from (docs/openrocket.md)
    "rocket.source",
)
# The same parts in the form's words, for the banner that says they are kept.
EXTRA_WORDS = {
    "motor": "the motor (its thrust curve)",
    "ballistic": "the ballistic settings",
    "rocket.drag_curve": "a drag curve",
    "flight.apogee_offset_east_m": "the apogee's offset east",
    "flight.apogee_offset_north_m": "the apogee's offset north",
    "zones.green_margin_percent": "the green zone's margin in percent",
    "zones.amber_edge_percent": "the amber edge in percent",
    "zones.amber_edge_max_dwellings": "the amber edge's dwellings",
    "wind.station": "the wind's station",
    "wind.extension": "the wind's extension above its top level",
    "wind.notes": "the wind's notes",
    "wind.members": "the wind's ensemble members",
    "simulation.k_residual": "the residual error factor",
    "site.waiver": "the site's waiver",
    "weather.clear_below_m": "the sky's clear-below height",
    "rocket.source": "the OpenRocket file it was read from",
}
LEVEL_KEY = {"altitude": "altitude", "direction": "direction_deg", "speed": "speed"}

# The units a new form (or one switched to a system) chooses beside the numbers: the
# mass, the shape's lengths, the wind table's altitude and speed.
SYSTEM_CHOICES: dict[str, dict[str, str]] = {
    "us": {
        "rocket_mass_unit": "lb",
        "geometry_length_unit": "in",
        "wind_altitude_unit": "ft",
        "wind_speed_unit": "kt",
    },
    "metric": {
        "rocket_mass_unit": "kg",
        "geometry_length_unit": "cm",
        "wind_altitude_unit": "m",
        "wind_speed_unit": "ms",
    },
}


def system_of(values: Mapping[str, str]) -> System:
    """The unit system a form's numbers are typed in (its hidden field; US without one,
    as every form before the field)."""
    return "metric" if (values.get(SYSTEM_FIELD) or "").strip() == "metric" else "us"


def chute_unit(suffix: str, system: str) -> tuple[str, float]:
    """A parachute field's unit and factor to SI in ``system``."""
    kind = CHUTE_FIELDS[suffix][2]
    if not kind:
        return "", 1.0
    return QUANTITIES[kind][1 if system == "metric" else 0]


def field_label(name: str) -> str:
    """The label a form field has on the page (its name in words when it has none)."""
    spec = BY_NAME.get(name)
    if spec is not None:
        return spec.label
    chute, _, suffix = name.partition("_")
    if chute in CHUTES and suffix in CHUTE_FIELDS:
        return f"{chute.capitalize()} {CHUTE_FIELDS[suffix][1]}"
    if chute in CHUTES and suffix == "way":
        return f"{chute.capitalize()} given as"
    words = name.replace("_", " ")
    return words[:1].upper() + words[1:]
