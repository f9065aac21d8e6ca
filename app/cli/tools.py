"""``rsoplan ork``, ``rsoplan example`` and ``rsoplan serve``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pydantic import ValidationError

from app.cli.common import EXIT_SERVER_START, UVICORN_STARTUP_FAILURE
from app.errors import (
    PlanError,
    field_errors_from_pydantic,
)
from app.examples import example_plan


def ork_command(args: argparse.Namespace) -> None:
    """``rsoplan ork FILE``: the plan fragment of an OpenRocket file (as POST /api/v1/ork/parse)."""
    from app.services import ork as ork_service

    source = args.file
    try:
        if source == "-":
            data = sys.stdin.buffer.read() if hasattr(sys.stdin, "buffer") else b""
        else:
            with open(source, "rb") as handle:
                data = handle.read(ork_service.fmt.MAX_UNPACKED_BYTES + 1)
    except OSError as exc:
        raise PlanError.single("file", f"cannot read {source}: {exc.strerror}") from exc
    if len(data) > ork_service.fmt.MAX_UNPACKED_BYTES:
        raise PlanError.single("file", f"{source}: larger than an OpenRocket file can be")
    name = "stdin.ork" if source == "-" else Path(source).name
    try:
        answer = ork_service.read(data, name, args.configuration)
    except ork_service.OrkTooLarge as exc:
        raise PlanError.single("file", str(exc)) from exc
    print(json.dumps(answer.model_dump(mode="json"), indent=2))


def example_command(_args: argparse.Namespace) -> None:
    print(json.dumps(example_plan(), indent=2))


def serve_command(args: argparse.Namespace) -> None:
    from app.serve import serve

    try:
        serve(host=args.host, port=args.port, db_path=args.db)
    except ValidationError as exc:  # a setting from RSO_* or the command line
        raise PlanError(field_errors_from_pydantic(exc, "settings")) from exc
    except SystemExit as exc:
        # uvicorn exits 3 when the server does not start (a port in use, an address that
        # cannot be bound); 3 is this program's "outside service unreachable".
        if exc.code != UVICORN_STARTUP_FAILURE:
            raise
        print(
            "error: serve: the server did not start (the log above says why: "
            "a port already in use? choose another with --port or RSO_PORT)",
            file=sys.stderr,
        )
        raise SystemExit(EXIT_SERVER_START) from exc
