"""Plan -> the whole flight of every Monte Carlo sample (issue 11; docs/whole-flight.md).

Entry points:

- ``with_flown_apogee(plan, motors) -> Plan``: the plan with ``flight.apogee_m_agl`` filled
  in by the nominal flight when the plan leaves it out and flies a motor (the other
  services call it first, so everything that reads the apogee reads the flown one);
- ``run(plan, motors) -> WholeFlightRun``: the nominal flight and every sample's whole
  flight (ascent, apogee state, descent under each recovery mode), with the warnings of
  every default assumed.

The whole flight runs only for a plan with a motor and ``flight.ascent_model`` other than
``none`` (:attr:`Plan.flies_ascent`); a plan without a motor never comes here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.errors import PlanError
from app.formats.eng import EngMotor
from app.physics.ascent_forces import static_margins_cal
from app.physics.ascent_inputs import AscentModel, Launch, Vehicle, default_pitch_inertia_kgm2
from app.physics.atmosphere import Atmosphere
from app.physics.barrowman import Airframe, static_margin_cal
from app.physics.drift import ErrorModel
from app.physics.errors import ModelInputError
from app.physics.flight import (
    Dispersion,
    Mode,
    WholeFlight,
    WholeFlightInputs,
    fly_nominal,
    fly_whole,
)
from app.physics.trajectory import ThrustCurve
from app.schemas.plan import Dispersion as PlanDispersion
from app.schemas.plan import FailureModes, Plan
from app.services.convert import (
    atmosphere_from_plan,
    checked,
    descent_body_from_plan,
    plan_error,
    sample_errors_from_plan,
    wind_profile_from_plan,
)
from app.services.motor import MotorLookup, load_motor

DEFAULT_MARGIN_CAL = 2.0
# Without a CG, the burnout CG is taken this far back along the rocket (a typical stable
# high-power rocket's); said in the warnings.
DEFAULT_CG_FRACTION = 0.6
APOGEE_WARN_FRACTION = 0.10

# Physics argument names -> plan fields (Vehicle, Airframe, Launch, fly, fall, descend).
FIELDS = {
    "dry_mass_kg": "rocket.dry_mass_kg",
    "cg_burnout_from_nose_m": "rocket.cg_from_nose_m",
    "cg_from_nose_m": "rocket.cg_from_nose_m",
    "pitch_inertia_burnout_kgm2": "rocket.pitch_inertia_kgm2",
    "body_diameter_m": "rocket.body_diameter_m",
    "overall_length_m": "rocket.geometry.overall_length_m",
    "motor_length_m": "motor.position",
    "motor_aft_from_nose_m": "motor.position",
    "motor_diameter_m": "motor",
    "drag_coefficient": "rocket.drag_coefficient",
    "drag_curve": "rocket.drag_curve",
    "stability_margin_cal": "rocket.stability_margin_cal",
    "static_margin_cal": "rocket.geometry",
    "margin": "rocket.geometry",
    "airframe": "rocket.geometry",
    "nose_shape": "rocket.geometry.nose_shape",
    "nose_length_m": "rocket.geometry.nose_length_m",
    "fin_count": "rocket.geometry.fin_count",
    "fin_root_chord_m": "rocket.geometry.fin_root_chord_m",
    "fin_tip_chord_m": "rocket.geometry.fin_tip_chord_m",
    "fin_span_m": "rocket.geometry.fin_span_m",
    "fin_sweep_m": "rocket.geometry.fin_sweep_m",
    "fin_from_tail_m": "rocket.geometry.fin_from_tail_m",
    "rail_length_m": "flight.rail_length_m",
    "site_elevation_m": "site.elevation_m",
    "launch_angle_deg": "flight.launch_angle_deg",
    "launch_azimuth_deg": "flight.launch_azimuth_deg",
    "thrust_n": "motor",
    "time_s": "motor",
    "propellant_mass_kg": "motor",
    "thrust": "motor",
    "layer_m": "simulation.layer_m",
    "samples": "simulation.samples",
    "kind": "simulation.error_model",
    "correlation_length_m": "simulation.correlation_length_m",
    "k_random": "simulation.k_random",
    "k_variability": "simulation.k_variability",
    "impulse": "dispersion.impulse_percent",
    "burn_time": "dispersion.burn_time_percent",
    "dry_mass": "dispersion.dry_mass_percent",
    "drag": "dispersion.drag_percent",
    "parachute_cd": "dispersion.parachute_cd_percent",
    "main_deploy_m": "dispersion.main_deploy_m",
    "drogue_delay_s": "dispersion.drogue_delay_s",
    "thrust_misalignment_deg": "dispersion.thrust_misalignment_deg",
    "main_deploy_m_agl": "flight.main_deploy_m_agl",
    "apogee_m_agl": "flight",
    "flight": "flight",
}


@dataclass(frozen=True)
class FlightSetup:
    """The plan as the whole flight sees it, and what was assumed to get there."""

    vehicle: Vehicle
    launch: Launch
    atmosphere: Atmosphere
    model: AscentModel
    warnings: tuple[str, ...]


@dataclass(frozen=True)
class WholeFlightRun:
    """The physics of the whole flight of a plan and the warnings of its defaults."""

    setup: FlightSetup
    flight: WholeFlight
    inputs: WholeFlightInputs
    warnings: tuple[str, ...]
    dispersion: dict[str, float]
    # The plan's error model as given (inputs.errors is the one the samples were drawn
    # with: with members, k_random x k_residual); the answer reports both.
    plan_errors: ErrorModel


def _model(plan: Plan) -> AscentModel:
    model = plan.ascent_model
    assert model != "none", "the whole flight runs only for plans that fly an ascent"
    return model


def _airframe(plan: Plan) -> Airframe | None:
    g = plan.rocket.geometry
    if g is None:
        return None
    return checked(
        lambda: Airframe(
            body_diameter_m=plan.rocket.body_diameter_m,
            overall_length_m=g.overall_length_m,
            nose_shape=g.nose_shape,
            nose_length_m=g.nose_length_m,
            fin_count=g.fin_count,
            fin_root_chord_m=g.fin_root_chord_m,
            fin_tip_chord_m=g.fin_tip_chord_m,
            fin_span_m=g.fin_span_m,
            fin_sweep_m=g.fin_sweep_m,
            fin_from_tail_m=g.fin_from_tail_m,
        ),
        FIELDS,
        "rocket.geometry",
    )


def setup(plan: Plan, motor: EngMotor) -> FlightSetup:
    """Vehicle, rail and air of the plan; every default assumed is said in ``warnings``.

    Raises PlanError naming the field: no rail length, a geometry without a CG, an
    unstable geometry (the margin found) unless ``point_mass``, anything the physics
    refuses.
    """
    r, f = plan.rocket, plan.flight
    model = _model(plan)
    warnings: list[str] = []
    airframe = _airframe(plan)
    length = r.geometry.overall_length_m if r.geometry is not None else r.body_length_m
    if f.rail_length_m is None:
        raise PlanError.single(
            "flight.rail_length_m",
            "needed to fly the ascent (the rail guides the rocket until it flies straight)",
        )
    cg = r.cg_from_nose_m
    if cg is None:
        if airframe is not None and model == "rigid_body":
            raise PlanError.single(
                "rocket.cg_from_nose_m",
                "needed with rocket.geometry: the static margin is the centre of pressure "
                "minus the CG (at burnout, empty motor in)",
            )
        cg = DEFAULT_CG_FRACTION * length
        warnings.append(
            f"rocket.cg_from_nose_m not given: the burnout CG is taken {cg:.2f} m from the "
            f"nose ({DEFAULT_CG_FRACTION:.0%} of the {length:g} m length); give it"
        )
    inertia = r.pitch_inertia_kgm2
    if inertia is None:
        inertia = default_pitch_inertia_kgm2(r.dry_mass_kg, length)
        warnings.append(
            f"rocket.pitch_inertia_kgm2 not given: {inertia:.2f} kg m2 assumed (a uniform rod "
            f"of {r.dry_mass_kg:g} kg and {length:g} m, m L^2 / 12)"
        )
    margin = r.stability_margin_cal
    if airframe is not None:
        if margin is not None:
            warnings.append(
                "rocket.stability_margin_cal is not used: the margin comes from "
                "rocket.geometry (Barrowman)"
            )
            margin = None
        try:
            found = static_margin_cal(airframe, cg)
        except ModelInputError as exc:
            raise plan_error(exc, FIELDS, "rocket.geometry") from exc
        if found <= 0 and model == "rigid_body":
            raise PlanError.single(
                "rocket.geometry",
                f"unstable: the static margin at burnout is {found:.2f} calibres (Barrowman "
                f"centre of pressure {cg + found * r.body_diameter_m:.3f} m from the nose, CG "
                f"{cg:.3f} m): the rocket cannot fly straight (ascent_model point_mass "
                "ignores the attitude)",
            )
    elif margin is None:
        # Assumed stable by DEFAULT_MARGIN_CAL all the way: at burnout, or at liftoff when the
        # propellant (aft) puts the liftoff CG behind the burnout one.
        prop = motor.propellant_kg
        aft = plan.motor.position if plan.motor is not None and plan.motor.position else length
        prop_cg = aft - 0.5 * motor.length_mm / 1000.0
        liftoff_cg = (r.dry_mass_kg * cg + prop * prop_cg) / (r.dry_mass_kg + prop)
        margin = DEFAULT_MARGIN_CAL + max(0.0, (liftoff_cg - cg) / r.body_diameter_m)
        if model == "rigid_body":
            warnings.append(
                f"no rocket.geometry and no rocket.stability_margin_cal: a static margin of "
                f"{DEFAULT_MARGIN_CAL:g} calibres is assumed at the less stable of liftoff and "
                f"burnout ({margin:.2f} calibres at burnout)"
            )
    if f.launch_angle_deg is None:
        warnings.append("flight.launch_angle_deg not given: the ascent flies from a vertical rail")
    curve = None
    if r.drag_curve is not None:
        curve = (
            np.array([m for m, _ in r.drag_curve]),
            np.array([c for _, c in r.drag_curve]),
        )
    atmosphere = atmosphere_from_plan(plan)
    try:
        thrust = ThrustCurve(np.array(motor.time_s), np.array(motor.thrust_n), motor.propellant_kg)
        vehicle = Vehicle(
            dry_mass_kg=r.dry_mass_kg,
            cg_burnout_from_nose_m=cg,
            pitch_inertia_burnout_kgm2=inertia,
            body_diameter_m=r.body_diameter_m,
            overall_length_m=length,
            thrust=thrust,
            motor_length_m=motor.length_mm / 1000.0,
            motor_aft_from_nose_m=plan.motor.position if plan.motor is not None else None,
            motor_diameter_m=motor.diameter_mm / 1000.0,
            drag_coefficient=r.drag_coefficient,
            drag_curve=curve,
            airframe=airframe,
            stability_margin_cal=margin,
        )
        launch = Launch(
            rail_length_m=f.rail_length_m,
            site_elevation_m=plan.site.elevation_m,
            launch_angle_deg=f.launch_angle_or_vertical_deg,
            launch_azimuth_deg=f.launch_azimuth_deg,
        )
    except ModelInputError as exc:
        raise plan_error(exc, FIELDS, "rocket") from exc
    if model == "rigid_body":
        liftoff, burnout = static_margins_cal(vehicle)
        if min(liftoff, burnout) <= 0:
            field = "rocket.geometry" if airframe is not None else "rocket.stability_margin_cal"
            raise PlanError.single(
                field,
                f"unstable at liftoff: the static margin is {liftoff:.2f} calibres with the "
                f"propellant in ({burnout:.2f} at burnout): the motor's weight aft moves the CG "
                "behind the centre of pressure (ascent_model point_mass ignores the attitude)",
            )
    return FlightSetup(vehicle, launch, atmosphere, model, tuple(warnings))


def dispersion_of(plan: Plan) -> tuple[Dispersion, PlanDispersion]:
    """The plan's 1-sigma dispersions (the documented defaults when not given), in the
    physics' units (fractions), and the plan block they came from."""
    d = plan.dispersion or PlanDispersion()
    return (
        Dispersion(
            impulse=d.impulse_percent / 100.0,
            burn_time=d.burn_time_percent / 100.0,
            dry_mass=d.dry_mass_percent / 100.0,
            drag=d.drag_percent / 100.0,
            launch_angle_deg=d.launch_angle_deg,
            launch_azimuth_deg=d.launch_azimuth_deg,
            thrust_misalignment_deg=d.thrust_misalignment_deg,
            parachute_cd=d.parachute_cd_percent / 100.0,
            main_deploy_m=d.main_deploy_m,
            drogue_delay_s=d.drogue_delay_s,
        ),
        d,
    )


def probabilities_of(plan: Plan) -> dict[Mode, float]:
    fm = plan.failure_modes or FailureModes()
    return {
        "nominal": fm.nominal,
        "main_fails": fm.main_fails,
        "drogue_fails": fm.drogue_fails,
        "no_recovery": fm.no_recovery,
    }


def _fly_error(exc: ModelInputError) -> PlanError:
    return plan_error(exc, FIELDS, "plan")


def flown_apogee_m_agl(plan: Plan, motors: MotorLookup | None = None) -> float:
    """The nominal flight's apogee (zero dispersion, the mean wind; still air without one)."""
    s = setup(plan, load_motor(plan, motors))
    profile = wind_profile_from_plan(plan) if plan.wind is not None else None
    try:
        ascent = fly_nominal(
            s.vehicle, s.launch, s.atmosphere, profile, plan.simulation.layer_m, model=s.model
        )
    except ModelInputError as exc:
        raise _fly_error(exc) from exc
    return float(ascent.apogee_m_agl[0])


def with_flown_apogee(plan: Plan, motors: MotorLookup | None = None) -> Plan:
    """``plan`` itself when it gives its apogee or flies no ascent; else a copy whose
    ``flight.apogee_m_agl`` is the nominal flight's apogee."""
    if plan.flight.apogee_m_agl is not None or not plan.flies_ascent:
        return plan
    return with_apogee(plan, flown_apogee_m_agl(plan, motors))


def with_apogee(plan: Plan, apogee: float) -> Plan:
    """A copy of ``plan`` whose ``flight.apogee_m_agl`` is the flown ``apogee`` (m AGL);
    ``plan`` itself when it gives its own."""
    if plan.flight.apogee_m_agl is not None:
        return plan
    deploy = plan.flight.main_deploy_m_agl
    if deploy is not None and deploy > apogee:
        raise PlanError.single(
            "flight.main_deploy_m_agl",
            f"{deploy:g} m is above the flown apogee ({apogee:,.0f} m AGL)",
        )
    flight = plan.flight.model_copy(update={"apogee_m_agl": apogee})
    return plan.model_copy(update={"flight": flight})


def _dispersion_warnings(plan: Plan, given: PlanDispersion) -> list[str]:
    out = []
    if plan.dispersion is None:
        out.append(
            "dispersion not given: the documented 1-sigma defaults are used (impulse "
            f"{given.impulse_percent:g} %, burn time {given.burn_time_percent:g} %, dry mass "
            f"{given.dry_mass_percent:g} %, drag {given.drag_percent:g} %, launch angle "
            f"{given.launch_angle_deg:g} deg, azimuth {given.launch_azimuth_deg:g} deg, thrust "
            f"misalignment {given.thrust_misalignment_deg:g} deg, parachute Cd "
            f"{given.parachute_cd_percent:g} %, main deployment {given.main_deploy_m:g} m, "
            f"drogue delay {given.drogue_delay_s:g} s; docs/whole-flight.md)"
        )
    if plan.failure_modes is None:
        fm = FailureModes()
        out.append(
            "failure_modes not given: assumed probabilities main_fails "
            f"{fm.main_fails:g}, drogue_fails {fm.drogue_fails:g}, no_recovery "
            f"{fm.no_recovery:g} (not measured rates: set them for your club's record)"
        )
    return out


def run(plan: Plan, motors: MotorLookup | None = None) -> WholeFlightRun:
    """Every sample's whole flight of ``plan`` (which must fly an ascent and have a wind)."""
    s = setup(plan, load_motor(plan, motors))
    profile = wind_profile_from_plan(plan)
    body = descent_body_from_plan(plan)
    # With ensemble members the randomness sigmas are the residual ones (docs/ensembles.md).
    draws = sample_errors_from_plan(plan)
    dispersion, given = dispersion_of(plan)
    deploy = plan.flight.main_deploy_m_agl if plan.rocket.main is not None else None
    r = plan.rocket
    cd = r.drag_curve[0][1] if r.drag_curve is not None else r.drag_coefficient
    deploy_density = None
    if deploy is not None:
        deploy_density = float(s.atmosphere.density(plan.site.elevation_m + deploy))
    inputs = WholeFlightInputs(
        body=body,
        main_deploy_m_agl=deploy,
        profile=profile,
        errors=draws.drawn,
        layer_m=plan.simulation.layer_m,
        dispersion=dispersion,
        probabilities=probabilities_of(plan),
        body_drag_area_m2=cd * np.pi * r.body_diameter_m**2 / 4.0,
        deploy_density_kgm3=deploy_density,
        model=s.model,
    )
    rng = np.random.default_rng(plan.simulation.seed)
    try:
        flight = fly_whole(
            s.vehicle,
            s.launch,
            s.atmosphere,
            inputs,
            plan.simulation.samples,
            rng,
            member_profiles=draws.member_profiles,
            member_weights=draws.member_weights,
        )
    except ModelInputError as exc:
        raise _fly_error(exc) from exc
    warnings = list(s.warnings) + _dispersion_warnings(plan, given)
    given_apogee = plan.flight.apogee_m_agl
    flown = float(flight.nominal_ascent.apogee_m_agl[0])
    if given_apogee is not None and abs(flown - given_apogee) > APOGEE_WARN_FRACTION * given_apogee:
        warnings.append(
            f"the flown apogee {flown:,.0f} m AGL differs from flight.apogee_m_agl "
            f"{given_apogee:,.0f} m by more than {APOGEE_WARN_FRACTION:.0%}: the flown one is "
            "used for the drift; check the motor, mass, drag and geometry"
        )
    if flight.above_grid:
        warnings.append(
            f"{flight.above_grid} of {flight.samples} samples flew above the wind grid "
            "(1.5 x the nominal apogee): the top node's wind is held above it"
        )
    if deploy is not None and float(np.min(flight.ascent.apogee_m_agl)) < deploy:
        warnings.append(
            "some samples' apogee is below flight.main_deploy_m_agl: their main opens at apogee"
        )
    return WholeFlightRun(
        setup=s,
        flight=flight,
        inputs=inputs,
        warnings=tuple(warnings),
        dispersion=given.model_dump(),
        plan_errors=draws.given,
    )
