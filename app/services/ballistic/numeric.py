"""The numeric ballistic service (docs/model.md section 8): a point-mass RK4 trajectory
with drag, the motor's thrust curve, the rail and the plan's wind, at every angle of the
range-vs-angle curve in one vectorised integration, then one more integration with both
steps halved (:class:`HalfStepBatch`: the step check, the weathercocked angle and the
angles refining the inverse answer) and the limits over every rail azimuth."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from app.errors import PlanError
from app.formats.eng import EngMotor
from app.physics import ballistic as bal
from app.physics.trajectory import (
    DEFAULT_COAST_STEP_S,
    DEFAULT_STEP_S,
    Airframe,
    FloatArray,
    Launch,
    ThrustCurve,
    TrajectoryResult,
    WindTable,
    simulate,
)
from app.physics.wind import WindProfile
from app.schemas.ballistic import BallisticAnswer, ImpactPoint, PaperEstimate, RangePoint
from app.schemas.plan import Plan
from app.services.ballistic.azimuths import AZIMUTH_STEP_DEG, REFINE_ANGLES, azimuth_limits
from app.services.ballistic.common import (
    curve_angles,
    index_of,
    motor_figures,
    safety_codes,
)
from app.services.convert import apogee_of, atmosphere_from_plan, wind_profile_from_plan
from app.services.motor import MotorLookup, load_motor
from app.units import FT

MIN_THRUST_TO_WEIGHT = 1.0
ADVISED_THRUST_TO_WEIGHT = 5.0
WIND_TABLE_STEP_M = 25.0

LABEL_NUMERIC = (
    "numeric point-mass trajectory (docs/model.md section 8; RK4, drag, thrust curve, rail)"
)


def wind_table(profile: WindProfile, site_elevation_m: float) -> WindTable:
    """The plan's wind (docs/model.md section 4) on a 25 m grid plus its own levels."""
    ext = profile.extension
    top = max(profile.top_m_amsl, ext.zero_altitude_m_amsl) + 1_000.0
    bottom = min(profile.bottom_m_amsl, site_elevation_m) - 100.0
    levels = [lv.altitude_m_amsl for lv in profile.levels]
    grid = np.unique(np.concatenate((np.arange(bottom, top, WIND_TABLE_STEP_M), levels, [top])))
    at = profile.at(grid)
    return WindTable(grid, at.east_ms, at.north_ms)


def wind_data_warnings(
    profile: WindProfile, site_elevation_m: float, highest_m_amsl: float
) -> list[str]:
    """Where the trajectories fly through winds the data do not give (docs/model.md section 4)."""
    out = []
    top, ext = profile.top_m_amsl, profile.extension
    if highest_m_amsl > top:
        how = (
            f"the extension's (heading held, speed to a peak at "
            f"{ext.peak_altitude_m_amsl / FT:,.0f} ft, zero at {ext.zero_altitude_m_amsl / FT:,.0f}"
            " ft)"
            if ext.enabled and top < ext.zero_altitude_m_amsl
            else "the top level's, held"
        )
        out.append(
            f"the trajectories reach {highest_m_amsl / FT:,.0f} ft AMSL, above the wind data "
            f"top ({top / FT:,.0f} ft AMSL): the winds above it are {how}"
        )
    if profile.bottom_m_amsl > site_elevation_m:
        out.append(
            f"the lowest wind level is {profile.bottom_m_amsl / FT:,.0f} ft AMSL, above the "
            f"ground at {site_elevation_m / FT:,.0f} ft AMSL: its wind is held below it (give "
            "a surface level)"
        )
    return out


@dataclass(frozen=True)
class NumericSetup:
    """The plan's rocket ready to fly: its curve (``main``: the curve's angles, the
    flight's and vertical, sorted) and ``fly(angles, **steps)`` for more flights."""

    main: TrajectoryResult
    thrust_to_weight: float
    motor: EngMotor
    fly: Callable[..., TrajectoryResult]
    profile: WindProfile | None


def numeric_setup(plan: Plan, motors: MotorLookup | None, warnings: list[str]) -> NumericSetup:
    motor = load_motor(plan, motors)
    rocket, flight = plan.rocket, plan.flight
    atmosphere = atmosphere_from_plan(plan)
    liftoff_kg = rocket.dry_mass_kg + motor.propellant_kg
    thrust_to_weight = motor.average_thrust_n / (liftoff_kg * atmosphere.g_ms2)
    if thrust_to_weight < MIN_THRUST_TO_WEIGHT:
        raise PlanError.single(
            "motor",
            f"cannot lift off the rail: thrust-to-weight {thrust_to_weight:.2f} (average "
            f"thrust {motor.average_thrust_n:.0f} N of {motor.designation} against a liftoff "
            f"weight of {liftoff_kg * atmosphere.g_ms2:.0f} N, rocket.dry_mass_kg + propellant)",
        )
    if thrust_to_weight < ADVISED_THRUST_TO_WEIGHT:
        warnings.append(
            f"thrust-to-weight {thrust_to_weight:.1f} is below 5, the usual minimum: the "
            "rocket leaves the rail slowly and weathercocks strongly"
        )
    if flight.rail_length_m is None:
        raise PlanError.single(
            "flight.rail_length_m",
            "needed by the numeric method (the rail guides the rocket until it is fast "
            "enough to fly straight; without it the rail-exit speed is meaningless)",
        )
    mach: FloatArray | None = None
    cd: FloatArray | None = None
    if rocket.drag_curve is not None:
        mach = np.array([m for m, _ in rocket.drag_curve])
        cd = np.array([c for _, c in rocket.drag_curve])
    # A ModelInputError here or in fly() becomes a PlanError in run(), with PHYSICS_FIELDS.
    airframe = Airframe(
        rocket.dry_mass_kg,
        np.pi * rocket.body_diameter_m**2 / 4.0,
        rocket.drag_coefficient,
        mach,
        cd,
    )
    thrust = ThrustCurve(np.array(motor.time_s), np.array(motor.thrust_n), motor.propellant_kg)
    launch = Launch(flight.rail_length_m, flight.launch_azimuth_deg, plan.site.elevation_m)
    profile = wind_profile_from_plan(plan) if plan.wind is not None else None
    wind = wind_table(profile, plan.site.elevation_m) if profile is not None else None

    def fly(angles: Sequence[float], **steps: float) -> TrajectoryResult:
        return simulate(
            angles,
            airframe,
            thrust=thrust,
            launch=launch,
            atmosphere=atmosphere,
            wind=wind,
            **steps,
        )

    # 0 deg always flies: the inverse answer needs the curve from vertical.
    angles = sorted(set(curve_angles(plan)) | {flight.launch_angle_or_vertical_deg, 0.0})
    return NumericSetup(fly(angles), thrust_to_weight, motor, fly, profile)


@dataclass(frozen=True)
class RefineCurve:
    """Flights at the angles refining the inverse answer's bracket (half steps)."""

    angle_deg: FloatArray
    range_m: FloatArray
    rail_exit_speed_ms: FloatArray


@dataclass(frozen=True)
class HalfStepBatch:
    """The one more integration, both RK4 steps halved, by name.

    Its flights go through one vectorised call (one integration for all), but the answers
    read them here by what they are, never by their place in the batch: the flight's own
    angle (the step check: where it lands with half steps), the weathercocked angle (when
    the plan gives a surface wind) and the angles refining the inverse answer's bracket
    (when the plan has a nearest dwelling inside the curve).
    """

    impact_east_m: float
    impact_north_m: float
    weathercock_range_m: float | None
    refine: RefineCurve | None

    @classmethod
    def fly(
        cls,
        fly: Callable[..., TrajectoryResult],
        angle_deg: float,
        weathercock_deg: float | None,
        bracket_deg: Sequence[float],
    ) -> HalfStepBatch:
        """Fly the batch: ``angle_deg`` (the flight's), ``weathercock_deg`` and the
        ``bracket_deg`` angles, with ``step_s`` and ``coast_step_s`` halved."""
        weathercock = [] if weathercock_deg is None else [weathercock_deg]
        result = fly(
            [angle_deg, *weathercock, *bracket_deg],
            step_s=DEFAULT_STEP_S / 2,
            coast_step_s=DEFAULT_COAST_STEP_S / 2,
        )
        first = 1 + len(weathercock)
        refine = (
            RefineCurve(
                result.angle_deg[first:],
                result.range_m[first:],
                result.rail_exit_speed_ms[first:],
            )
            if len(bracket_deg)
            else None
        )
        return cls(
            impact_east_m=float(result.impact_east_m[0]),
            impact_north_m=float(result.impact_north_m[0]),
            weathercock_range_m=None if weathercock_deg is None else float(result.range_m[1]),
            refine=refine,
        )


def _bracket(
    main: TrajectoryResult, dwelling: float | None
) -> tuple[bal.AngleLimit | None, list[float]]:
    """The inverse answer on the curve flown (every angle, sorted, from 0) and the angles
    that refine it: REFINE_ANGLES across the bracket where the range passes the dwelling."""
    if dwelling is None:
        return None, []
    limit = bal.max_angle_from_curve(main.angle_deg, main.range_m, dwelling)
    if not (limit.bounded and limit.feasible):
        return limit, []
    lo = float(main.angle_deg[main.angle_deg <= limit.angle_deg].max())
    hi = float(main.angle_deg[main.angle_deg > limit.angle_deg].min())
    return limit, list(np.linspace(lo, hi, REFINE_ANGLES))


def _numeric_limits(
    limit: bal.AngleLimit,
    refine: RefineCurve | None,
    main: TrajectoryResult,
    dwelling: float,
    warnings: list[str],
) -> tuple[float, float | None]:
    """The largest launch angle within the dwelling's distance and its surface wind."""
    if not limit.feasible:
        warnings.append(
            f"even a vertical launch lands {float(main.range_m[0]):.0f} m away, "
            f"beyond the nearest dwelling at {dwelling:.0f} m: no launch angle is within it"
        )
        return 0.0, 0.0
    if not limit.bounded or refine is None:
        warnings.append(
            f"the range stays within {dwelling:.0f} m at every angle of the curve up to "
            f"{limit.angle_deg:g} deg: the limits given are lower bounds"
        )
        v_rail = float(main.rail_exit_speed_ms[-1])
        return limit.angle_deg, bal.wind_for_angle_ms(limit.angle_deg, v_rail)
    fine = bal.max_angle_from_curve(refine.angle_deg, refine.range_m, dwelling)
    v_rail = float(np.interp(fine.angle_deg, refine.angle_deg, refine.rail_exit_speed_ms))
    return fine.angle_deg, bal.wind_for_angle_ms(fine.angle_deg, v_rail)


def _largest_range(main: TrajectoryResult, warnings: list[str]) -> tuple[float, float]:
    """The largest range of every angle flown (the curve's, the flight's and vertical) and
    its angle, so the red zone is never smaller than the blue one when the flight's angle is
    off the curve."""
    peak = int(np.argmax(main.range_m))
    max_range = float(main.range_m[peak])
    max_range_angle = float(main.angle_deg[peak])
    if peak == main.angle_deg.size - 1 and max_range_angle < 90.0:
        warnings.append(
            f"the range still grows at the largest angle flown ({max_range_angle:g} deg): "
            "max_range_m (the red zone) and half_max_range_m (amber) may be larger than given; "
            "extend ballistic.angles_deg past the curve's peak"
        )
    return max_range, max_range_angle


def _methods(plan: Plan) -> dict[str, str]:
    """How each figure of the numeric answer was found (the answer's ``methods``)."""
    label = LABEL_NUMERIC + (", with the plan's wind" if plan.wind is not None else ", still air")
    methods = {
        key: label
        for key in (
            "expected_range_m",
            "range_vs_angle",
            "apogee_m_agl",
            "time_to_apogee_s",
            "burnout_velocity_ms",
            "rail_exit_velocity_ms",
            "max_mach",
            "flight_time_s",
            "impact",
        )
    }
    methods["max_range_m"] = "numeric: the largest range of the angles flown (curve, flight's, 0)"
    methods["half_max_range_m"] = "half of max_range_m (numeric)"
    return methods


def _flight_warnings(plan: Plan, num: NumericSetup, i: int, warnings: list[str]) -> None:
    """What the flight at the plan's angle says about its own inputs."""
    main = num.main
    if not np.isfinite(main.burnout_speed_ms[i]):
        warnings.append(
            "the rocket hits the ground before its motor burns out at this launch angle: "
            "burnout_velocity_ms is null"
        )
    planned = apogee_of(plan)
    if num.profile is not None:
        highest = plan.site.elevation_m + float(main.apogee_m_agl.max())
        warnings.extend(wind_data_warnings(num.profile, plan.site.elevation_m, highest))
    apogee = float(main.apogee_m_agl[i])
    if abs(apogee - planned) > 0.2 * planned:
        warnings.append(
            f"the numeric apogee {apogee:.0f} m differs from flight.apogee_m_agl "
            f"{planned:.0f} m by more than 20 %: check the motor, mass and drag"
        )
    if plan.rocket.drag_curve is not None:
        top_mach = plan.rocket.drag_curve[-1][0]
        if float(main.max_mach.max()) > top_mach:
            warnings.append(
                f"Mach {float(main.max_mach.max()):.2f} is beyond the drag curve's last point "
                f"(Mach {top_mach:g}): Cd held at its last value there"
            )


def run_numeric(
    plan: Plan,
    motors: MotorLookup | None,
    dwelling: float | None,
    paper: PaperEstimate,
    warnings: list[str],
) -> BallisticAnswer:
    """The numeric answer (``run`` wraps it: PlanError for a bad input)."""
    f = plan.flight
    num = numeric_setup(plan, motors, warnings)
    main = num.main
    theta = f.launch_angle_or_vertical_deg
    i = index_of(main, theta)
    angles = curve_angles(plan)
    curve_ranges = main.range_m[[index_of(main, a) for a in angles]]
    max_range, max_range_angle = _largest_range(main, warnings)
    v_rail = float(main.rail_exit_speed_ms[i])
    methods = _methods(plan)

    wc_angle = None
    if f.surface_wind_ms is not None:
        wc_angle = bal.weathercock_angle_deg(f.surface_wind_ms, v_rail)
        methods["weathercock_angle_deg"] = "atan(w / v_rail), v_rail from the numeric trajectory"
        methods["weathercock_range_m"] = "numeric, the rail set at the weathercock angle" + (
            " (the plan's wind also turns the simulated rocket, so part of the "
            "weathercocking is counted twice)"
            if plan.wind is not None
            else ""
        )
    limit, bracket = _bracket(main, dwelling)
    half = HalfStepBatch.fly(num.fly, theta, wc_angle, bracket)

    max_angle = max_wind = None
    azimuths = None
    if limit is not None and dwelling is not None:
        max_angle, max_wind = _numeric_limits(limit, half.refine, main, dwelling, warnings)
        methods["max_launch_angle_deg"] = "inverse of the numeric range-vs-angle curve"
        methods["max_surface_wind_ms"] = "v_rail tan(theta_max), v_rail numeric at theta_max"
        azimuths = azimuth_limits(plan, num.fly, main, num.profile, dwelling, warnings)
        if azimuths is not None:
            methods["azimuth_limits"] = (
                f"the inverse answers at every rail azimuth (every {AZIMUTH_STEP_DEG:g} deg, "
                "the rail's and the surface wind's axis), numeric curves in the plan's wind"
            )

    step_error = float(
        np.hypot(
            half.impact_east_m - main.impact_east_m[i], half.impact_north_m - main.impact_north_m[i]
        )
    )
    if step_error > 1e-3 * max(float(main.range_m[i]), 1.0):
        warnings.append(
            f"the impact point moves {step_error:.2f} m when the integration step is halved "
            "(more than 0.1 % of the range)"
        )
    methods["step_error_m"] = "the same flight with both RK4 steps halved"
    _flight_warnings(plan, num, i, warnings)
    max_altitude = max(apogee_of(plan), float(main.apogee_m_agl.max()))
    codes = safety_codes(plan, max_altitude, dwelling)
    methods["safety_codes"] = (
        "NAR: flight.apogee_m_agl; FAA: the greater of flight.apogee_m_agl and the numeric apogee"
    )
    burnout = float(main.burnout_speed_ms[i])
    return BallisticAnswer(
        method="numeric",
        launch_angle_deg=theta,
        launch_azimuth_deg=f.launch_azimuth_deg,
        expected_range_m=float(main.range_m[i]),
        max_range_m=max_range,
        half_max_range_m=0.5 * max_range,
        max_range_angle_deg=max_range_angle,
        range_vs_angle=[
            RangePoint(angle_deg=a, range_m=float(r))
            for a, r in zip(angles, curve_ranges, strict=True)
        ],
        apogee_m_agl=float(main.apogee_m_agl[i]),
        time_to_apogee_s=float(main.time_to_apogee_s[i]),
        burnout_velocity_ms=burnout if np.isfinite(burnout) else None,
        rail_exit_velocity_ms=v_rail,
        max_mach=float(main.max_mach[i]),
        flight_time_s=float(main.flight_time_s[i]),
        impact=ImpactPoint(
            east_m=float(main.impact_east_m[i]), north_m=float(main.impact_north_m[i])
        ),
        step_error_m=step_error,
        weathercock_angle_deg=wc_angle,
        weathercock_range_m=half.weathercock_range_m,
        nearest_dwelling_m=dwelling,
        max_launch_angle_deg=max_angle,
        max_surface_wind_ms=max_wind,
        azimuth_limits=azimuths,
        thrust_to_weight=num.thrust_to_weight,
        motor=motor_figures(num.motor),
        paper=paper,
        safety_codes=codes,
        methods=methods,
        warnings=warnings,
    )
