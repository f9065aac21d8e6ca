"""The drift service on the 2006 spreadsheet's example and on variations of it."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from app.errors import PlanError
from app.schemas.plan import Plan
from app.services import drift

FT = 0.3048
INCH = 0.0254
KT = 1852 / 3600


def _run(data: dict[str, Any]) -> drift.DriftAnswer:
    return drift.run(Plan.model_validate(data))


def _spreadsheet_mean_path() -> tuple[float, float, float]:
    """The example's deterministic descent by a plain loop over 100 ft layers (no numpy)."""
    levels = sorted(
        [(24, 50, 25), (18, 50, 20), (10, 30, 15), (5, 90, 20), (2, 110, 5), (1, 120, 10),
         (0, 120, 4)]
    )  # fmt: skip
    rho0, t0, lapse, r, g = 1.25, 288.15, 0.008, 287.04, 9.80665
    mass = 8.0
    body = 0.7071 * (70 * INCH) * (3 * INCH) + 0.7071 * 1.66 * (18 * INCH**2)
    main = 2.0 * math.pi * (60 * INCH) ** 2 / 4

    def wind(alt_ft: float) -> tuple[float, float]:
        if alt_ft >= 24_000:  # extension: heading 50, speed on the 18k-24k line
            return 50.0, (25 + (alt_ft - 24_000) * 5 / 6_000) * KT
        for (h0, d0, s0), (h1, d1, s1) in zip(levels, levels[1:], strict=False):
            if h0 * 1000 <= alt_ft <= h1 * 1000:
                f = (alt_ft - h0 * 1000) / ((h1 - h0) * 1000)
                turn = (d1 - d0 + 180) % 360 - 180
                return (d0 + f * turn) % 360, (s0 + f * (s1 - s0)) * KT
        raise AssertionError(alt_ft)

    east = north = time = 0.0
    for i in range(240):
        top_agl_ft = 24_000 - 100 * i
        mid_amsl_ft = 750 + top_agl_ft - 50
        h = mid_amsl_ft * FT
        rho = rho0 * ((t0 - lapse * h) / t0) ** (g / (lapse * r) - 1)
        area = body + (main if top_agl_ft <= 1_000 else 0.0)
        v = math.sqrt(2 * mass * g / (rho * area))
        dt = 100 * FT / v
        direction, speed = wind(mid_amsl_ft)
        east -= dt * speed * math.sin(math.radians(direction))
        north -= dt * speed * math.cos(math.radians(direction))
        time += dt
    return east, north, time


def test_spreadsheet_example_mean_path_by_an_independent_loop(plan: dict[str, Any]) -> None:
    answer = _run(plan)
    east, north, time = _spreadsheet_mean_path()
    assert answer.mean_path_landing.east_m == pytest.approx(east, rel=1e-9)
    assert answer.mean_path_landing.north_m == pytest.approx(north, rel=1e-9)
    assert answer.descent.time_s == pytest.approx(time, rel=1e-9)
    # Winds from the north-east and east: the rocket lands south-west of the site.
    assert 200 < answer.mean_path_landing.bearing_deg < 270
    assert answer.samples == 200 and len(answer.landing_points) == 200
    assert answer.descent.profile[0].wind_source == "extended"
    assert answer.descent.profile[-1].wind_source == "interpolated"


def test_spreadsheet_example_warns_about_the_extension_and_the_touchdown(
    plan: dict[str, Any],
) -> None:
    warnings = _run(plan).warnings
    assert any("24,750 ft AMSL" in w and "extension" in w for w in warnings), warnings
    assert any("kinetic energy" in w and "75 J" in w for w in warnings), warnings


def test_answer_keys_of_api_md(plan: dict[str, Any]) -> None:
    data = _run(plan).model_dump()
    for key in ("samples", "seed", "landing_points", "mean_landing", "mean_path_landing",
                "from_apogee", "ellipses", "descent", "warnings", "wind_profile"):  # fmt: skip
        assert key in data
    assert set(data["mean_landing"]) == {"east_m", "north_m", "range_m", "bearing_deg"}
    assert {"mean_range_m", "mean_bearing_deg", "min_range_m", "max_range_m"} <= set(
        data["from_apogee"]
    )
    ellipse_keys = {"kind", "level", "center_east_m", "center_north_m", "semi_major_m",
                    "semi_minor_m", "major_axis_bearing_deg", "fraction_inside"}  # fmt: skip
    assert all(ellipse_keys <= set(e) for e in data["ellipses"])
    assert [(e["kind"], e["level"]) for e in data["ellipses"]] == [
        ("sigma", 1), ("sigma", 2), ("sigma", 3),
        ("probability", 0.5), ("probability", 0.95), ("probability", 0.997),
    ]  # fmt: skip
    assert {"altitude_m_amsl", "time_s", "speed_ms"} <= set(data["descent"]["profile"][0])


def test_same_seed_gives_byte_identical_json(plan: dict[str, Any]) -> None:
    a = _run(plan).model_dump_json()
    b = _run(plan).model_dump_json()
    assert a == b
    plan["simulation"]["seed"] = 2
    assert _run(plan).model_dump_json() != a


def test_levels_in_any_order_give_the_same_answer(plan: dict[str, Any]) -> None:
    a = _run(plan).model_dump_json()
    plan["wind"]["levels"] = plan["wind"]["levels"][::-1]
    assert _run(plan).model_dump_json() == a


def test_simulate_exposes_the_raw_arrays(plan: dict[str, Any]) -> None:
    run = drift.simulate(Plan.model_validate(plan))
    points = np.array(run.answer.landing_points)
    np.testing.assert_allclose(points[:, 0], run.result.landing_east_m, atol=0.006)
    np.testing.assert_allclose(points[:, 1], run.result.landing_north_m, atol=0.006)
    green, inside = drift.green_ellipse(run, 0.997)
    answer_green = run.answer.ellipses[-1]
    assert green.semi_major_m == pytest.approx(answer_green.semi_major_m)
    assert inside == answer_green.fraction_inside


def test_apogee_offset_moves_landing_not_from_apogee_stats(plan: dict[str, Any]) -> None:
    base = _run(plan)
    plan["flight"]["apogee_offset_east_m"] = 500.0
    moved = _run(plan)
    assert moved.mean_landing.east_m == pytest.approx(base.mean_landing.east_m + 500.0)
    assert moved.from_apogee == base.from_apogee
    assert moved.sub_apogee.east_m == 500.0


def test_held_surface_wind_and_layer_model_are_warned(plan: dict[str, Any]) -> None:
    plan["wind"]["levels"] = [lv for lv in plan["wind"]["levels"] if lv["altitude"] > 0]
    plan["simulation"]["error_model"] = "layer"
    warnings = _run(plan).warnings
    assert any("lowest wind level is 1,000 ft AMSL" in w for w in warnings), warnings
    assert any("overconfident" in w for w in warnings), warnings


def test_gentle_landing_has_no_energy_warning(plan: dict[str, Any]) -> None:
    plan["rocket"]["main"] = {"descent_rate_ms": 3.0}
    answer = _run(plan)
    assert answer.descent.touchdown_speed_ms == 3.0
    assert answer.descent.touchdown_energy_j == pytest.approx(0.5 * 8 * 9)
    assert not any("kinetic energy" in w for w in answer.warnings)


def test_missing_wind_is_a_plan_error(plan: dict[str, Any]) -> None:
    del plan["wind"]
    with pytest.raises(PlanError) as info:
        _run(plan)
    assert info.value.errors[0].field == "wind"


def test_summary_reads_the_answer(plan: dict[str, Any]) -> None:
    answer = _run(plan)
    text = drift.summary(answer)
    assert (
        f"{answer.mean_landing.range_m:.0f} m at {answer.mean_landing.bearing_deg:.0f} deg" in text
    )
    assert "99.7% ellipse" in text and "Warning: site + apogee" in text


def test_main_deployed_at_the_ground_never_opens(plan: dict[str, Any]) -> None:
    plan["flight"]["main_deploy_m_agl"] = 0.0
    answer = _run(plan)
    assert not any(layer.under_main for layer in answer.descent.profile)
    assert any("never opens" in w for w in answer.warnings), answer.warnings
    assert answer.descent.touchdown_speed_ms > 20.0
