"""``rsoplan drift/ballistic/assess PLAN``: one model run, the plan's error profile applied."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from app.cli.common import (
    db_path_of,
    motor_lookup,
    print_answer,
    read_plan,
    service_module,
    write_file,
)
from app.errors import (
    PlanError,
)
from app.schemas.plan import Plan
from app.store import Store


def profiled(plan: Plan, path: Path) -> Plan:
    """The plan with its named error profile (simulation.error_profile) from the app's
    database at ``path`` (only read; a missing file is an error naming the field)."""
    if plan.simulation.error_profile is None:
        return plan
    from app.services.error_profiles import apply_error_profile

    if not path.is_file():
        raise PlanError.single(
            "simulation.error_profile",
            f"names a saved error profile, but there is no database at {path} "
            "(RSO_DB_PATH or --db)",
        )
    return apply_error_profile(Store(path), plan)


def run_model(args: argparse.Namespace) -> None:
    plan = profiled(read_plan(args.plan), db_path_of(args))
    service = service_module(args.command)
    answer = service.run(plan, motors=motor_lookup(db_path_of(args)))
    exports: list[tuple[str, str, str, str]] = []
    if args.command == "assess":
        # Both exports are made before anything is written or printed: a plan that cannot
        # be exported (KML without the site's lat/lon) leaves no half-written files.
        if args.geojson:
            text = json.dumps(service.zones_geojson(answer), indent=2)
            frame = (
                "lon/lat, RFC 7946"
                if answer.frame == "lonlat"
                else "local metres east/north of the site: it has no lat/lon; not RFC 7946"
            )
            exports.append((args.geojson, text, "--geojson", frame))
        if args.kml:
            exports.append((args.kml, service.zones_kml(answer), "--kml", "lon/lat"))
    for path, text, option, _frame in exports:
        write_file(path, text, option)
    for path, _text, _option, frame in exports:
        print(f"wrote {path} ({frame})", file=sys.stderr)
    print_answer(answer, service.summary(answer) if args.summary else None)
