"""Plan -> physics objects: the one place where user units become SI.

Every function takes the validated :class:`~app.schemas.plan.Plan` and returns a frozen
physics dataclass. A value the physics rejects comes back as a :class:`PlanError` naming the
plan field (``wind.levels.3.speed``, ``rocket.dry_mass_kg``, ...), never as a 500.

Stable entry points (other services import them):

- ``atmosphere_from_plan(plan) -> Atmosphere`` (``site_temperature_c`` sets T0 through
  :meth:`Atmosphere.from_site_temperature` at the site elevation),
- ``descent_body_from_plan(plan) -> DescentBody``,
- ``wind_profile_from_plan(plan) -> WindProfile`` (units ft/m and kt/mph/ms/kmh, ``toward``
  directions turned to ``from`` once; PlanError ``wind`` when the plan has none),
- ``member_profiles_from_plan(plan) -> (profiles, weights | None)``: ``wind.members`` as
  profiles in the block's units, direction and extension (docs/ensembles.md),
- ``flight_from_plan(plan) -> DescentFlight``,
- ``error_model_from_plan(plan) -> ErrorModel`` (the plan's) and ``run_error_model(plan,
  errors) -> ErrorModel`` (the one the samples are drawn with: with members, k_random x
  ``k_residual(plan)``), and both with the members as ``sample_errors_from_plan(plan) ->
  SampleErrors``, shared by the drift and the whole flight,
- ``apogee_of(plan) -> float``: the given (or already flown) apogee AGL, else PlanError,
- ``plan_error(exc, fields)``: a ModelInputError turned into a PlanError with the plan's name;
  ``checked(build, fields, default)``: ``build()`` with that translation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import TypeVar

from app.errors import PlanError
from app.physics.atmosphere import Atmosphere
from app.physics.descent import Chute, DescentBody
from app.physics.drift import ErrorModel
from app.physics.errors import ModelInputError
from app.physics.layers import DescentFlight
from app.physics.wind import WindExtension, WindLevel, WindProfile
from app.schemas.plan import Parachute, Plan, Wind
from app.schemas.plan import WindLevel as PlanWindLevel
from app.units import ALTITUDE_TO_M, SPEED_TO_MS

# Physics argument name -> plan field, per converted object.
ATMOSPHERE_FIELDS = {
    "rho0_kgm3": "atmosphere.rho0_kgm3",
    "t0_k": "atmosphere.t0_k",
    "lapse_k_per_m": "atmosphere.lapse_k_per_m",
    "r_j_per_kgk": "atmosphere.r_j_per_kgk",
    "g_ms2": "atmosphere.g_ms2",
    "tropopause_m": "atmosphere.tropopause_m",
}
BODY_FIELDS = {
    "mass_kg": "rocket.dry_mass_kg",
    "body_diameter_m": "rocket.body_diameter_m",
    "body_length_m": "rocket.body_length_m",
    "fin_area_m2": "rocket.fin_area_m2",
    "drag_area_m2": "rocket",
}
LEVEL_FIELDS = {
    "altitude_m_amsl": "altitude",
    "direction_from_deg": "direction_deg",
    "speed_ms": "speed",
    "sigma_speed_ms": "sigma_speed",
}
EXTENSION_FIELDS = {
    "peak_altitude_m_amsl": "wind.extension.peak_altitude_m",
    "zero_altitude_m_amsl": "wind.extension.zero_altitude_m",
    "peak_speed_ms": "wind.extension.peak_speed_ms",
}
FLIGHT_FIELDS = {
    "site_elevation_m": "site.elevation_m",
    "apogee_m_agl": "flight.apogee_m_agl",
    "main_deploy_m_agl": "flight.main_deploy_m_agl",
    "layer_m": "simulation.layer_m",
}

SIMULATION_FIELDS = {
    "kind": "simulation.error_model",
    "correlation_length_m": "simulation.correlation_length_m",
    "k_random": "simulation.k_random",
    "k_variability": "simulation.k_variability",
    "samples": "simulation.samples",
    **FLIGHT_FIELDS,
}
# With wind.members the randomness sigmas are this times the paper's (times k_random): the
# residual small-scale errors around a member (docs/ensembles.md, "Residual errors").
DEFAULT_K_RESIDUAL = 0.75

T = TypeVar("T")


def plan_error(exc: ModelInputError, fields: Mapping[str, str], default: str = "plan") -> PlanError:
    """The plan field behind a physics argument name (``default`` when none matches)."""
    name = exc.name.split(".")[0]
    return PlanError.single(fields.get(name, fields.get(exc.name, default)), exc.message)


def checked(build: Callable[[], T], fields: Mapping[str, str], default: str = "plan") -> T:
    """``build()``, a ModelInputError it raises turned into a PlanError naming the plan field."""
    try:
        return build()
    except ModelInputError as exc:
        raise plan_error(exc, fields, default) from exc


def atmosphere_from_plan(plan: Plan) -> Atmosphere:
    """The plan's atmosphere in SI; ``site_temperature_c`` sets the sea-level T0."""
    a = plan.atmosphere
    kwargs = {
        "rho0_kgm3": a.rho0_kgm3,
        "lapse_k_per_m": a.lapse_k_per_m,
        "r_j_per_kgk": a.r_j_per_kgk,
        "g_ms2": a.g_ms2,
        "tropopause_m": a.tropopause_m,
    }
    if a.site_temperature_c is not None:
        fields = {**ATMOSPHERE_FIELDS, "t0_k": "atmosphere.site_temperature_c"}
        return checked(
            lambda: Atmosphere.from_site_temperature(
                a.site_temperature_c,  # type: ignore[arg-type]
                plan.site.elevation_m,
                **kwargs,
            ),
            fields,
            "atmosphere",
        )
    return checked(lambda: Atmosphere(t0_k=a.t0_k, **kwargs), ATMOSPHERE_FIELDS, "atmosphere")


def chute_from_parachute(parachute: Parachute, field: str) -> Chute:
    """One parachute of the plan (any of the four ways of docs/api.md) as a physics Chute."""
    fields = {
        "diameter_m": f"{field}.diameter_m",
        "cd": f"{field}.cd",
        "cd_area_m2": f"{field}.cd_area_m2",
        "descent_rate_ms": f"{field}.descent_rate_ms",
    }
    way = parachute.way
    if way == "size":
        assert parachute.diameter_m is not None and parachute.cd is not None
        d, cd = parachute.diameter_m, parachute.cd
        return checked(lambda: Chute.sized(d, cd), fields, field)
    if way == "cd_area":
        area = parachute.cd_area_m2
        return checked(lambda: Chute("drag_area", float(area or 0.0)), fields, field)
    if way == "rate":
        rate = float(parachute.descent_rate_ms or 0.0)
        return checked(lambda: Chute("rate", rate), fields, field)
    sl_rate = float(parachute.sea_level_descent_rate_ms or 0.0)
    sl_fields = {**fields, "descent_rate_ms": f"{field}.sea_level_descent_rate_ms"}
    return checked(lambda: Chute("sea_level_rate", sl_rate), sl_fields, field)


def descent_body_from_plan(plan: Plan) -> DescentBody:
    """The descending rocket: dry mass, body, one fin and its chutes."""
    r = plan.rocket
    drogue = chute_from_parachute(r.drogue, "rocket.drogue") if r.drogue else None
    main = chute_from_parachute(r.main, "rocket.main") if r.main else None
    return checked(
        lambda: DescentBody(
            mass_kg=r.dry_mass_kg,
            body_diameter_m=r.body_diameter_m,
            body_length_m=r.body_length_m,
            fin_area_m2=r.fin_area_m2,
            drogue=drogue,
            main=main,
        ),
        BODY_FIELDS,
        "rocket",
    )


def wind_profile_from_plan(plan: Plan) -> WindProfile:
    """The plan's wind in SI, directions FROM; levels may come in any order."""
    wind = plan.wind
    if wind is None:
        raise PlanError.single("wind", "a wind profile is needed for the drift")
    levels = _levels_si(wind, wind.levels, "wind.levels")
    extension = _extension(wind)
    return checked(lambda: WindProfile.from_levels(levels, extension), {}, "wind.levels")


def member_profiles_from_plan(plan: Plan) -> tuple[list[WindProfile], list[float] | None]:
    """The plan's ``wind.members`` as profiles in SI (the block's units, direction and
    extension) and their weights (None: equal); errors name ``wind.members.<i>...``."""
    wind = plan.wind
    if wind is None or wind.members is None:
        raise PlanError.single("wind.members", "the plan has no members")
    extension = _extension(wind)
    profiles = []
    for i, member in enumerate(wind.members):
        where = f"wind.members.{i}.levels"
        levels = _levels_si(wind, member.levels, where)
        profiles.append(
            checked(lambda lv=levels: WindProfile.from_levels(lv, extension), {}, where)  # type: ignore[misc]
        )
    weights = [m.weight for m in wind.members]
    if all(w is None for w in weights):
        return profiles, None
    return profiles, [float(w or 0.0) for w in weights]


def _levels_si(wind: Wind, plan_levels: list[PlanWindLevel], where: str) -> list[WindLevel]:
    to_m = ALTITUDE_TO_M[wind.altitude_unit]
    to_ms = SPEED_TO_MS[wind.speed_unit]
    levels = []
    seen: dict[float, int] = {}
    for i, level in enumerate(plan_levels):
        direction = level.direction_deg % 360.0
        if wind.direction == "toward":
            direction = (direction + 180.0) % 360.0
        altitude = level.altitude * to_m
        prefix = f"{where}.{i}"
        if altitude in seen:
            raise PlanError.single(
                f"{prefix}.altitude",
                f"{level.altitude:g} is given twice (also level {seen[altitude]})",
            )
        seen[altitude] = i
        sigma = None if level.sigma_speed is None else level.sigma_speed * to_ms
        fields = {k: f"{prefix}.{v}" for k, v in LEVEL_FIELDS.items()}
        try:
            levels.append(
                WindLevel(
                    altitude_m_amsl=altitude,
                    direction_from_deg=direction,
                    speed_ms=level.speed * to_ms,
                    variable=level.variable,
                    sigma_speed_ms=sigma,
                )
            )
        except ModelInputError as exc:
            raise plan_error(exc, fields, prefix) from exc
    return levels


def _extension(wind: Wind) -> WindExtension:
    if wind.extension is None:
        return WindExtension()
    e = wind.extension
    return checked(
        lambda: WindExtension(
            enabled=e.enabled,
            peak_altitude_m_amsl=e.peak_altitude_m,
            peak_speed_ms=e.peak_speed_ms,
            zero_altitude_m_amsl=e.zero_altitude_m,
        ),
        EXTENSION_FIELDS,
        "wind.extension",
    )


def apogee_of(plan: Plan) -> float:
    """The plan's apogee AGL (m): the given one, or the flown one filled in by
    :func:`app.services.flight.with_flown_apogee` (services call it first)."""
    apogee = plan.flight.apogee_m_agl
    if apogee is None:
        raise PlanError.single(
            "flight.apogee_m_agl",
            "needed: give it, or a motor with flight.ascent_model rigid_body or point_mass",
        )
    return apogee


def flight_from_plan(plan: Plan) -> DescentFlight:
    """Apogee, main deployment (None without a main) and the sub-apogee offset."""
    f = plan.flight
    deploy = f.main_deploy_m_agl if plan.rocket.main is not None else None
    return checked(
        lambda: DescentFlight(
            site_elevation_m=plan.site.elevation_m,
            apogee_m_agl=apogee_of(plan),
            main_deploy_m_agl=deploy,
            apogee_offset_east_m=f.apogee_offset_east_m,
            apogee_offset_north_m=f.apogee_offset_north_m,
        ),
        FLIGHT_FIELDS,
        "flight",
    )


def k_residual(plan: Plan) -> float:
    """The residual factor of the randomness sigmas with members (plan's or the default)."""
    given = plan.simulation.k_residual
    return DEFAULT_K_RESIDUAL if given is None else given


def error_model_from_plan(plan: Plan) -> ErrorModel:
    """The plan's ``simulation`` error model (kind, correlation length, k factors)."""
    s = plan.simulation
    return checked(
        lambda: ErrorModel(
            kind=s.error_model,
            correlation_length_m=s.correlation_length_m,
            k_random=s.k_random,
            k_variability=s.k_variability,
        ),
        SIMULATION_FIELDS,
        "simulation",
    )


@dataclass(frozen=True)
class SampleErrors:
    """How a plan's samples differ from the mean path: the error model as the plan gives it
    (``given``, what the answer reports), the one the samples are drawn with (``drawn``:
    with members the randomness sigmas are the residual ones, docs/ensembles.md) and the
    members' profiles and weights (None without members; weights None: equal)."""

    given: ErrorModel
    drawn: ErrorModel
    member_profiles: list[WindProfile] | None
    member_weights: list[float] | None


def sample_errors_from_plan(plan: Plan) -> SampleErrors:
    """The plan's :class:`SampleErrors` (the drift and the whole flight draw with it)."""
    given = error_model_from_plan(plan)
    drawn = run_error_model(plan, given)
    if plan.wind is None or plan.wind.members is None:
        return SampleErrors(given, drawn, None, None)
    profiles, weights = member_profiles_from_plan(plan)
    return SampleErrors(given, drawn, profiles, weights)


def run_error_model(plan: Plan, errors: ErrorModel) -> ErrorModel:
    """The error model the samples are drawn with: with members, k_random x k_residual."""
    if plan.wind is None or plan.wind.members is None:
        return errors
    return replace(errors, k_random=errors.k_random * k_residual(plan))
