"""The launch-window planner against the real assess service."""

from __future__ import annotations

from datetime import UTC, date, datetime, timedelta
from typing import Any

import pytest

from app.errors import PlanError
from app.examples import example_plan
from app.schemas.plan import Plan, Wind
from app.services import assess, window
from tests.services import openmeteo_mock

URL = "https://api.open-meteo.com/v1/forecast"
MPH = 0.44704
NOON = datetime(2026, 6, 13, 12, tzinfo=UTC)


def _plan(**flight: Any) -> Plan:
    data = openmeteo_mock.site_plan()
    data["flight"].update(flight)
    return Plan.model_validate(data)


def _forecast(plan: Plan) -> list[tuple[datetime, Wind]]:
    return window.forecast_hours(
        plan, date(2026, 6, 13), base_url=URL, timeout_s=5, transport=openmeteo_mock.transport()
    )


def _wind(levels: list[tuple[float, float, float]], **extra: Any) -> Wind:
    """(altitude m, direction from deg, speed m/s), valid around noon."""
    return Wind.model_validate(
        {
            "altitude_unit": "m",
            "speed_unit": "ms",
            "valid_from": NOON - timedelta(hours=3),
            "valid_to": NOON + timedelta(hours=3),
            "levels": [{"altitude": a, "direction_deg": d, "speed": s} for a, d, s in levels],
            **extra,
        }
    )


def test_a_day_of_forecast_hours() -> None:
    plan = _plan()
    hours = _forecast(plan)
    answer = window.run(plan, hours)
    assert [h.time for h in answer.hours] == [t for t, _ in hours]
    surface_ms = openmeteo_mock.recorded()["hourly"]["wind_speed_10m"]
    windy = [i for i, v in enumerate(surface_ms) if v / MPH > 20]
    assert windy == [13, 14, 15]  # the recording's afternoon wind
    for i, hour in enumerate(answer.hours):
        assert hour.surface_wind.speed_ms == surface_ms[i]
        assert hour.surface_wind.source == "profile" and hour.surface_wind.level_m_agl == 10
        assert hour.surface_wind.within_limit == (i not in windy)
        if i in windy:
            assert hour.status == "no_go"
            assert any(f.rule == "surface_wind" and f.severity == "no_go" for f in hour.findings)
        else:
            assert hour.status == hour.assess_status == "go"
    assert answer.go_hours == [h.time for i, h in enumerate(answer.hours) if i not in windy]
    assert "21 go" in answer.summary and "3 no go" in answer.summary


def test_each_hour_is_the_plan_assessed_with_that_hours_wind() -> None:
    plan = _plan()
    when, wind = _forecast(plan)[9]
    hour = window.assess_hour(plan, when, wind)
    direct = assess.run(
        plan.model_copy(
            update={
                "wind": wind,
                "flight": plan.flight.model_copy(
                    update={"launch_time": when, "surface_wind_ms": wind.levels[-1].speed}
                ),
            }
        )
    )
    assert direct.drift is not None and hour.mean_landing == direct.drift.mean_landing
    assert hour.green == direct.zones.green
    assert hour.assess_status == direct.decision.status


def test_turning_the_wind_turns_the_landing_point() -> None:
    plan = _plan()
    base = [(239.0, 200.0, 3.0), (1500.0, 240.0, 9.0), (5000.0, 260.0, 15.0), (9000.0, 270.0, 22.0)]
    hours = [
        (NOON + timedelta(hours=k), _wind([(a, (d + 90 * k) % 360, s) for a, d, s in base]))
        for k in range(2)
    ]
    for when, wind in hours:
        wind.valid_from, wind.valid_to = when - timedelta(hours=1), when + timedelta(hours=1)
    first, turned = window.run(plan, hours).hours
    assert first.mean_landing is not None and turned.mean_landing is not None
    assert turned.mean_landing.range_m == pytest.approx(first.mean_landing.range_m, abs=1e-3)
    assert (turned.mean_landing.bearing_deg - first.mean_landing.bearing_deg) % 360 == (
        pytest.approx(90, abs=1e-4)
    )


def test_an_hour_outside_the_winds_validity_is_no_go() -> None:
    plan = _plan()
    wind = _wind([(239.0, 200.0, 3.0), (5000.0, 260.0, 15.0)])  # valid 09-15 UTC
    inside, outside = window.run(plan, [(NOON, wind), (NOON + timedelta(hours=6), wind)]).hours
    assert inside.status == "go"
    assert outside.status == "no_go"
    assert any(f.rule == "information" for f in outside.findings)


def test_surface_wind_from_the_plan_or_unknown() -> None:
    high_start = _wind([(914.4, 270.0, 8.0), (5000.0, 260.0, 15.0)])  # an FB starts at 3000 ft
    from_plan = window.assess_hour(_plan(surface_wind_ms=10.0), NOON, high_start)
    assert from_plan.surface_wind.source == "plan"
    assert from_plan.surface_wind.speed_mph == pytest.approx(10 / MPH)
    assert from_plan.status == "no_go"  # 22.4 mph
    unknown = window.assess_hour(_plan(), NOON, high_start)
    assert unknown.surface_wind.source == "none" and unknown.surface_wind.within_limit is None
    assert any("surface wind unknown" in w for w in unknown.warnings)


def test_bad_hours() -> None:
    plan = _plan()
    wind = _wind([(239.0, 200.0, 3.0)])
    with pytest.raises(PlanError, match="hours.1.time"):
        window.run(plan, [(NOON, wind), (NOON, wind)])
    with pytest.raises(PlanError, match="no hour to assess"):
        window.run(plan, [])
    with pytest.raises(PlanError, match="site.lat"):
        window.forecast_hours(
            Plan.model_validate(example_plan()), date(2026, 6, 13), base_url=URL, timeout_s=1
        )


def test_a_surface_wind_over_the_plans_bound_is_said() -> None:
    """The plan holds flight.surface_wind_ms to 100 m/s: a faster profile surface level is
    assessed at 100 m/s, and the hour says so (it was held without a word)."""
    storm = _wind([(239.0, 200.0, 120.0), (5000.0, 260.0, 15.0)])
    hour = window.assess_hour(_plan(), NOON, storm)
    assert hour.surface_wind.speed_ms == 120.0 and hour.status == "no_go"
    [said] = [w for w in hour.warnings if "above the plan's bound" in w]
    assert "surface wind 120.0 m/s" in said and "assessed with 100 m/s" in said
    calm = window.assess_hour(_plan(), NOON, _wind([(239.0, 200.0, 3.0), (5000.0, 260.0, 15.0)]))
    assert not any("above the plan's bound" in w for w in calm.warnings)
