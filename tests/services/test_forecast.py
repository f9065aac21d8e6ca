"""The Open-Meteo client against its recorded answer (httpx.MockTransport, no network)."""

from __future__ import annotations

import json
from datetime import UTC, date, datetime, timedelta

import httpx
import pytest

from app.errors import PlanError, ServiceUnavailable
from app.services import forecast
from tests.services import openmeteo_mock

URL = "https://api.open-meteo.com/v1/forecast"
DAY = date(2026, 6, 13)


def _fetch(**kwargs: object) -> list[forecast.ForecastHour]:
    options: dict[str, object] = {"base_url": URL, "transport": openmeteo_mock.transport()}
    options.update(kwargs)
    return forecast.fetch_day(51.45, -2.58, DAY, **options)  # type: ignore[arg-type]


def test_the_request_asks_for_what_the_flight_needs() -> None:
    requests: list[httpx.Request] = []
    _fetch(transport=openmeteo_mock.transport(requests), top_m_amsl=7_000)
    [request] = requests
    params = request.url.params
    assert (params["wind_speed_unit"], params["timezone"]) == ("ms", "UTC")
    assert params["start_date"] == params["end_date"] == "2026-06-13"
    hourly = params["hourly"].split(",")
    assert hourly[:2] == ["wind_speed_10m", "wind_direction_10m"]
    levels = sorted({int(n.split("_")[-1][:-3]) for n in hourly[2:]}, reverse=True)
    # 1000 hPa up to the first level above 7,000 m (400 hPa is 7,185 m in the ISA)
    assert levels == [1000, 975, 950, 925, 900, 850, 800, 700, 600, 500, 400]
    assert {f"geopotential_height_{p}hPa" for p in levels} <= set(hourly)


def test_one_wind_per_hour_with_validity_and_source() -> None:
    hours = _fetch(top_m_amsl=7_000)
    assert [h.time for h in hours] == [
        datetime(2026, 6, 13, tzinfo=UTC) + timedelta(hours=i) for i in range(24)
    ]
    noon = hours[12]
    wind = noon.wind
    assert (wind.altitude_unit, wind.speed_unit, wind.direction) == ("m", "ms", "from")
    assert wind.valid_from == noon.time - timedelta(minutes=30)
    assert wind.valid_to == noon.time + timedelta(minutes=30)
    assert wind.source is not None and "Open-Meteo" in wind.source and "12:00Z" in wind.source
    data = openmeteo_mock.recorded()
    hourly = data["hourly"]
    surface = wind.levels[-1]
    assert surface.altitude == data["elevation"] + 10
    assert surface.speed == hourly["wind_speed_10m"][12]
    assert surface.direction_deg == hourly["wind_direction_10m"][12]
    top = wind.levels[0]
    assert top.altitude == hourly["geopotential_height_400hPa"][12]
    assert top.speed == hourly["wind_speed_400hPa"][12]


def test_levels_below_the_ground_and_nulls_are_skipped() -> None:
    hours = _fetch()
    data = openmeteo_mock.recorded()
    surface_m = data["elevation"] + 10
    gh_1000 = data["hourly"]["geopotential_height_1000hPa"][0]
    assert gh_1000 < surface_m  # the recording's 1000 hPa surface is under the site
    for hour in hours:
        heights = [lv.altitude for lv in hour.wind.levels]
        assert min(heights) == surface_m
        assert gh_1000 not in heights
    # 50 and 30 hPa are null all day; 850 hPa wind speed null at 05Z only
    top_expected = data["hourly"]["geopotential_height_70hPa"][0]
    assert hours[0].wind.levels[0].altitude == top_expected
    gh_850 = data["hourly"]["geopotential_height_850hPa"]
    assert gh_850[5] not in [lv.altitude for lv in hours[5].wind.levels]
    assert gh_850[6] in [lv.altitude for lv in hours[6].wind.levels]
    assert len(hours[5].wind.levels) == len(hours[6].wind.levels) - 1


def test_a_date_the_service_refuses_is_a_field_error() -> None:
    with pytest.raises(PlanError) as info:
        forecast.fetch_day(
            51.45, -2.58, date(2027, 1, 1), base_url=URL, transport=openmeteo_mock.transport()
        )
    [error] = info.value.errors
    assert error.field == "date" and "out of allowed range" in error.message


def test_a_day_of_nulls_is_a_field_error() -> None:
    def nulls(request: httpx.Request) -> httpx.Response:
        data = openmeteo_mock.recorded()
        data["hourly"] = {
            k: (v if k == "time" else [None] * len(v)) for k, v in data["hourly"].items()
        }
        return httpx.Response(200, json=data)

    with pytest.raises(PlanError) as info:
        _fetch(transport=httpx.MockTransport(nulls))
    assert info.value.errors[0].field == "date"
    assert "no wind for 2026-06-13" in info.value.errors[0].message


def _raises(exc: Exception) -> httpx.MockTransport:
    def fail(request: httpx.Request) -> httpx.Response:
        raise exc

    return httpx.MockTransport(fail)


@pytest.mark.parametrize(
    ("transport", "expected"),
    [
        (_raises(httpx.ConnectError("[Errno -3] name resolution failed")), "cannot be reached"),
        (_raises(httpx.ReadTimeout("timed out")), "did not answer within 10 s"),
        (httpx.MockTransport(lambda r: httpx.Response(502, text="Bad Gateway")), "HTTP 502"),
        (
            httpx.MockTransport(lambda r: httpx.Response(200, text="<html>captive portal")),
            "without JSON",
        ),
    ],
)
def test_unreachable_service_says_the_manual_paths_work(
    transport: httpx.MockTransport, expected: str
) -> None:
    with pytest.raises(ServiceUnavailable) as info:
        _fetch(transport=transport)
    message = str(info.value)
    assert expected in message
    assert "api.open-meteo.com" in message and "manual paths" in message


def test_speed_in_another_unit_is_refused() -> None:
    def kmh(request: httpx.Request) -> httpx.Response:
        data = openmeteo_mock.recorded()
        data["hourly_units"]["wind_speed_10m"] = "km/h"
        return httpx.Response(200, json=data)

    with pytest.raises(ServiceUnavailable, match="not m/s"):
        _fetch(transport=httpx.MockTransport(kmh))


def test_isa_levels() -> None:
    assert forecast.isa_height_m(1013.25) == pytest.approx(0.0, abs=1e-9)
    assert forecast.isa_height_m(500) == pytest.approx(5_574, abs=5)  # ISA table: 5,574 m
    assert forecast.levels_for(None) == list(forecast.PRESSURE_LEVELS_HPA)
    assert forecast.levels_for(100) == [1000]


def test_a_non_number_in_the_answer_is_the_services_fault() -> None:
    def odd(request: httpx.Request) -> httpx.Response:
        data = openmeteo_mock.recorded()
        data["hourly"]["wind_speed_500hPa"][3] = "fast"
        return httpx.Response(200, json=data)

    with pytest.raises(ServiceUnavailable, match="'fast' for wind_speed_500hPa at hour 3"):
        _fetch(transport=httpx.MockTransport(odd))


def test_nan_is_taken_as_a_null() -> None:
    def nan(request: httpx.Request) -> httpx.Response:
        text = json.dumps(openmeteo_mock.recorded()).replace("10.8,", "NaN,", 1)
        return httpx.Response(200, text=text, headers={"content-type": "application/json"})

    hours = _fetch(transport=httpx.MockTransport(nan))
    assert len(hours[14].wind.levels) == len(hours[13].wind.levels) - 1  # 14Z 10 m wind gone


@pytest.mark.parametrize("part", ["hourly", "hourly_units"])
def test_an_answer_of_the_wrong_shape_is_the_services_fault(part: str) -> None:
    def wrong(request: httpx.Request) -> httpx.Response:
        data = openmeteo_mock.recorded()
        data[part] = ["not", "an", "object"]
        return httpx.Response(200, json=data)

    with pytest.raises(ServiceUnavailable, match="manual paths"):
        _fetch(transport=httpx.MockTransport(wrong))
