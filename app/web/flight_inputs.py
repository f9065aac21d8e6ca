"""The whole flight's inputs (issue 11) as rows of the results page's "Inputs" table, in
the form's words and the page's units (inches or cm from the nose tip, ft or m, percent),
so the printed page says what the flight was flown with; nothing when the plan flies no
ascent and gives none of it.
"""

from __future__ import annotations

from app.quantities import Units
from app.schemas.plan import Dispersion, FailureModes, Plan

ASCENT_WORDS = {
    "rigid_body": "rigid body (attitude, weathercocking)",
    "point_mass": "point mass (no attitude)",
    "none": "none: the typed apogee over the site",
}


_US = Units("us")


def _length(metres: float, u: Units = _US) -> str:
    """A length of the rocket: inches or centimetres, to a tenth."""
    return u.small(metres, 1)


def _percent(fraction: float) -> str:
    return f"{fraction * 100:g} %"


def _shape_words(plan: Plan, u: Units = _US) -> str:
    g = plan.rocket.geometry
    if g is None:
        return "not given"
    return (
        f"{_length(g.overall_length_m, u)} overall; {g.nose_shape.replace('_', ' ')} nose "
        f"{_length(g.nose_length_m, u)}; {g.fin_count} fins, root "
        f"{_length(g.fin_root_chord_m, u)}, tip {_length(g.fin_tip_chord_m, u)}, span "
        f"{_length(g.fin_span_m, u)}, sweep {_length(g.fin_sweep_m, u)}, "
        f"{_length(g.fin_from_tail_m, u)} from the tail"
    )


def _mass_words(plan: Plan, u: Units = _US) -> str:
    r = plan.rocket
    cg = "CG not given" if r.cg_from_nose_m is None else f"CG {_length(r.cg_from_nose_m, u)}"
    inertia = (
        "pitch inertia not given (a uniform rod)"
        if r.pitch_inertia_kgm2 is None
        else f"pitch inertia {r.pitch_inertia_kgm2:g} kg·m²"
    )
    words = f"{cg} from the nose, {inertia} (at burnout)"
    if r.stability_margin_cal is not None:
        words += f"; static margin {r.stability_margin_cal:g} cal"
    return words


def _motor_words(plan: Plan, u: Units = _US) -> str:
    m = plan.motor
    if m is None:
        return "none"
    name = m.designation or ("an uploaded motor" if m.motor_id else "from its .eng file")
    place = "flush with the tail" if m.position is None else f"aft end {_length(m.position, u)}"
    return f"{name}, {place} from the nose" if m.position is not None else f"{name}, {place}"


def _dispersion_words(d: Dispersion | None, u: Units = _US) -> str:
    if d is None:
        return "the documented defaults (docs/whole-flight.md)"
    return (
        f"impulse {d.impulse_percent:g} %, burn time {d.burn_time_percent:g} %, dry mass "
        f"{d.dry_mass_percent:g} %, drag {d.drag_percent:g} %, launch angle "
        f"{d.launch_angle_deg:g}°, rail azimuth {d.launch_azimuth_deg:g}°, thrust "
        f"misalignment {d.thrust_misalignment_deg:g}°, parachute Cd "
        f"{d.parachute_cd_percent:g} %, main deployment {u.height(d.main_deploy_m)}, "
        f"drogue delay {d.drogue_delay_s:g} s"
    )


def _failure_words(plan: Plan) -> str:
    f = plan.failure_modes or FailureModes()
    words = (
        f"main fails {_percent(f.main_fails)}, drogue fails {_percent(f.drogue_fails)}, "
        f"no recovery {_percent(f.no_recovery)}"
    )
    if plan.failure_modes is None:
        words += " (the defaults)"
    risk = plan.zones.failure_no_go_risk
    return words + ("" if risk is None else f"; no go at a risk of {_percent(risk)}")


def whole_flight_rows(plan: Plan, u: Units | None = None) -> list[tuple[str, str]]:
    """The rows in ``u``'s units (US without), or [] for a plan that flies no ascent and
    gives none of its inputs."""
    u = u or _US
    r = plan.rocket
    given = (
        r.geometry,
        r.cg_from_nose_m,
        r.pitch_inertia_kgm2,
        r.stability_margin_cal,
        plan.flight.ascent_model,
        plan.dispersion,
        plan.failure_modes,
    )
    if not plan.flies_ascent and all(value is None for value in given):
        return []
    return [
        ("Ascent model", ASCENT_WORDS[plan.ascent_model]),
        ("Motor", _motor_words(plan, u)),
        ("Rocket shape", _shape_words(plan, u)),
        ("CG and inertia", _mass_words(plan, u)),
        ("Dispersions (1σ)", _dispersion_words(plan.dispersion, u)),
        ("Recovery failures", _failure_words(plan)),
    ]
