"""The drift answer: the JSON a drift run gives, built from its physics (docs/api.md "drift").

:func:`build_answer` turns a :class:`~app.physics.drift.DriftResult` (the mean path and every
sample's landing), the wind used and the ellipses into the :class:`DriftAnswer`; the
whole-flight parts (:func:`flight_out`, :func:`failure_mode_out`) and the members' part
(:func:`members_answer`) are added by :mod:`app.services.drift`, which runs the physics.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from pydantic import TypeAdapter

from app import MODEL_VERSION as APP_MODEL_VERSION
from app.physics.drift import (
    DriftResult,
    ErrorModel,
    RangeBearingStats,
    bearing_deg,
    layer_sigmas,
)
from app.physics.ellipses import (
    Ellipse,
    Scatter,
    fraction_inside,
    sigma_coverage,
    standard_ellipses,
)
from app.physics.flight import Landing as FlightLanding
from app.physics.flight import Mode
from app.physics.layers import Layers
from app.physics.members import MemberStats
from app.physics.wind import WindProfile
from app.schemas.drift import (
    AscentTrackOut,
    Descent,
    DriftAnswer,
    DriftInputs,
    EllipseOut,
    FailureModeOut,
    FlightOut,
    FromApogee,
    Landing,
    MemberOut,
    Point,
    ProfileLayer,
    Spread,
    WindLevelSI,
    WindUsed,
)
from app.schemas.plan import Plan
from app.services.convert import k_residual
from app.services.flight import WholeFlightRun
from app.units import ALTITUDE_TO_M, FT

FloatArray = npt.NDArray[np.float64]
MODEL_VERSION = f"rso-drift/1 ({APP_MODEL_VERSION})"
TOUCHDOWN_ENERGY_NOTE_J = 75.0
WIND_NOTE_PREFIX = "wind data: "
# One validation in pydantic-core for all rows: much faster than a model per row.
_PROFILE = TypeAdapter(list[ProfileLayer])
_WIND_USED = TypeAdapter(list[WindUsed])
# Centimetres are far below the model's accuracy and keep the JSON small.
POINT_DECIMALS = 2
# The nominal ascent track in the answer: at most this many points (for the plot).
TRACK_POINTS = 400


def layer_means(
    landing: FlightLanding, layers: Layers, site_elevation_m: float, layer_m: float
) -> tuple[FloatArray, FloatArray]:
    """The Monte Carlo mean position at each mean-path layer's bottom, as per-layer steps
    (the first from the origin): the mean landing minus the mean drift still to come below
    that bottom (the fixed layers' cumulative means, interpolated at the bottoms)."""
    m = landing.layer_mean_east_m.size
    boundaries = layer_m * np.arange(m + 1, dtype=np.float64)
    below_e = np.concatenate(([0.0], np.cumsum(landing.layer_mean_east_m)))
    below_n = np.concatenate(([0.0], np.cumsum(landing.layer_mean_north_m)))
    bottoms = layers.bottom_m_amsl - site_elevation_m
    mean_e, mean_n = float(np.mean(landing.east_m)), float(np.mean(landing.north_m))
    at_e = mean_e - np.interp(bottoms, boundaries, below_e)
    at_n = mean_n - np.interp(bottoms, boundaries, below_n)
    return np.diff(at_e, prepend=0.0), np.diff(at_n, prepend=0.0)


def _rounded_points(east: FloatArray, north: FloatArray) -> list[tuple[float, float]]:
    return list(
        zip(
            np.round(east, POINT_DECIMALS).tolist(),
            np.round(north, POINT_DECIMALS).tolist(),
            strict=True,
        )
    )


def flight_out(whole: WholeFlightRun) -> FlightOut:
    wf = whole.flight
    a, nominal = wf.ascent, wf.nominal_ascent
    points = np.vstack((a.apogee_east_m, a.apogee_north_m))
    covariance = np.cov(points) if a.samples > 1 else np.zeros((2, 2))
    track = nominal.track
    assert track is not None
    step = max(1, int(np.ceil(track.time_s.size / TRACK_POINTS)))
    keep = np.unique(np.append(np.arange(0, track.time_s.size, step), track.time_s.size - 1))
    return FlightOut(
        model=whole.setup.model,
        apogee_m_agl=Spread(
            mean=float(np.mean(a.apogee_m_agl)),
            sd=float(np.std(a.apogee_m_agl, ddof=1)) if a.samples > 1 else 0.0,
        ),
        apogee_point=Point(
            east_m=float(np.mean(a.apogee_east_m)), north_m=float(np.mean(a.apogee_north_m))
        ),
        apogee_covariance_m2=covariance.tolist(),
        nominal_apogee_m_agl=float(nominal.apogee_m_agl[0]),
        nominal_apogee_point=Point(
            east_m=float(nominal.apogee_east_m[0]), north_m=float(nominal.apogee_north_m[0])
        ),
        nominal_apogee_velocity_ms=Point(
            east_m=float(nominal.apogee_velocity_east_ms[0]),
            north_m=float(nominal.apogee_velocity_north_ms[0]),
        ),
        time_to_apogee_s=float(nominal.apogee_time_s[0]),
        rail_exit_speed_ms=float(nominal.rail_exit_speed_ms[0]),
        burnout_time_s=float(nominal.burnout_time_s[0]),
        max_mach=float(nominal.max_mach[0]),
        static_margin_liftoff_cal=float(nominal.static_margin_liftoff_cal),
        static_margin_burnout_cal=float(nominal.static_margin_burnout_cal),
        weathercock_deg=float(nominal.weathercock_deg[0]),
        apogee_points=_rounded_points(a.apogee_east_m, a.apogee_north_m),
        track=AscentTrackOut(
            time_s=np.round(track.time_s[keep], 3).tolist(),
            east_m=np.round(track.east_m[keep], POINT_DECIMALS).tolist(),
            north_m=np.round(track.north_m[keep], POINT_DECIMALS).tolist(),
            up_m_agl=np.round(track.up_m_agl[keep], POINT_DECIMALS).tolist(),
        ),
        dispersion=dict(whole.dispersion),
    )


def failure_mode_out(whole: WholeFlightRun, mode: Mode) -> FailureModeOut:
    landing = whole.flight.landings[mode]
    east, north = landing.east_m, landing.north_m
    scatter = Scatter.of(east, north)
    speed = float(np.mean(landing.impact_speed_ms))
    mass = whole.setup.vehicle.dry_mass_kg
    return FailureModeOut(
        mode=mode,
        probability=whole.flight.probabilities[mode],
        samples=int(east.size),
        mean_landing=landing_out(scatter.mean_east_m, scatter.mean_north_m),
        ellipses=[_ellipse_out(e, inside) for e, inside in standard_ellipses(east, north)],
        max_distance_m=float(np.max(np.hypot(east, north))),
        impact_speed_ms=speed,
        impact_speed_max_ms=float(np.max(landing.impact_speed_ms)),
        impact_energy_j=0.5 * mass * speed**2,
    )


def landing_out(east: float, north: float) -> Landing:
    return Landing(
        east_m=east,
        north_m=north,
        range_m=float(np.hypot(east, north)),
        bearing_deg=float(bearing_deg(east, north)),
    )


def _from_apogee(result: DriftResult) -> FromApogee:
    s = RangeBearingStats.of(result.samples.east_m, result.samples.north_m)
    return FromApogee(
        mean_range_m=s.mean_range_m,
        range_sd_m=s.range_sd_m,
        min_range_m=s.min_range_m,
        max_range_m=s.max_range_m,
        mean_minus_3sd_range_m=s.mean_range_m - 3 * s.range_sd_m,
        mean_plus_3sd_range_m=s.mean_range_m + 3 * s.range_sd_m,
        mean_bearing_deg=s.mean_bearing_deg,
        bearing_sd_deg=s.bearing_sd_deg,
        min_bearing_deg=s.min_bearing_deg,
        max_bearing_deg=s.max_bearing_deg,
        mean_minus_3sd_bearing_deg=(s.mean_bearing_deg - 3 * s.bearing_sd_deg) % 360.0,
        mean_plus_3sd_bearing_deg=(s.mean_bearing_deg + 3 * s.bearing_sd_deg) % 360.0,
    )


def _ellipse_out(ellipse: Ellipse, inside: float) -> EllipseOut:
    coverage = sigma_coverage(ellipse.level) if ellipse.kind == "sigma" else float(ellipse.level)
    return EllipseOut(
        kind=ellipse.kind,
        level=ellipse.level,
        scale=ellipse.scale,
        gaussian_coverage=coverage,
        center_east_m=ellipse.center_east_m,
        center_north_m=ellipse.center_north_m,
        semi_major_m=ellipse.semi_major_m,
        semi_minor_m=ellipse.semi_minor_m,
        major_axis_bearing_deg=ellipse.major_axis_bearing_deg,
        fraction_inside=inside,
    )


def _sources(result: DriftResult) -> list[str]:
    wind = result.path.wind
    return [
        "extended" if e else "held" if h else "interpolated"
        for e, h in zip(wind.extended.tolist(), wind.held.tolist(), strict=True)
    ]


def _descent(result: DriftResult, sources: list[str], mass_kg: float) -> Descent:
    path, layers, flight = result.path, result.path.layers, result.flight
    oe, on = flight.apogee_offset_east_m, flight.apogee_offset_north_m
    mc_east = np.cumsum(result.samples.layer_mean_east_m) + oe
    mc_north = np.cumsum(result.samples.layer_mean_north_m) + on
    columns = zip(
        layers.mid_m_amsl.tolist(),
        layers.top_m_amsl.tolist(),
        layers.bottom_m_amsl.tolist(),
        path.time_s.tolist(),
        path.layer_time_s.tolist(),
        path.speed_ms.tolist(),
        path.density_kgm3.tolist(),
        layers.under_main.tolist(),
        path.wind.speed_ms.tolist(),
        path.wind.direction_from_deg.tolist(),
        sources,
        path.wind.variable.tolist(),
        (path.drift_east_m + oe).tolist(),
        (path.drift_north_m + on).tolist(),
        mc_east.tolist(),
        mc_north.tolist(),
        strict=True,
    )
    names = list(ProfileLayer.model_fields)
    profile = _PROFILE.validate_python([dict(zip(names, row, strict=True)) for row in columns])
    v = path.touchdown_speed_ms
    return Descent(
        time_s=path.descent_time_s,
        touchdown_speed_ms=v,
        touchdown_energy_j=0.5 * mass_kg * v**2,
        profile=profile,
    )


def _wind_used(result: DriftResult, errors: ErrorModel, sources: list[str]) -> list[WindUsed]:
    sigma_speed, sigma_dir = layer_sigmas(result.path, errors)
    wind = result.path.wind
    rows = zip(
        wind.altitude_m_amsl.tolist(),
        wind.speed_ms.tolist(),
        wind.direction_from_deg.tolist(),
        wind.variable.tolist(),
        sources,
        sigma_speed.tolist(),
        np.degrees(sigma_dir).tolist(),
        strict=True,
    )
    names = list(WindUsed.model_fields)
    return _WIND_USED.validate_python([dict(zip(names, row, strict=True)) for row in rows])


def _warnings(
    plan: Plan, result: DriftResult, profile: WindProfile, errors: ErrorModel, energy_j: float
) -> list[str]:
    """What the RSO must know about how this answer was made (docs/model.md sections 4, 6, 7)."""
    out: list[str] = []
    wind, layers = result.path.wind, result.path.layers
    top_ft = profile.top_m_amsl / FT
    apogee_ft = result.flight.apogee_m_amsl / FT
    n = layers.count
    extended = int(np.count_nonzero(wind.extended))
    if extended:
        out.append(
            f"site + apogee is {apogee_ft:,.0f} ft AMSL, above the wind data top "
            f"({top_ft:,.0f} ft AMSL): {extended} of {n} layers use the extension above it "
            f"(heading held at the top level's, speed on the line through the two highest "
            f"levels to a peak at {profile.extension.peak_altitude_m_amsl / FT:,.0f} ft, zero "
            f"at {profile.extension.zero_altitude_m_amsl / FT:,.0f} ft; docs/model.md section 4)"
        )
    above_held = int(np.count_nonzero(wind.held & (wind.altitude_m_amsl > profile.top_m_amsl)))
    if above_held:
        why = (
            "the extension is disabled"
            if not profile.extension.enabled
            else ("the data reach above the extension's zero altitude")
        )
        out.append(
            f"site + apogee is {apogee_ft:,.0f} ft AMSL, above the wind data top "
            f"({top_ft:,.0f} ft AMSL): {above_held} of {n} layers hold the top level's wind "
            f"({why})"
        )
    below_held = int(np.count_nonzero(wind.held & (wind.altitude_m_amsl < profile.bottom_m_amsl)))
    if below_held:
        out.append(
            f"the lowest wind level is {profile.bottom_m_amsl / FT:,.0f} ft AMSL, above the "
            f"ground at {result.flight.site_elevation_m / FT:,.0f} ft AMSL: {below_held} of {n} "
            f"layers hold its wind (give a surface level)"
        )
    if energy_j > TOUCHDOWN_ENERGY_NOTE_J:
        out.append(
            f"touchdown at {result.path.touchdown_speed_ms:.1f} m/s: kinetic energy "
            f"{energy_j:,.0f} J is above {TOUCHDOWN_ENERGY_NOTE_J:.0f} J (safety note: about "
            f"20 J can fracture a skull)"
        )
    if plan.rocket.main is not None and not np.any(layers.under_main):
        out.append("flight.main_deploy_m_agl is 0: the main never opens before touchdown")
    if plan.rocket.main is None and plan.flight.main_deploy_m_agl is not None:
        out.append("flight.main_deploy_m_agl is not used: the rocket has no main parachute")
    if errors.kind == "layer":
        out.append(
            "error model 'layer' (the 2006 spreadsheet's): errors independent from layer to "
            "layer make the scatter shrink with the square root of the layer thickness, so "
            "its ellipses and green zone are overconfident; 'correlated' is the safer model"
        )
    if errors.k_random == 0 and errors.k_variability == 0:
        out.append("k_random and k_variability are 0: every sample is the mean path")
    # What the wind parser assumed or flagged (FB 7799 "199 kt or more", 9900 taken as
    # 5 kt, levels skipped or merged): the RSO sees it with the answer, not only on the form.
    if plan.wind is not None:
        out.extend(f"{WIND_NOTE_PREFIX}{note}" for note in plan.wind.notes)
    return out


def build_answer(
    plan: Plan,
    result: DriftResult,
    profile: WindProfile,
    errors: ErrorModel,
    scatter: Scatter,
    ellipses: list[tuple[Ellipse, float]],
    run_errors: ErrorModel | None = None,
    stats: MemberStats | None = None,
) -> DriftAnswer:
    run_errors = run_errors or errors
    sources = _sources(result)
    descent = _descent(result, sources, plan.rocket.dry_mass_kg)
    east, north = result.landing_east_m, result.landing_north_m
    # One list of (east, north) tuples, built without an intermediate list of lists.
    points = list(
        zip(
            np.round(east, POINT_DECIMALS).tolist(),
            np.round(north, POINT_DECIMALS).tolist(),
            strict=True,
        )
    )
    flight = result.flight
    path = result.path
    return DriftAnswer(
        model_version=MODEL_VERSION,
        samples=result.samples.count,
        seed=plan.simulation.seed,
        landing_points=points,
        mean_landing=landing_out(scatter.mean_east_m, scatter.mean_north_m),
        mean_path_landing=landing_out(
            path.landing_east_m + flight.apogee_offset_east_m,
            path.landing_north_m + flight.apogee_offset_north_m,
        ),
        sub_apogee=Point(east_m=flight.apogee_offset_east_m, north_m=flight.apogee_offset_north_m),
        from_apogee=_from_apogee(result),
        covariance_m2=scatter.covariance_m2.tolist(),
        ellipses=[_ellipse_out(e, inside) for e, inside in ellipses],
        descent=descent,
        wind_profile=_wind_used(result, run_errors, sources),
        inputs=DriftInputs(
            error_model=errors.kind,
            correlation_length_m=errors.correlation_length_m,
            k_random=errors.k_random,
            k_variability=errors.k_variability,
            layer_m=plan.simulation.layer_m,
            layers=path.layers.count,
            site_elevation_m=flight.site_elevation_m,
            apogee_m_amsl=flight.apogee_m_amsl,
            main_deploy_m_agl=flight.main_deploy_m_agl,
            wind_levels=[
                WindLevelSI(
                    altitude_m_amsl=lv.altitude_m_amsl,
                    direction_deg=lv.direction_from_deg,
                    speed_ms=lv.speed_ms,
                    variable=lv.variable,
                )
                for lv in profile.levels
            ],
        ),
        warnings=_warnings(plan, result, profile, errors, descent.touchdown_energy_j)
        + member_warnings(plan, stats, result.flight.apogee_m_amsl),
        **_members_out(plan, result, stats),
    )


def _members_out(plan: Plan, result: DriftResult, stats: MemberStats | None) -> dict[str, Any]:
    """The answer's member keys of a descent run (none without members)."""
    if stats is None or result.members is None:
        return {}
    flight, t = result.flight, result.path.layer_time_s
    return members_answer(
        plan,
        stats,
        result.landing_east_m,
        result.landing_north_m,
        result.members.weights,
        result.members.east_ms @ t + flight.apogee_offset_east_m,
        result.members.north_ms @ t + flight.apogee_offset_north_m,
    )


def members_answer(
    plan: Plan,
    stats: MemberStats,
    east_m: npt.NDArray[np.float64],
    north_m: npt.NDArray[np.float64],
    weights: npt.NDArray[np.float64],
    path_east_m: npt.NDArray[np.float64],
    path_north_m: npt.NDArray[np.float64],
) -> dict[str, Any]:
    """The DriftAnswer's member keys (``members``, ``member_spread_m``, ...) for any run
    whose samples drew members: the landings from the launch site, ``stats`` their
    :func:`~app.physics.members.member_stats`, the normalised ``weights`` and each member's
    no-error landing (``path_*``). The whole flight (app.physics.flight) calls it too."""
    if plan.wind is None or not plan.wind.members:
        return {}
    green = stats.green_without_members(plan.zones.green_probability)
    outside = stats.outside(green)
    members = [
        MemberOut(
            label=member.label,
            group=member.group,
            weight=float(weights[i]),
            share=float(stats.shares[i]),
            samples=int(stats.counts[i]),
            mean_landing=(
                landing_out(float(stats.mean_east_m[i]), float(stats.mean_north_m[i]))
                if stats.counts[i] > 0
                else None
            ),
            mean_path_landing=landing_out(float(path_east_m[i]), float(path_north_m[i])),
            outside_green=bool(outside[i]),
        )
        for i, member in enumerate(plan.wind.members)
    ]
    return {
        "members": members,
        "member_spread_m": stats.member_spread_m,
        "small_scale_spread_m": stats.small_scale_spread_m,
        "green_without_members": _ellipse_out(green, fraction_inside(green, east_m, north_m)),
        "forecast_disagreement": bool(np.any(outside)),
    }


def member_warnings(plan: Plan, stats: MemberStats | None, apogee_m_amsl: float) -> list[str]:
    """The warnings of a run with members: which sigmas, the spreads, the disagreement and
    members that end below the apogee (none without members)."""
    if stats is None or plan.wind is None or not plan.wind.members:
        return []
    members = plan.wind.members
    k = k_residual(plan)
    # Constant for a given plan (no figures): the launch window says it once for the day.
    out = [
        f"{len(members)} wind members: each sample drew one (by weight) and then the "
        f"small-scale errors around it, with the residual sigmas (k_residual {k:g} x "
        f"k_random {plan.simulation.k_random:g} x the paper's 1.33 / 2.0 m/s and 15 deg); "
        "member_spread_m and small_scale_spread_m say which uncertainty is the larger"
    ]
    green = stats.green_without_members(plan.zones.green_probability)
    outside = [m.label for m, o in zip(members, stats.outside(green).tolist(), strict=True) if o]
    if outside:
        shown = ", ".join(outside[:8]) + (
            f" and {len(outside) - 8} more" if len(outside) > 8 else ""
        )
        out.append(
            f"the forecasts disagree: the mean landing of {len(outside)} of {len(members)} "
            f"members ({shown}) lies outside the {100 * plan.zones.green_probability:g}% "
            f"ellipse of the small-scale scatter alone ({green.semi_major_m:,.0f} x "
            f"{green.semi_minor_m:,.0f} m semi-axes): the members' spread, not the "
            f"small-scale errors, makes the green zone; the RSO must look at the members"
        )
    to_m = ALTITUDE_TO_M[plan.wind.altitude_unit]
    apogee = apogee_m_amsl
    short = [m.label for m in members if max(lv.altitude for lv in m.levels) * to_m < apogee]
    if short:
        out.append(
            f"{len(short)} of {len(members)} members end below site + apogee "
            f"({apogee / FT:,.0f} ft AMSL): above their top each uses the extension "
            f"(or holds its top wind) as the control profile does (docs/model.md section 4)"
        )
    return out
