"""Plan -> drift Monte Carlo -> answer (docs/model.md sections 5-7, docs/api.md "drift").

Entry points:

- ``run(plan) -> DriftAnswer``: what POST /api/v1/drift and ``rsoplan drift`` answer.
- ``summary(answer) -> str``: the short human summary of ``rsoplan drift --summary``.
- ``simulate(plan) -> DriftRun``: the same run, keeping the raw physics for other services
  (assess, zones) so they need not run it again: ``DriftRun.result`` is the
  :class:`~app.physics.drift.DriftResult` (``result.landing_east_m`` /
  ``result.landing_north_m``: every sample's landing point from the launch site, float64
  arrays; ``result.path``: the deterministic mean path), ``DriftRun.profile`` the plan's
  :class:`~app.physics.wind.WindProfile` in SI, ``DriftRun.scatter`` the
  :class:`~app.physics.ellipses.Scatter` (mean and covariance; ``scatter.probability_ellipse
  (p)`` builds the green zone's ellipse for any p), ``DriftRun.ellipses`` the standard
  ellipses with their fractions inside, and ``DriftRun.answer`` the DriftAnswer.

Physics input errors (ModelInputError) come back as PlanError naming the plan field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from app.physics.drift import (
    DriftResult,
    DriftSamples,
    bearing_deg,
    mean_path,
    member_winds,
)
from app.physics.drift import simulate as simulate_drift
from app.physics.ellipses import (
    Ellipse,
    Scatter,
    fraction_inside,
    standard_ellipses,
)
from app.physics.errors import ModelInputError
from app.physics.flight import MODES
from app.physics.layers import DescentFlight
from app.physics.members import MemberStats, member_stats
from app.physics.wind import WindProfile
from app.schemas.drift import (
    DriftAnswer,
)
from app.schemas.plan import Plan
from app.services import flight as flight_service
from app.services.convert import (
    SIMULATION_FIELDS,
    atmosphere_from_plan,
    descent_body_from_plan,
    flight_from_plan,
    member_profiles_from_plan,
    plan_error,
    sample_errors_from_plan,
    wind_profile_from_plan,
)
from app.services.drift_answer import (
    build_answer,
    failure_mode_out,
    flight_out,
    landing_out,
    layer_means,
)
from app.services.flight import MotorLookup, WholeFlightRun

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class DriftRun:
    """One drift run: the raw physics and the answer built from it."""

    result: DriftResult
    profile: WindProfile
    scatter: Scatter
    ellipses: list[tuple[Ellipse, float]]
    answer: DriftAnswer
    whole: WholeFlightRun | None = None
    members: MemberStats | None = None


def simulate(plan: Plan, motors: MotorLookup | None = None) -> DriftRun:
    """Run the drift of ``plan`` and keep the raw arrays (see the module docstring).

    A plan that flies its ascent (a motor, ``flight.ascent_model`` not ``none``) flies
    every sample's whole flight (:func:`app.services.flight.run`); ``motors`` looks up an
    uploaded motor's .eng text by id.
    """
    if plan.flies_ascent:
        return _simulate_whole(plan, motors)
    atmosphere = atmosphere_from_plan(plan)
    body = descent_body_from_plan(plan)
    profile = wind_profile_from_plan(plan)
    flight = flight_from_plan(plan)
    draws = sample_errors_from_plan(plan)
    errors, run_errors = draws.given, draws.drawn
    rng = np.random.default_rng(plan.simulation.seed)
    try:
        result = simulate_drift(
            flight,
            profile,
            body,
            atmosphere,
            run_errors,
            plan.simulation.layer_m,
            plan.simulation.samples,
            rng,
            member_profiles=draws.member_profiles,
            member_weights=draws.member_weights,
        )
    except ModelInputError as exc:
        fields = {**SIMULATION_FIELDS, "weights": "wind.members", "members": "wind.members"}
        raise plan_error(exc, fields, "plan") from exc
    east, north = result.landing_east_m, result.landing_north_m
    scatter = Scatter.of(east, north)
    ellipses = standard_ellipses(east, north)
    stats = None
    if result.samples.member is not None and result.members is not None:
        stats = member_stats(east, north, result.samples.member, result.members.count)
    answer = build_answer(plan, result, profile, errors, scatter, ellipses, run_errors, stats)
    # No ascent flown (no motor, or ascent_model none): the 2006 way, said as such.
    offset = plan.flight.apogee_offset_east_m or plan.flight.apogee_offset_north_m
    source = "plan offset" if offset else "launch site"
    answer = answer.model_copy(update={"sub_apogee_source": source})
    return DriftRun(
        result=result,
        profile=profile,
        scatter=scatter,
        ellipses=ellipses,
        answer=answer,
        members=stats,
    )


def run(plan: Plan, motors: MotorLookup | None = None) -> DriftAnswer:
    """The drift answer of ``plan`` (POST /api/v1/drift, ``rsoplan drift``)."""
    return simulate(plan, motors).answer


def _simulate_whole(plan: Plan, motors: MotorLookup | None) -> DriftRun:
    """Every sample's whole flight; the descent answer's table is the nominal flight's mean
    path from its apogee point (docs/whole-flight.md)."""
    whole = flight_service.run(plan, motors)
    wf = whole.flight
    nominal = wf.nominal_ascent
    apogee = float(nominal.apogee_m_agl[0])
    # The nominal flight was flown once: its apogee fills a plan that leaves it out.
    plan = flight_service.with_apogee(plan, apogee)
    e0, n0 = float(nominal.apogee_east_m[0]), float(nominal.apogee_north_m[0])
    deploy = whole.inputs.main_deploy_m_agl
    try:
        flight = DescentFlight(
            site_elevation_m=plan.site.elevation_m,
            apogee_m_agl=apogee,
            main_deploy_m_agl=None if deploy is None else min(deploy, apogee),
            apogee_offset_east_m=e0,
            apogee_offset_north_m=n0,
        )
        layers = flight.layers(plan.simulation.layer_m)
        path = mean_path(layers, whole.inputs.profile, whole.inputs.body, whole.setup.atmosphere)
    except ModelInputError as exc:
        raise plan_error(exc, SIMULATION_FIELDS, "plan") from exc
    landing = wf.landings["nominal"]
    layer_e, layer_n = layer_means(landing, layers, plan.site.elevation_m, plan.simulation.layer_m)
    samples = DriftSamples(
        east_m=landing.east_m - e0,
        north_m=landing.north_m - n0,
        layer_mean_east_m=layer_e - np.concatenate(([e0], np.zeros(layer_e.size - 1))),
        layer_mean_north_m=layer_n - np.concatenate(([n0], np.zeros(layer_n.size - 1))),
    )
    members = None
    if wf.member is not None:
        # Each member's no-error descent (its answer's mean_path_landing) is from the
        # nominal flight's apogee through that member's winds at the layer mid-heights.
        profiles, weights = member_profiles_from_plan(plan)
        members = member_winds(profiles, path.layers.mid_m_amsl, weights)
    result = DriftResult(flight=flight, path=path, samples=samples, members=members)
    east, north = result.landing_east_m, result.landing_north_m
    scatter = Scatter.of(east, north)
    ellipses = standard_ellipses(east, north)
    stats = None
    if wf.member is not None and members is not None:
        stats = member_stats(east, north, wf.member, members.count)
    answer = build_answer(
        plan,
        result,
        whole.inputs.profile,
        whole.plan_errors,
        scatter,
        ellipses,
        whole.inputs.errors,
        stats,
    )
    nominal_landing = wf.nominal_landing
    answer = answer.model_copy(
        update={
            "mean_path_landing": landing_out(
                float(nominal_landing.east_m[0]), float(nominal_landing.north_m[0])
            ),
            "sub_apogee_source": "ascent",
            "flight": flight_out(whole),
            "failure_modes": [failure_mode_out(whole, mode) for mode in MODES],
            "warnings": answer.warnings + [f"whole flight: {w}" for w in whole.warnings],
        }
    )
    return DriftRun(
        result=result,
        profile=whole.inputs.profile,
        scatter=scatter,
        ellipses=ellipses,
        answer=answer,
        whole=whole,
        members=stats,
    )


def green_ellipse(run: DriftRun, probability: float) -> tuple[Ellipse, float]:
    """The probability ellipse for any p, with its fraction inside (for the zones)."""
    ellipse = run.scatter.probability_ellipse(probability)
    east, north = run.result.landing_east_m, run.result.landing_north_m
    return ellipse, fraction_inside(ellipse, east, north)


def summary(answer: DriftAnswer) -> str:
    """A few lines an RSO reads at a glance."""
    m, d, a = answer.mean_landing, answer.mean_path_landing, answer.from_apogee
    green = next((e for e in answer.ellipses if e.kind == "probability" and e.level == 0.997), None)
    lines = [
        f"Drift: {answer.samples} samples, seed {answer.seed}, "
        f"error model {answer.inputs.error_model}, {answer.inputs.layers} layers",
        f"Descent time {answer.descent.time_s:.0f} s, touchdown "
        f"{answer.descent.touchdown_speed_ms:.1f} m/s ({answer.descent.touchdown_energy_j:.0f} J)",
        f"Mean landing (Monte Carlo): {m.range_m:.0f} m at {m.bearing_deg:.0f} deg "
        f"(east {m.east_m:.0f} m, north {m.north_m:.0f} m)",
        f"Mean path (no errors):      {d.range_m:.0f} m at {d.bearing_deg:.0f} deg",
        f"From sub-apogee: range {a.mean_range_m:.0f} m (min {a.min_range_m:.0f}, max "
        f"{a.max_range_m:.0f}, mean +/- 3 SD {a.mean_minus_3sd_range_m:.0f} to "
        f"{a.mean_plus_3sd_range_m:.0f}), bearing {a.mean_bearing_deg:.0f} deg "
        f"(SD {a.bearing_sd_deg:.0f})",
    ]
    if green is not None:
        lines.append(
            f"99.7% ellipse: {green.semi_major_m:.0f} x {green.semi_minor_m:.0f} m semi-axes, "
            f"major axis {green.major_axis_bearing_deg:.0f} deg, "
            f"{100 * green.fraction_inside:.1f}% of samples inside"
        )
    if answer.flight is not None:
        f = answer.flight
        p = f.nominal_apogee_point
        lines.append(
            f"Whole flight ({f.model.replace('_', ' ')}): apogee {f.nominal_apogee_m_agl:,.0f} m "
            f"AGL (Monte Carlo {f.apogee_m_agl.mean:,.0f} +/- {f.apogee_m_agl.sd:,.0f} m) at "
            f"{np.hypot(p.east_m, p.north_m):,.0f} m bearing {bearing_deg(p.east_m, p.north_m):.0f}"
            f" deg from the site; rail exit {f.rail_exit_speed_ms:.1f} m/s, weathercock "
            f"{f.weathercock_deg:.1f} deg, margin {f.static_margin_liftoff_cal:.2f} / "
            f"{f.static_margin_burnout_cal:.2f} cal (liftoff / burnout)"
        )
    for mode in answer.failure_modes or []:
        lines.append(
            f"  {mode.mode:<13} p {mode.probability:6.1%}: mean landing "
            f"{mode.mean_landing.range_m:,.0f} m at {mode.mean_landing.bearing_deg:.0f} deg, "
            f"farthest {mode.max_distance_m:,.0f} m, impact {mode.impact_speed_ms:.1f} m/s "
            f"({mode.impact_energy_j:,.0f} J)"
        )
    if answer.members is not None:
        lines.append(
            f"Members: {len(answer.members)}, member spread {answer.member_spread_m or 0:.0f} m "
            f"beside a small-scale spread of {answer.small_scale_spread_m or 0:.0f} m"
            + ("; the forecasts disagree" if answer.forecast_disagreement else "")
        )
        for member in answer.members[:12]:
            at = member.mean_landing
            where = "-" if at is None else f"{at.range_m:.0f} m at {at.bearing_deg:.0f} deg"
            lines.append(
                f"  {member.label}: {100 * member.share:.1f}% of samples, mean landing {where}"
            )
        if len(answer.members) > 12:
            lines.append(f"  ... and {len(answer.members) - 12} more members")
    lines += [f"Warning: {w}" for w in answer.warnings]
    return "\n".join(lines)
