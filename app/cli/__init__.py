"""The command line: ``rsoplan drift/ballistic/assess/window PLAN``, ``wind``, ``ork``,
``archive``, ``season``, ``tiles prepare`` (app/cli/tiles.py), ``example`` and ``serve``.

It calls the same services as the web, so a plan gives the same answer in both. A bad plan
(or wind file, hours file, date) prints one ``error: field: message`` line per error on
stderr and exits with status 2; an outside service that cannot be reached (the forecast of
``rsoplan window --date``) exits with status 3. Nothing is printed on stdout then.
``rsoplan serve`` exits with status 4 when the server cannot start (a port in use).
"""

from __future__ import annotations

import argparse
import sys

from app.cli.common import (
    DB_HELP,
    EXIT_BAD_INPUT,
    EXIT_SERVER_START,
    EXIT_UNAVAILABLE,
    UVICORN_STARTUP_FAILURE,
    format_error,
    motor_lookup,
)
from app.cli.models import run_model
from app.cli.season import archive_command, season_command
from app.cli.tools import example_command, ork_command, serve_command
from app.cli.windows import model_list, parse_day, wind_command, window_command, window_table
from app.errors import (
    PlanError,
    ServiceUnavailable,
)

__all__ = [
    "DB_HELP",
    "EXIT_BAD_INPUT",
    "EXIT_SERVER_START",
    "EXIT_UNAVAILABLE",
    "UVICORN_STARTUP_FAILURE",
    "build_parser",
    "main",
    "motor_lookup",
    "window_table",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rsoplan", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    helps = {
        "drift": "the wind-drift Monte Carlo of the descent",
        "ballistic": "ballistic ranges, range-vs-angle curve and safety-code checks",
        "assess": "drift + ballistic + zones + launch / no-launch decision",
    }
    for name, text in helps.items():
        p = sub.add_parser(name, help=text)
        p.add_argument("plan", help="plan JSON file, '-' for stdin, or 'example'")
        p.add_argument("--summary", action="store_true", help="a short human summary")
        if name != "drift":
            p.add_argument("--db", metavar="FILE", default=None, help=DB_HELP)
        if name == "assess":
            p.add_argument(
                "--geojson", metavar="FILE", help="write the zones as GeoJSON (lon/lat or metres)"
            )
            p.add_argument(
                "--kml", metavar="FILE", help="write the zones as KML (needs site.lat, site.lon)"
            )
        p.set_defaults(func=run_model)

    from app.services.wind import FORMATS

    wind = sub.add_parser(
        "wind",
        help="parse a wind file into the plan's wind block (as POST /api/v1/wind/parse)",
        description="Formats: " + "; ".join(f"{k}: {v}" for k, v in FORMATS.items()),
    )
    wind.add_argument("format", metavar="FORMAT", help=" | ".join(FORMATS))
    wind.add_argument("file", metavar="FILE", help="the wind file, or '-' for stdin")
    wind.add_argument("--station", default=None, help="station (FB: required; others: a label)")
    wind.add_argument(
        "--date",
        type=parse_day,
        default=None,
        help="YYYY-MM-DD: dates an F214 window without a date, an FB bulletin's day",
    )
    wind.add_argument("--altitude-unit", choices=("ft", "m"), default=None, help="CSV only")
    wind.add_argument(
        "--speed-unit", choices=("kt", "mph", "ms", "kmh"), default=None, help="CSV only"
    )
    wind.set_defaults(func=wind_command)

    window = sub.add_parser(
        "window", help="the decision and green zone for each hour of a day (launch window)"
    )
    window.add_argument("plan", help="plan JSON file, '-' for stdin, or 'example'")
    when = window.add_mutually_exclusive_group(required=True)
    when.add_argument(
        "--date",
        type=parse_day,
        default=None,
        help="YYYY-MM-DD: fetch the day's forecast for site.lat/lon (RSO_FORECAST_URL)",
    )
    when.add_argument(
        "--hours",
        metavar="FILE",
        default=None,
        help="JSON list of {time, wind} (as POST /api/v1/window takes, or the answer of "
        "POST /api/v1/wind/forecast)",
    )
    members = window.add_mutually_exclusive_group()
    members.add_argument(
        "--models",
        type=model_list,
        default=None,
        metavar="A,B,...",
        help="with --date: several forecast models (e.g. ecmwf_ifs025,gfs_seamless), one "
        "member each: each model's mean landing per hour",
    )
    members.add_argument(
        "--ensemble",
        default=None,
        help="with --date: gfs05 (31 members) or ecmwf_ifs025 (51) from RSO_ENSEMBLE_URL",
    )
    window.add_argument(
        "--summary", action="store_true", help="one line per hour (and one per model)"
    )
    window.add_argument("--db", metavar="FILE", default=None, help=DB_HELP)
    window.set_defaults(func=window_command)

    ork = sub.add_parser(
        "ork",
        help="read an OpenRocket .ork file into a plan fragment (as POST /api/v1/ork/parse)",
    )
    ork.add_argument("file", metavar="FILE", help="the .ork file (ZIP, GZIP or XML), '-' for stdin")
    ork.add_argument(
        "--configuration",
        metavar="NAME",
        default=None,
        help="the motor configuration to read, by name or id (default: the file's selected one)",
    )
    ork.set_defaults(func=ork_command)
    arch = sub.add_parser(
        "archive",
        help="write a weather archive (JSON Lines of {time, wind}) for `rsoplan season`",
        description="Sources: igra2 FILE (a NOAA IGRA2 station file); folder DIR --format "
        "wyoming|wyoming_csv|csv (one profile per file); open-meteo --lat --lon --start --end "
        "(the Open-Meteo historical forecast API, RSO_HISTORICAL_FORECAST_URL); jsonl FILE "
        "(check and re-write an archive). Bad lines are named on stderr (docs/season.md).",
    )
    arch.add_argument("source", choices=("igra2", "folder", "open-meteo", "jsonl"))
    arch.add_argument("input", nargs="?", default="-", help="file or folder ('-': stdin)")
    arch.add_argument("-o", "--output", default=None, help="the JSON Lines file (default stdout)")
    arch.add_argument("--format", default="wyoming", help="folder: wyoming, wyoming_csv or csv")
    arch.add_argument("--altitude-unit", choices=("ft", "m"), default=None, help="CSV only")
    arch.add_argument(
        "--speed-unit", choices=("kt", "mph", "ms", "kmh"), default=None, help="CSV only"
    )
    arch.add_argument("--lat", type=float, default=None, help="open-meteo: degrees north")
    arch.add_argument("--lon", type=float, default=None, help="open-meteo: degrees east")
    arch.add_argument("--start", type=parse_day, default=None, help="open-meteo: YYYY-MM-DD")
    arch.add_argument("--end", type=parse_day, default=None, help="open-meteo: YYYY-MM-DD")
    arch.add_argument("--top-m", type=float, default=None, help="open-meteo: top AMSL (m)")
    arch.add_argument("--elevation-m", type=float, default=None, help="open-meteo: site AMSL")
    arch.add_argument("--url", default=None, help="open-meteo: the API's URL")
    arch.set_defaults(func=archive_command)

    seas = sub.add_parser(
        "season",
        help="assess every hour of a weather archive on Dask: go / no go by month x hour",
    )
    seas.add_argument("plan", help="plan JSON file, '-' for stdin, or 'example'")
    seas.add_argument("--archive", required=True, metavar="HOURS.jsonl", help="JSON Lines")
    seas.add_argument(
        "--workers",
        type=int,
        default=None,
        help="LocalCluster worker processes (default: one per core)",
    )
    seas.add_argument(
        "--scheduler", default=None, help="tcp://host:8786 of a Dask cluster (RSO_DASK_SCHEDULER)"
    )
    seas.add_argument("--serial", action="store_true", help="no Dask: run in this process")
    seas.add_argument("--every", type=int, default=1, help="assess every Nth hour")
    seas.add_argument("--daylight", action="store_true", help="only hours with the sun up")
    seas.add_argument("--timezone", default=None, help="the site's IANA timezone (local hours)")
    seas.add_argument("--samples", type=int, default=None, help="samples per hour (plan's)")
    seas.add_argument("--chunk-hours", type=int, default=48, help="hours per Dask task")
    seas.add_argument("--csv", metavar="FILE", default=None, help="write month x hour as CSV")
    seas.add_argument("--summary", action="store_true", help="one line instead of the JSON")
    seas.add_argument("--quiet", action="store_true", help="no progress bar")
    seas.add_argument("--db", metavar="FILE", default=None, help=DB_HELP)
    seas.set_defaults(func=season_command)

    from app.cli.tiles import add_parser as add_tiles_parser

    add_tiles_parser(sub)  # rsoplan tiles prepare (app/cli/tiles.py)

    ex = sub.add_parser("example", help="print the built-in example plan")
    ex.set_defaults(func=example_command)
    serve = sub.add_parser("serve", help="run the web app")
    serve.add_argument("--host", default=None, help="address (default RSO_HOST or 127.0.0.1)")
    serve.add_argument("--port", type=int, default=None, help="port (default RSO_PORT or 8000)")
    serve.add_argument("--db", default=None, help="SQLite file (default RSO_DB_PATH)")
    serve.set_defaults(func=serve_command)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except PlanError as exc:
        for err in exc.errors:
            print(format_error(err), file=sys.stderr)
        return EXIT_BAD_INPUT
    except ServiceUnavailable as exc:
        print(f"error: service unavailable: {exc}", file=sys.stderr)
        return EXIT_UNAVAILABLE
    return 0
