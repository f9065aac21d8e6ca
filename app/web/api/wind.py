"""JSON routes for wind data (docs/api.md): parse pasted or uploaded text, fetch a forecast."""

from __future__ import annotations

from datetime import date as Date
from datetime import datetime
from typing import Annotated, Any, Literal

import httpx
from fastapi import APIRouter, Depends, File, Form, Request, UploadFile
from pydantic import Field, model_validator
from starlette.datastructures import UploadFile as AnyUpload

from app import jsonsafe
from app.errors import PlanError
from app.schemas.plan import StrictModel, Wind
from app.services import forecast
from app.services import wind as wind_service
from app.web.deps import SettingsDep

router = APIRouter(prefix="/api/v1", tags=["wind"])

WindFormatField = Literal["f214", "fb", "wyoming", "wyoming_csv", "csv", "json"]
LooseDate = Annotated[Date, Field(strict=False)]


class WindParseRequest(StrictModel):
    format: WindFormatField
    text: str = Field(max_length=wind_service.MAX_TEXT_CHARS)
    station: str | None = Field(default=None, max_length=100)
    date: LooseDate | None = Field(
        default=None, description="dates an F214 window without a date; an FB's day of month"
    )
    altitude_unit: Literal["ft", "m"] | None = Field(default=None, description="CSV only")
    speed_unit: Literal["kt", "mph", "ms", "kmh"] | None = Field(default=None, description="CSV")


class ForecastRequest(StrictModel):
    lat: float = Field(ge=-90, le=90)
    lon: float = Field(ge=-180, le=180)
    date: LooseDate
    top_m_amsl: float | None = Field(
        default=None, gt=0, le=50_000, description="highest altitude the flight needs"
    )
    elevation_m: float | None = Field(default=None, ge=-500, le=9000, description="site AMSL")
    models: list[Annotated[str, Field(max_length=64)]] | None = Field(
        default=None,
        min_length=1,
        max_length=forecast.MAX_MODELS,
        description="several forecast models in one request (ecmwf_ifs025, gfs_seamless, "
        "icon_seamless...): each hour's wind has one member per model",
    )
    ensemble: str | None = Field(
        default=None,
        max_length=64,
        description="an ensemble from the ensemble API: gfs05 (31 members) or ecmwf_ifs025 "
        "(51): each hour's wind has the control and every member",
    )

    @model_validator(mode="after")
    def _models_or_ensemble(self) -> ForecastRequest:
        if self.models is not None and self.ensemble is not None:
            raise ValueError("ensemble: give models or an ensemble, not both")
        return self


class ForecastHourOut(StrictModel):
    time: datetime
    wind: Wind


class ForecastAnswer(StrictModel):
    hours: list[ForecastHourOut]


class ErrorItem(StrictModel):
    field: str
    message: str


class ErrorBody(StrictModel):
    errors: list[ErrorItem]


UNREACHABLE: dict[int | str, dict[str, Any]] = {
    503: {
        "model": ErrorBody,
        "description": "the forecast service cannot be reached (offline, timeout, 5xx); "
        "the manual paths still work",
    }
}


def forecast_transport(request: Request) -> httpx.BaseTransport | None:
    """Tests put an ``httpx.MockTransport`` on ``app.state.forecast_transport``."""
    transport: httpx.BaseTransport | None = getattr(request.app.state, "forecast_transport", None)
    return transport


TransportDep = Annotated[httpx.BaseTransport | None, Depends(forecast_transport)]


@router.post("/wind/parse", response_model=Wind, response_model_exclude_none=False)
def parse_wind(body: WindParseRequest) -> Wind:
    """Pasted text in one of the formats -> the plan's ``wind`` block with source, validity."""
    return wind_service.parse(
        body.format,
        body.text,
        body.station,
        reference_date=body.date,
        altitude_unit=body.altitude_unit,
        speed_unit=body.speed_unit,
    )


@router.post("/wind/parse/upload", response_model=Wind)
async def parse_wind_upload(
    settings: SettingsDep,
    file: Annotated[UploadFile, File(description="the bulletin, sounding page, F214 or CSV")],
    format: Annotated[WindFormatField, Form()],
    station: Annotated[str | None, Form(max_length=100)] = None,
    date: Annotated[Date | None, Form()] = None,
    altitude_unit: Annotated[Literal["ft", "m"] | None, Form()] = None,
    speed_unit: Annotated[Literal["kt", "mph", "ms", "kmh"] | None, Form()] = None,
) -> Wind:
    """The same as /wind/parse for a file, at most ``settings.max_upload_bytes``."""
    text = await read_upload(file, settings.max_upload_bytes)
    return wind_service.parse(
        format,
        text,
        station or None,
        reference_date=date,
        altitude_unit=altitude_unit,
        speed_unit=speed_unit,
    )


async def read_upload(
    file: AnyUpload, max_bytes: int, expected: str = "F214, FB, Wyoming or CSV text"
) -> str:
    """The upload (a route's or a page form's) as text: UTF-8 (a BOM dropped), else
    Latin-1; too big or not text (NUL bytes) is a 422 on ``file``."""
    data = await file.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise PlanError.single(
            "file", f"larger than this server's limit of {max_bytes} bytes for an upload"
        )
    return jsonsafe.decode_upload(data, "file", expected)


@router.post("/wind/forecast", response_model=ForecastAnswer, responses=UNREACHABLE)
def fetch_forecast(
    body: ForecastRequest, settings: SettingsDep, transport: TransportDep
) -> ForecastAnswer:
    """Every hour of the day (UTC) from Open-Meteo; 503 with a clear message when offline.

    ``models``: one member per model; ``ensemble``: the ensemble API's control and members
    (``settings.ensemble_url``); see docs/ensembles.md."""
    hours = forecast.fetch_day(
        body.lat,
        body.lon,
        body.date,
        base_url=settings.forecast_url if body.ensemble is None else settings.ensemble_url,
        models=body.models,
        ensemble=body.ensemble,
        timeout_s=settings.forecast_timeout_s,
        top_m_amsl=body.top_m_amsl,
        elevation_m=body.elevation_m,
        transport=transport,
    )
    return ForecastAnswer(hours=[ForecastHourOut(time=h.time, wind=h.wind) for h in hours])
