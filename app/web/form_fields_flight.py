"""The whole flight's fields of the plan form (issue 11; docs/whole-flight.md): the
rocket's shape, CG, inertia and margin, the motor's place and the ascent model; the
dispersions of the Monte Carlo and the recovery failure modes."""

from __future__ import annotations

from app.units import INCH
from app.web.form_spec import FormField, quantity
from app.web.form_spec import field as _f

# The whole flight (issue 11; docs/whole-flight.md, docs/ascent.md): the rocket's shape for
# Barrowman's centre of pressure, its CG and inertia at burnout, where the motor sits, the
# ascent model. Lengths from the nose tip, in the unit chosen beside them.
NOSE_SHAPES = (
    ("ogive", "ogive (tangent)"),
    ("conical", "conical"),
    ("von_karman", "Von Kármán (LD-Haack)"),
    ("parabolic", "parabolic"),
    ("elliptical", "elliptical"),
)
ASCENT_MODELS = (
    ("", "automatic: rigid body with a motor, else none"),
    ("rigid_body", "rigid body (attitude, weathercocking)"),
    ("point_mass", "point mass (no attitude)"),
    ("none", "none: the apogee above, over the site"),
)
# The shape's lengths (and the CG and the motor's place) are typed in one unit, chosen
# beside them (``geometry_length_unit``): inches in the US system, cm in the metric one.
SHAPE_UNITS: dict[str, float] = {"in": INCH, "cm": 0.01, "mm": 0.001}
SHAPE_UNIT_NAME = "geometry_length_unit"
# the shape's keys a shape must have (the others have defaults)
SHAPE_REQUIRED = ("overall_length", "nose_length", "fin_root_chord", "fin_tip_chord", "fin_span")


def _shape(key: str, label: str, hint: str = "") -> FormField:
    """A length of the rocket's shape (``rocket.geometry.<key>_m``), in the chosen unit."""
    return FormField(f"geometry_{key}", f"rocket.geometry.{key}_m", label, "in", INCH, hint=hint)


SHAPE = (
    _shape("overall_length", "Overall length", "nose tip to tail; blank: no shape"),
    _f(
        "geometry_nose_shape",
        "rocket.geometry.nose_shape",
        "Nose shape",
        kind="select",
        options=NOSE_SHAPES,
    ),
    _shape("nose_length", "Nose length"),
    _f(
        "geometry_fin_count",
        "rocket.geometry.fin_count",
        "Number of fins",
        kind="int",
        hint="3 to 8",
    ),
    _shape("fin_root_chord", "Fin root chord"),
    _shape("fin_tip_chord", "Fin tip chord"),
    _shape("fin_span", "Fin span", "root to tip, one fin"),
    _shape("fin_sweep", "Fin sweep", "root to tip leading edge, along the body; default 0"),
    _shape(
        "fin_from_tail", "Fins from the tail", "tail end to the root's trailing edge; default 0"
    ),
    _f(
        "rocket_cg_from_nose",
        "rocket.cg_from_nose_m",
        "CG from the nose",
        "in",
        INCH,
        hint="at burnout (empty motor in)",
    ),
    _f(
        "rocket_pitch_inertia_kgm2",
        "rocket.pitch_inertia_kgm2",
        "Pitch inertia",
        "kg·m²",
        hint="at burnout, about the CG; blank: a uniform rod",
    ),
    _f(
        "rocket_stability_margin_cal",
        "rocket.stability_margin_cal",
        "Static margin",
        "cal",
        hint="at burnout; only without a shape (a shape gives its own)",
    ),
    _f(
        "motor_position",
        "motor.position",
        "Motor aft end from the nose",
        "in",
        INCH,
        hint="with the .eng motor; default: flush with the tail",
    ),
    _f(
        "flight_ascent_model",
        "flight.ascent_model",
        "Ascent model",
        kind="select",
        options=ASCENT_MODELS,
    ),
)


def _spread(key: str, label: str, unit: str, default: str) -> FormField:
    """A 1-sigma dispersion (``dispersion.<key>``); blank: the documented default."""
    return FormField(f"disp_{key}", f"dispersion.{key}", label, unit, hint=f"default {default}")


def _failure(key: str, label: str, default: str) -> FormField:
    """A recovery failure's probability, typed in percent (``failure_modes.<key>``)."""
    path = f"failure_modes.{key}"
    return FormField(
        f"failure_{key}_percent", path, label, "% of flights", 0.01, hint=f"default {default}"
    )


DISPERSION = (
    _spread("impulse_percent", "Total impulse", "% 1σ", "3"),
    _spread("burn_time_percent", "Burn time", "% 1σ", "3"),
    _spread("dry_mass_percent", "Dry mass", "% 1σ", "2"),
    _spread("drag_percent", "Drag", "% 1σ", "5"),
    _spread("launch_angle_deg", "Launch angle", "deg 1σ", "1"),
    _spread("launch_azimuth_deg", "Rail azimuth", "deg 1σ", "2"),
    _spread("thrust_misalignment_deg", "Thrust misalignment", "deg 1σ", "0.1"),
    _spread("parachute_cd_percent", "Parachute Cd", "% 1σ", "5"),
    FormField(
        "disp_main_deploy",
        "dispersion.main_deploy_m",
        "Main deployment height",
        **quantity("height", "1σ"),
        hint="default 32.8 (10 m)",
        metric_hint="default 10",
    ),
    _spread("drogue_delay_s", "Drogue delay", "s 1σ", "0.5"),
)
FAILURES = (
    _failure("main_fails", "Main fails", "2"),
    _failure("drogue_fails", "Drogue fails", "2"),
    _failure("no_recovery", "No recovery (ballistic)", "1"),
    _f(
        "zones_failure_no_go_risk_percent",
        "zones.failure_no_go_risk",
        "No go at a risk of",
        "%",
        0.01,
        hint="a failure's probability times its landings on habitation; default 0.1",
    ),
)
# The fields typed in the chosen length unit (their table unit, "in", is the US default).
SHAPE_LENGTHS = frozenset(f.name for f in SHAPE if f.unit == "in")
SHAPE_KEYS = tuple(n.removeprefix("geometry_") for n in SHAPE_LENGTHS if n.startswith("geometry_"))
