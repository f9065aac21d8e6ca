"""The SQLite store: saved motors, rockets, sites, plans, assessments and the decision record.

Plain ``sqlite3`` in one module. Why these choices:

- One connection per operation (FastAPI runs sync routes in threads; a connection is cheap
  and never shared between threads), each with foreign keys on and a busy timeout, so two
  writers wait for each other instead of failing.
- WAL mode with ``synchronous=FULL``: a committed write survives a power cut, readers never
  block the writer, and a crash in the middle of a write leaves the last committed state.
- Every write is one ``BEGIN IMMEDIATE`` transaction: all of it lands or none of it does.
- The schema version is ``PRAGMA user_version``; :data:`MIGRATIONS` is the list of forward
  steps, step ``n`` taking a database from version ``n`` to ``n + 1``, each in one
  transaction. A database newer than this code is refused, never downgraded.
- Decisions (and the assessments they rest on) are append-only: triggers make SQLite itself
  refuse an UPDATE or DELETE, so not even a hand-typed SQL statement can rewrite the record.
"""

from __future__ import annotations

import json
import sqlite3
import uuid
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

BUSY_TIMEOUT_MS = 15_000

# Step n takes the schema from version n to n + 1. Never edit a released step: add one.
MIGRATIONS: list[tuple[str, ...]] = [
    # 0 -> 1: uploaded motors (RASP .eng text), for the ballistic model.
    (
        """CREATE TABLE motors (
            id TEXT PRIMARY KEY,
            designation TEXT NOT NULL,
            eng TEXT NOT NULL,
            created_at TEXT NOT NULL
        )""",
    ),
]


class StoreError(RuntimeError):
    """The database file cannot be used (for example, it is newer than this program)."""


class Conflict(ValueError):
    """A write that the record refuses (for example, superseding a decision twice)."""


def now_utc() -> str:
    """The time now as ISO 8601 UTC with microseconds: sorts as text, reads as a time."""
    return datetime.now(UTC).isoformat(timespec="microseconds").replace("+00:00", "Z")


def new_id() -> str:
    return uuid.uuid4().hex


def canonical_json(value: Any) -> str:
    """One text for one value (sorted keys, no spaces, no NaN), so answers compare as bytes."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)


def schema_version(conn: sqlite3.Connection) -> int:
    version: int = conn.execute("PRAGMA user_version").fetchone()[0]
    return version


def migrate(conn: sqlite3.Connection, target: int | None = None) -> int:
    """Apply the forward steps up to ``target`` (default: the latest); return the version.

    Each step and its new ``user_version`` are one transaction (``user_version`` lives in
    the file header and rolls back with the rest), so a crash leaves a whole version.
    """
    latest = len(MIGRATIONS)
    target = latest if target is None else target
    current = schema_version(conn)
    if current > latest:
        raise StoreError(
            f"the database is at schema version {current}, newer than this program "
            f"(version {latest}); use a newer RSO Planner or another RSO_DB_PATH"
        )
    for step in range(current, target):
        conn.execute("BEGIN IMMEDIATE")
        try:
            for statement in MIGRATIONS[step]:
                conn.execute(statement)
            conn.execute(f"PRAGMA user_version = {step + 1}")
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        conn.execute("COMMIT")
    return schema_version(conn)


def connect(path: Path) -> sqlite3.Connection:
    """A connection in autocommit mode (we write BEGIN/COMMIT ourselves) with our pragmas."""
    conn = sqlite3.connect(path, isolation_level=None, timeout=BUSY_TIMEOUT_MS / 1000)
    conn.row_factory = sqlite3.Row
    conn.execute("PRAGMA foreign_keys = ON")
    conn.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    conn.execute("PRAGMA synchronous = FULL")
    return conn


@dataclass(frozen=True)
class MotorRow:
    id: str
    designation: str
    eng: str
    created_at: str


class Store:
    """The app's database. Build it with :meth:`open`; it holds only the path."""

    def __init__(self, path: Path) -> None:
        self.path = path

    @classmethod
    def open(cls, path: Path | str) -> Store:
        """Create the file if needed, switch it to WAL and migrate it to the latest schema."""
        path = Path(path)
        if path.parent and not path.parent.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
        conn = connect(path)
        try:
            mode = conn.execute("PRAGMA journal_mode = WAL").fetchone()[0]
            if str(mode).lower() != "wal":
                raise StoreError(f"cannot switch {path} to WAL mode (got {mode!r})")
            migrate(conn)
        finally:
            conn.close()
        return cls(path)

    def close(self) -> None:
        """Fold the write-ahead log back into the file (connections are per operation)."""
        conn = connect(self.path)
        try:
            conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        finally:
            conn.close()

    # -- connections -------------------------------------------------------------------

    @contextmanager
    def reading(self) -> Iterator[sqlite3.Connection]:
        """A connection for reads; a multi-statement read sees one snapshot."""
        conn = connect(self.path)
        try:
            conn.execute("BEGIN")
            yield conn
            conn.execute("COMMIT")
        finally:
            conn.close()

    @contextmanager
    def writing(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: committed if the block ends, rolled back if it raises."""
        conn = connect(self.path)
        try:
            # IMMEDIATE takes the write lock now, so two writers queue (busy timeout)
            # instead of one failing half-way with "database is locked".
            conn.execute("BEGIN IMMEDIATE")
            try:
                yield conn
            except BaseException:
                conn.execute("ROLLBACK")
                raise
            conn.execute("COMMIT")
        finally:
            conn.close()

    # -- motors ------------------------------------------------------------------------

    def add_motor(self, designation: str, eng_text: str) -> str:
        """Save an uploaded motor (its RASP .eng text); return its id."""
        motor_id = new_id()
        with self.writing() as conn:
            conn.execute(
                "INSERT INTO motors (id, designation, eng, created_at) VALUES (?, ?, ?, ?)",
                (motor_id, designation, eng_text, now_utc()),
            )
        return motor_id

    def get_motor(self, motor_id: str) -> str | None:
        """The .eng text of a saved motor, or None when the id names nothing."""
        with self.reading() as conn:
            row = conn.execute("SELECT eng FROM motors WHERE id = ?", (motor_id,)).fetchone()
        return None if row is None else str(row["eng"])

    def get_motor_row(self, motor_id: str) -> MotorRow | None:
        with self.reading() as conn:
            row = conn.execute("SELECT * FROM motors WHERE id = ?", (motor_id,)).fetchone()
        return None if row is None else MotorRow(**dict(row))

    def list_motors(self) -> Sequence[MotorRow]:
        with self.reading() as conn:
            rows = conn.execute("SELECT * FROM motors ORDER BY created_at, rowid").fetchall()
        return [MotorRow(**dict(r)) for r in rows]
