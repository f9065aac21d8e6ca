"""The command line: ``rsoplan drift/ballistic/assess PLAN``, ``example`` and ``serve``.

It calls the same services as the web, so a plan gives the same answer in both. A bad plan
prints one ``field: message`` line per error on stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from app.errors import FieldError, PlanError
from app.examples import example_plan
from app.schemas.plan import Plan
from app.web.errors import field_errors_from_pydantic

EXIT_BAD_INPUT = 2


def _read_plan(source: str) -> Plan:
    """A plan from a file, ``-`` (stdin) or ``example`` (the built-in example)."""
    if source == "example":
        data: Any = example_plan()
    else:
        try:
            text = sys.stdin.read() if source == "-" else Path(source).read_text("utf-8")
        except OSError as exc:
            raise PlanError.single("plan", f"cannot read {source}: {exc.strerror}") from exc
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise PlanError.single(
                "plan", f"not JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
            ) from exc
    try:
        return Plan.model_validate(data)
    except ValidationError as exc:
        raise PlanError(field_errors_from_pydantic(exc.errors())) from exc


def _service(name: str) -> Any:
    return importlib.import_module(f"app.services.{name}")


def _print_answer(answer: BaseModel, summary: str | None) -> None:
    if summary is not None:
        print(summary)
    else:
        print(answer.model_dump_json(indent=2))


def _run_model(args: argparse.Namespace) -> None:
    plan = _read_plan(args.plan)
    service = _service(args.command)
    answer = service.run(plan)
    _print_answer(answer, service.summary(answer) if args.summary else None)
    if args.command == "assess":
        if args.geojson:
            Path(args.geojson).write_text(json.dumps(service.zones_geojson(answer), indent=2))
        if args.kml:
            Path(args.kml).write_text(service.zones_kml(answer), encoding="utf-8")


def _example(_args: argparse.Namespace) -> None:
    print(json.dumps(example_plan(), indent=2))


def _serve(args: argparse.Namespace) -> None:
    from app.serve import serve

    serve(host=args.host, port=args.port, db_path=args.db)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rsoplan", description=__doc__)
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
        if name == "assess":
            p.add_argument("--geojson", metavar="FILE", help="write the zones as GeoJSON")
            p.add_argument("--kml", metavar="FILE", help="write the zones as KML")
        p.set_defaults(func=_run_model)
    ex = sub.add_parser("example", help="print the built-in example plan")
    ex.set_defaults(func=_example)
    serve = sub.add_parser("serve", help="run the web app")
    serve.add_argument("--host", default=None, help="address (default RSO_HOST or 127.0.0.1)")
    serve.add_argument("--port", type=int, default=None, help="port (default RSO_PORT or 8000)")
    serve.add_argument("--db", default=None, help="SQLite file (default RSO_DB_PATH)")
    serve.set_defaults(func=_serve)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except PlanError as exc:
        for err in exc.errors:
            print(_format_error(err), file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


def _format_error(err: FieldError) -> str:
    return f"error: {err.field}: {err.message}"


if __name__ == "__main__":
    sys.exit(main())
