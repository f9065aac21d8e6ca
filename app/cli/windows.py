"""``rsoplan wind`` (a forecast as a plan's wind block) and ``rsoplan window`` (a plan
over many hours)."""

from __future__ import annotations

import argparse
import sys
from datetime import date, datetime

from pydantic import TypeAdapter, ValidationError

from app.cli.common import (
    db_path_of,
    load_settings,
    motor_lookup,
    print_answer,
    read_json,
    read_plan,
    read_text,
)
from app.cli.models import profiled
from app.errors import (
    PlanError,
    field_errors_from_pydantic,
)
from app.schemas.plan import Wind
from app.schemas.window import WindowAnswer, WindowHourIn

_HOURS = TypeAdapter(list[WindowHourIn])


def parse_day(text: str) -> date:
    """An argparse type: YYYY-MM-DD."""
    try:
        return date.fromisoformat(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"not a date YYYY-MM-DD: {text!r}") from exc


def wind_command(args: argparse.Namespace) -> None:
    from app.services import wind as wind_service

    text = read_text(args.file, "file")
    wind = wind_service.parse(
        args.format,
        text,
        args.station,
        reference_date=args.date,
        altitude_unit=args.altitude_unit,
        speed_unit=args.speed_unit,
    )
    print(wind.model_dump_json(indent=2))
    for note in wind.notes:
        print(f"note: {note}", file=sys.stderr)


def _hours(source: str) -> list[tuple[datetime, Wind]]:
    """A JSON list of ``{time, wind}`` (as POST /api/v1/window takes), or the answer of
    POST /api/v1/wind/forecast (``{"hours": [...]}``)."""
    data = read_json(source, "hours", "hours")
    if isinstance(data, dict) and set(data) == {"hours"}:
        data = data["hours"]
    if not isinstance(data, list):
        raise PlanError.single(
            "hours", f"{source}: expected a JSON list of {{time, wind}} (or {{'hours': [...]}})"
        )
    try:
        parsed = _HOURS.validate_python(data)
    except ValidationError as exc:
        raise PlanError(field_errors_from_pydantic(exc, "hours")) from exc
    return [(h.time, h.wind) for h in parsed]


def window_command(args: argparse.Namespace) -> None:
    from app.services import window as window_service

    plan = profiled(read_plan(args.plan), db_path_of(args))
    if args.hours is not None and (args.models or args.ensemble):
        field = "models" if args.models else "ensemble"
        raise PlanError.single(field, "only with --date (the hours given carry their wind)")
    skies = {}
    if args.hours is not None:
        hours = _hours(args.hours)
    else:
        settings = load_settings()
        hours = window_service.forecast_hours(
            plan,
            args.date,
            base_url=settings.forecast_url,
            timeout_s=settings.forecast_timeout_s,
            models=args.models,
            ensemble=args.ensemble,
            ensemble_url=settings.ensemble_url,
        )
        skies = window_service.sky_hours(
            plan,
            args.date,
            base_url=settings.forecast_url,
            timeout_s=settings.forecast_timeout_s,
        )
    motors = motor_lookup(db_path_of(args))
    answer = window_service.run(plan, hours, motors=motors, skies=skies)
    print_answer(answer, window_table(answer) if args.summary else None)


def model_list(text: str) -> list[str]:
    return [n for n in text.replace(",", " ").split() if n]


def window_table(answer: WindowAnswer) -> str:
    """``rsoplan window --summary``: the day's count, then one row per hour."""
    rows = [("hour (UTC)", "status", "surface wind", "mean landing")]
    for h in answer.hours:
        s = h.surface_wind
        if s.speed_mph is None:
            wind = "unknown"
        else:
            limit = "over" if s.within_limit is False else "within"
            wind = f"{s.speed_mph:.1f} mph ({limit} {s.limit_mph:g})"
        m = h.mean_landing
        landing = "-" if m is None else f"{m.range_m:,.0f} m at {m.bearing_deg:.0f} deg"
        rows.append((f"{h.time:%Y-%m-%d %H:%MZ}", h.status, wind, landing))
    widths = [max(len(row[i]) for row in rows) for i in range(3)]
    lines = [answer.summary]
    for i, row in enumerate(rows):
        cells = [cell.ljust(width) for cell, width in zip(row[:3], widths, strict=True)]
        lines.append("  ".join([*cells, row[3]]))
        groups = answer.hours[i - 1].member_groups if i > 0 else None
        for g in groups or []:
            m = g.mean_landing
            where = "-" if m is None else f"{m.range_m:,.0f} m at {m.bearing_deg:.0f} deg"
            spread = f", spread {g.spread_m:,.0f} m" if g.members > 1 else ""
            lines.append(f"    {g.group} ({g.members}): {where}{spread}")
    return "\n".join(lines)
