"""``rsoplan archive`` (a season's forecast archive) and ``rsoplan season`` (the season
run over it, with a progress bar)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from app.cli.common import (
    db_path_of,
    load_settings,
    motor_lookup,
    progress_bar,
    read_plan,
    read_text,
    write_file,
)
from app.errors import (
    PlanError,
    validate,
)
from app.schemas.plan import Plan


def _write_archive(archive: Any, out: str | None) -> None:
    """The archive's JSON Lines to ``out`` (or stdout); the count and every bad line on
    stderr (named by line number, or by file for a folder)."""
    from app.formats.archive import write_jsonl

    text = write_jsonl(archive.hours)
    if out is None or out == "-":
        sys.stdout.write(text)
    else:
        write_file(out, text, "--output")
    print(
        f"{len(archive.hours)} hours ({archive.sky_hours} with a sky); "
        f"{len(archive.bad)} bad lines",
        file=sys.stderr,
    )
    for note in archive.notes:
        print(f"note: {note}", file=sys.stderr)
    for bad in archive.bad:
        where = f"{bad.source}: " if bad.source else ""
        print(f"bad: {where}line {bad.line}: {bad.message}", file=sys.stderr)


def archive_command(args: argparse.Namespace) -> None:
    from app.formats import archive as archive_format
    from app.services import season_import

    if args.source == "igra2":
        archive = archive_format.parse_igra2(read_text(args.input, "file"))
    elif args.source == "jsonl":
        archive = archive_format.read_jsonl(read_text(args.input, "file"))
    elif args.source == "folder":
        archive = season_import.from_folder(
            Path(args.input),
            args.format,
            altitude_unit=args.altitude_unit,
            speed_unit=args.speed_unit,
        )
    else:
        if args.lat is None or args.lon is None or args.start is None or args.end is None:
            raise PlanError.single("--lat", "open-meteo needs --lat, --lon, --start and --end")
        settings = load_settings()
        archive = season_import.from_open_meteo(
            args.lat,
            args.lon,
            args.start,
            args.end,
            base_url=args.url or settings.historical_forecast_url,
            top_m_amsl=args.top_m,
            elevation_m=args.elevation_m,
        )
    _write_archive(archive, args.output)


def season_command(args: argparse.Namespace) -> None:
    from app.formats.archive import read_jsonl
    from app.services import season

    plan = read_plan(args.plan)
    if args.samples is not None:
        if args.samples < 1:
            raise PlanError.single("--samples", f"{args.samples}: must be 1 or more")
        data = plan.model_dump()
        data["simulation"]["samples"] = args.samples
        plan = validate(Plan, data)
    archive = read_jsonl(read_text(args.archive, "archive"))
    sampling = season.Sampling(every=args.every, daylight_only=args.daylight)
    progress = None if args.quiet else progress_bar("hours")
    common: dict[str, Any] = {
        "sampling": sampling,
        "timezone": args.timezone,
        "bad_lines": archive.bad,
        "chunk_hours": args.chunk_hours,
        "progress": progress,
        "motors": motor_lookup(db_path_of(args)),
    }
    if args.serial:
        answer = season.run_serial(plan, archive.hours, **common)
    else:
        scheduler = args.scheduler or load_settings().dask_scheduler
        with season.dask_client(workers=args.workers, scheduler=scheduler) as client:
            answer = season.run_dask(client, plan, archive.hours, **common)
    if progress is not None:
        print(file=sys.stderr)
    for bad in archive.bad:
        print(f"bad: {args.archive}: line {bad.line}: {bad.message}", file=sys.stderr)
    if args.csv:
        write_file(args.csv, season.to_csv(answer), "--csv")
    print(season.summary_text(answer) if args.summary else json.dumps(answer, indent=1))
