"""Plan -> ballistic answer (docs/model.md section 8): the paper's estimate or the numeric
trajectory, the inverse answers for the nearest dwelling and the safety-code checks.

``run(plan)`` is shared by the web (POST /api/v1/ballistic), the CLI (``rsoplan
ballistic``) and the assessment, which takes blue = ``expected_range_m``, amber =
``half_max_range_m`` and red = ``max_range_m``. One module per job:
:mod:`~.common` (the motor, the curve's angles, the safety codes), :mod:`~.paper` (eq. 1
and Tartaglia's rule), :mod:`~.numeric` (the trajectories and their half-step batch) and
:mod:`~.azimuths` (the limits over every rail azimuth).
"""

from __future__ import annotations

from app.physics.errors import ModelInputError
from app.schemas.ballistic import BallisticAnswer
from app.schemas.plan import Plan
from app.services.ballistic.azimuths import (
    AZIMUTH_CURVE_STEP_DEG,
    AZIMUTH_STEP_DEG,
    REFINE_ANGLES,
    limit_azimuths_deg,
)
from app.services.ballistic.common import (
    DEFAULT_ANGLES_DEG,
    PHYSICS_FIELDS,
    launch_angle_given,
    method_of,
    motor_figures,
)
from app.services.ballistic.numeric import (
    ADVISED_THRUST_TO_WEIGHT,
    LABEL_NUMERIC,
    MIN_THRUST_TO_WEIGHT,
    WIND_TABLE_STEP_M,
    HalfStepBatch,
    run_numeric,
)
from app.services.ballistic.paper import (
    LABEL_PAPER_H,
    LABEL_PAPER_VT,
    LABEL_TARTAGLIA,
    paper_estimate,
    run_paper,
)
from app.services.convert import plan_error
from app.services.flight import with_flown_apogee
from app.services.motor import MotorLookup, load_motor

__all__ = [
    "ADVISED_THRUST_TO_WEIGHT",
    "AZIMUTH_CURVE_STEP_DEG",
    "AZIMUTH_STEP_DEG",
    "DEFAULT_ANGLES_DEG",
    "LABEL_NUMERIC",
    "LABEL_PAPER_H",
    "LABEL_PAPER_VT",
    "LABEL_TARTAGLIA",
    "MIN_THRUST_TO_WEIGHT",
    "PHYSICS_FIELDS",
    "REFINE_ANGLES",
    "WIND_TABLE_STEP_M",
    "HalfStepBatch",
    "MotorLookup",
    "limit_azimuths_deg",
    "load_motor",
    "method_of",
    "motor_figures",
    "run",
    "summary",
]


def run(
    plan: Plan, *, nearest_dwelling_m: float | None = None, motors: MotorLookup | None = None
) -> BallisticAnswer:
    """The ballistic answer of a plan.

    ``nearest_dwelling_m`` overrides ``site.distance_to_nearest_dwelling_m`` (the assessment
    passes the distance it finds from the site's features); ``motors`` looks up an uploaded
    motor's .eng text by id (the web passes the store's ``get_motor``).
    """
    warnings: list[str] = []
    plan = with_flown_apogee(plan, motors)
    if not launch_angle_given(plan):
        warnings.append(
            "flight.launch_angle_deg is not given: the expected range (the blue zone) is "
            "that of a vertical launch (0 deg); give the "
            "intended launch angle"
        )
    dwelling = (
        nearest_dwelling_m
        if nearest_dwelling_m is not None
        else plan.site.distance_to_nearest_dwelling_m
    )
    try:
        paper, paper_curve, use_vt = paper_estimate(plan, warnings)
        if method_of(plan) == "numeric":
            return run_numeric(plan, motors, dwelling, paper, warnings)
        return run_paper(plan, dwelling, paper, paper_curve, use_vt, warnings)
    except ModelInputError as exc:
        raise plan_error(exc, PHYSICS_FIELDS) from exc


def _fmt(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def summary(answer: BallisticAnswer) -> str:
    """A few lines for the command line."""
    lines = [
        f"Ballistic range ({answer.method}), launch angle {answer.launch_angle_deg:g} deg:",
        f"  expected {answer.expected_range_m:,.0f} m (blue), half max "
        f"{answer.half_max_range_m:,.0f} m (amber), max {answer.max_range_m:,.0f} m (red)",
    ]
    if answer.apogee_m_agl is not None:
        lines.append(
            f"  apogee {answer.apogee_m_agl:,.0f} m AGL at {_fmt(answer.time_to_apogee_s, 1)} s, "
            f"burnout {_fmt(answer.burnout_velocity_ms, 0)} m/s, rail exit "
            f"{_fmt(answer.rail_exit_velocity_ms, 1)} m/s, max Mach {_fmt(answer.max_mach, 2)}"
        )
    if answer.weathercock_angle_deg is not None:
        lines.append(f"  weathercocking: {answer.weathercock_angle_deg:.1f} deg")
    if answer.max_launch_angle_deg is not None:
        wind = (
            f", surface wind at most {answer.max_surface_wind_ms:.1f} m/s"
            if answer.max_surface_wind_ms is not None
            else ""
        )
        lines.append(
            f"  nearest dwelling {answer.nearest_dwelling_m:,.0f} m: launch angle at most "
            f"{answer.max_launch_angle_deg:.1f} deg{wind}"
        )
    limits = answer.azimuth_limits
    if limits is not None:
        wind = (
            f", surface wind at most {limits.max_surface_wind_ms:.1f} m/s"
            if limits.max_surface_wind_ms is not None
            else ""
        )
        lines.append(
            f"  over every rail azimuth: launch angle at most {limits.max_launch_angle_deg:.1f}"
            f" deg (worst leaning to {limits.worst_azimuth_deg:.0f} deg){wind}"
        )
    for code in answer.safety_codes:
        lines.append(f"  {code.code}: {code.message}")
    for warning in answer.warnings:
        lines.append(f"  warning: {warning}")
    return "\n".join(lines)
