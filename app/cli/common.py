"""What every command shares: exit codes, reading a plan or a file named on the command
line, the app's settings and database, printing an answer, writing a file, a progress bar."""

from __future__ import annotations

import argparse
import sqlite3
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from app import jsonsafe
from app.config import Settings, get_settings
from app.errors import (
    FieldError,
    PlanError,
    field_errors_from_pydantic,
    validate,
)
from app.examples import example_plan
from app.schemas.plan import Plan
from app.services.ballistic import MotorLookup
from app.store import Store

EXIT_BAD_INPUT = 2
EXIT_UNAVAILABLE = 3
EXIT_SERVER_START = 4
UVICORN_STARTUP_FAILURE = 3  # uvicorn.main.STARTUP_FAILURE


def read_text(source: str, field: str) -> str:
    """The text of a file or of stdin (``-``): UTF-8 (with or without a BOM), else Latin-1."""
    try:
        if source != "-":
            data = Path(source).read_bytes()
        elif hasattr(sys.stdin, "buffer"):
            data = sys.stdin.buffer.read()
        else:  # a text stream without bytes under it (an embedding program's StringIO)
            return str(sys.stdin.read())
    except OSError as exc:
        raise PlanError.single(field, f"cannot read {source}: {exc.strerror}") from exc
    return jsonsafe.decode_upload(data, field, f"{source}: a JSON or wind text file")


def read_json(source: str, field: str, prefix: str = "") -> Any:
    return jsonsafe.loads(read_text(source, field), field, prefix)


def read_plan(source: str) -> Plan:
    """A plan from a file, ``-`` (stdin) or ``example`` (the built-in example)."""
    data: Any = example_plan() if source == "example" else read_json(source, "plan")
    return validate(Plan, data)


def load_settings(**overrides: object) -> Settings:
    """The app's settings (RSO_* variables, then ``overrides``); a bad one is a PlanError
    naming it."""
    try:
        return get_settings(**overrides)
    except ValidationError as exc:
        raise PlanError(field_errors_from_pydantic(exc, "settings")) from exc


def db_path_of(args: argparse.Namespace) -> Path:
    return Path(args.db) if getattr(args, "db", None) else load_settings().db_path


def motor_lookup(path: Path) -> MotorLookup:
    """Uploaded motors (``motor.motor_id``) read from the app's SQLite file at ``path``.

    The file is opened only when a plan names an uploaded motor, and only read: a missing
    file is not created (and not migrated), it is an error naming ``motor.motor_id``.
    """

    def lookup(motor_id: str) -> str | None:
        where = f"{path} (RSO_DB_PATH or --db)"
        if not path.is_file():
            raise PlanError.single(
                "motor.motor_id",
                f"{motor_id!r} names an uploaded motor, but there is no database at {where}: "
                "point --db at the app's database, or give the motor as motor.eng text",
            )
        try:
            text = Store(path).get_motor(motor_id)
        except sqlite3.Error as exc:
            raise PlanError.single(
                "motor.motor_id", f"cannot read the uploaded motors from {where}: {exc}"
            ) from exc
        if text is None:
            raise PlanError.single(
                "motor.motor_id", f"no uploaded motor {motor_id!r} in the database at {where}"
            )
        return text

    return lookup


def service_module(name: str) -> Any:
    # Imported when a model runs: `rsoplan example` and `--help` need none of them.
    from app.services import assess, ballistic, drift

    return {"assess": assess, "ballistic": ballistic, "drift": drift}[name]


def print_answer(answer: BaseModel, summary: str | None) -> None:
    if summary is not None:
        print(summary)
    else:
        print(answer.model_dump_json(indent=2))


def write_file(path: str, text: str, option: str) -> None:
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise PlanError.single(option, f"cannot write {path}: {exc.strerror}") from exc


DB_HELP = "SQLite file of the app, for uploaded motors (motor.motor_id); default RSO_DB_PATH"


def format_error(err: FieldError) -> str:
    return f"error: {err.field}: {err.message}"


def progress_bar(unit: str, grouping: str = "") -> Callable[[int, int, float | None], None]:
    """A progress report for a long command: ``[####......] done/total unit, N s left`` on
    stderr, redrawn on one line (the command ends it with a newline). ``grouping``: the
    numbers' format (``","``: thousands separated)."""

    def draw(done: int, total: int, left_s: float | None) -> None:
        width = 30
        filled = int(width * done / total) if total else width
        eta = "" if left_s is None else f", {left_s:.0f} s left"
        bar = "#" * filled + "." * (width - filled)
        counts = f"{done:{grouping}}/{total:{grouping}}"
        print(f"\r[{bar}] {counts} {unit}{eta}", end="", file=sys.stderr, flush=True)

    return draw
