"""What the paper and the numeric ballistic services share: the motor's figures, the curve's
angles, the physics argument -> plan field table and the safety-code checks (the motor itself
is app.services.motor)."""

from __future__ import annotations

import numpy as np

from app.formats.eng import EngMotor
from app.physics import ballistic as bal
from app.physics.trajectory import TrajectoryResult
from app.schemas.ballistic import MotorFigures, SafetyCode
from app.schemas.plan import Plan
from app.services.convert import apogee_of

DEFAULT_ANGLES_DEG = tuple(float(a) for a in range(61))

PHYSICS_FIELDS = {
    "dry_mass_kg": "rocket.dry_mass_kg",
    "reference_area_m2": "rocket.body_diameter_m",
    "drag_coefficient": "rocket.drag_coefficient",
    "drag_curve": "rocket.drag_curve",
    "rail_length_m": "flight.rail_length_m",
    "azimuth_deg": "flight.launch_azimuth_deg",
    "site_elevation_m": "site.elevation_m",
    "angles_deg": "ballistic.angles_deg",
    "thrust": "motor",
    "thrust_n": "motor.eng",
    "time_s": "motor.eng",
    "propellant_mass_kg": "motor.eng",
    "flight": "flight",
    # app.physics.ballistic's argument names
    "burnout_velocity_ms": "flight.burnout_velocity_ms",
    "time_to_apogee_s": "flight.time_to_apogee_s",
    "apogee_m": "flight.apogee_m_agl",
    "expected_apogee_m": "flight.apogee_m_agl",
    "max_altitude_m": "flight.apogee_m_agl",
    "angle_deg": "flight.launch_angle_deg",
    "rail_exit_speed_ms": "flight.rail_exit_velocity_ms",
    "surface_wind_ms": "flight.surface_wind_ms",
    "distance_m": "site.distance_to_nearest_dwelling_m",
}


def curve_angles(plan: Plan) -> list[float]:
    """The angles of the range-vs-angle curve: the plan's, else 0 to 60 deg."""
    if plan.ballistic is not None and plan.ballistic.angles_deg is not None:
        return [float(a) for a in plan.ballistic.angles_deg]
    return list(DEFAULT_ANGLES_DEG)


def method_of(plan: Plan) -> str:
    """docs/api.md: the plan's ``ballistic.method``; default numeric with a motor, paper without."""
    if plan.ballistic is not None and plan.ballistic.method is not None:
        return plan.ballistic.method
    return "numeric" if plan.motor is not None else "paper"


def motor_figures(motor: EngMotor) -> MotorFigures:
    return MotorFigures(
        designation=motor.designation,
        manufacturer=motor.manufacturer,
        diameter_mm=motor.diameter_mm,
        length_mm=motor.length_mm,
        delays=motor.delays,
        propellant_kg=motor.propellant_kg,
        total_kg=motor.total_kg,
        total_impulse_ns=motor.total_impulse_ns,
        burn_time_s=motor.burn_time_s,
        average_thrust_n=motor.average_thrust_n,
        max_thrust_n=motor.max_thrust_n,
        impulse_class=motor.impulse_class,
        points=len(motor.time_s),
    )


def index_of(result: TrajectoryResult, angle: float) -> int:
    """The flight of ``result`` nearest this launch angle."""
    return int(np.argmin(np.abs(result.angle_deg - angle)))


def launch_angle_given(plan: Plan) -> bool:
    """Whether the plan says its launch angle (else the schema's default, vertical, is used)."""
    return plan.flight.launch_angle_deg is not None


def safety_codes(
    plan: Plan, max_altitude_m: float, nearest_dwelling_m: float | None
) -> list[SafetyCode]:
    f = plan.flight
    given_angle = f.launch_angle_deg if launch_angle_given(plan) else None
    checks = [
        bal.nar_site_size(apogee_of(plan), plan.site.min_dimension_m),
        bal.faa_101_25g(max_altitude_m, nearest_dwelling_m),
        bal.surface_wind_limit(f.surface_wind_ms),
        bal.launcher_angle_limit(given_angle),
    ]
    return [
        SafetyCode(
            code=c.code,
            rule=c.rule,
            required_m=c.required_m,
            required=c.required,
            compared=c.value,
            unit=c.unit,
            met=c.met,
            checked=c.met is not None,
            message=c.message,
        )
        for c in checks
    ]
