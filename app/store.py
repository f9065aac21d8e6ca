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
from collections.abc import Callable, Iterator, Sequence
from contextlib import closing, contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")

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
    # 1 -> 2: the data pack (rockets, sites, plans) and the day-of record (assessments,
    # decisions), append-only by trigger.
    (
        """CREATE TABLE rockets (
            id TEXT PRIMARY KEY,
            name TEXT NOT NULL,
            rocket_json TEXT NOT NULL,
            created_at TEXT NOT NULL
        )""",
        """CREATE TABLE sites (
            id TEXT PRIMARY KEY,
            name TEXT NOT NULL,
            site_json TEXT NOT NULL,
            features_json TEXT,
            created_at TEXT NOT NULL
        )""",
        """CREATE TABLE plans (
            id TEXT PRIMARY KEY,
            name TEXT NOT NULL,
            plan_json TEXT NOT NULL,
            created_at TEXT NOT NULL,
            imported_from TEXT,
            imported_at TEXT
        )""",
        """CREATE TABLE assessments (
            id TEXT PRIMARY KEY,
            plan_id TEXT NOT NULL REFERENCES plans (id),
            wind_json TEXT NOT NULL,
            wind_source TEXT,
            valid_from TEXT,
            valid_to TEXT,
            launch_time TEXT,
            input_json TEXT NOT NULL,
            answer_json TEXT NOT NULL,
            model_status TEXT,
            seed INTEGER NOT NULL,
            model_version TEXT NOT NULL,
            created_at TEXT NOT NULL
        )""",
        "CREATE INDEX assessments_by_plan ON assessments (plan_id, created_at)",
        """CREATE TABLE decisions (
            id TEXT PRIMARY KEY,
            assessment_id TEXT NOT NULL REFERENCES assessments (id),
            status TEXT NOT NULL CHECK (status IN ('go', 'no_go')),
            name TEXT NOT NULL CHECK (length(trim(name)) > 0),
            role TEXT NOT NULL CHECK (length(trim(role)) > 0),
            note TEXT NOT NULL DEFAULT '',
            supersedes TEXT UNIQUE REFERENCES decisions (id),
            recorded_at TEXT NOT NULL
        )""",
        "CREATE INDEX decisions_by_assessment ON decisions (assessment_id, recorded_at)",
        """CREATE TRIGGER decisions_never_updated BEFORE UPDATE ON decisions
        BEGIN
            SELECT RAISE(ABORT, 'decisions are append-only: record a new one that supersedes it');
        END""",
        """CREATE TRIGGER decisions_never_deleted BEFORE DELETE ON decisions
        BEGIN
            SELECT RAISE(ABORT, 'decisions are append-only: they are never deleted');
        END""",
        """CREATE TRIGGER assessments_never_updated BEFORE UPDATE ON assessments
        BEGIN
            SELECT RAISE(ABORT, 'assessments are append-only: run a new one');
        END""",
        """CREATE TRIGGER assessments_never_deleted BEFORE DELETE ON assessments
        BEGIN
            SELECT RAISE(ABORT, 'assessments are append-only: they are never deleted');
        END""",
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


@dataclass(frozen=True)
class RocketRow:
    id: str
    name: str
    rocket: dict[str, Any]
    created_at: str


@dataclass(frozen=True)
class SiteRow:
    id: str
    name: str
    site: dict[str, Any]
    features: dict[str, Any] | None
    created_at: str


@dataclass(frozen=True)
class PlanRow:
    id: str
    name: str
    plan: dict[str, Any]
    created_at: str
    imported_from: str | None
    imported_at: str | None
    assessment_count: int = 0


@dataclass(frozen=True)
class AssessmentRow:
    """A stage-2 run. ``answer_json`` is kept as stored (canonical JSON) to compare bytes."""

    id: str
    plan_id: str
    wind: dict[str, Any]
    wind_source: str | None
    valid_from: str | None
    valid_to: str | None
    launch_time: str | None
    input: dict[str, Any]
    answer_json: str
    model_status: str | None
    seed: int
    model_version: str
    created_at: str

    @property
    def answer(self) -> dict[str, Any]:
        answer: dict[str, Any] = json.loads(self.answer_json)
        return answer


@dataclass(frozen=True)
class NewAssessment:
    """What a stage-2 run adds (the store gives it an id and a time)."""

    wind: dict[str, Any]
    wind_source: str | None
    valid_from: str | None
    valid_to: str | None
    launch_time: str | None
    input: dict[str, Any]
    answer: dict[str, Any]
    model_status: str | None
    seed: int
    model_version: str
    created_at: str | None = None


@dataclass(frozen=True)
class DecisionRow:
    id: str
    assessment_id: str
    status: str
    name: str
    role: str
    note: str
    supersedes: str | None
    recorded_at: str


@dataclass(frozen=True)
class ImportedPlan:
    """A whole exported plan, checked, ready to be written in one transaction.

    Ids inside are the exporting machine's; the import gives the plan, its assessments and
    its decisions new ones and rewrites the references between them.
    """

    name: str
    plan: dict[str, Any]
    created_at: str
    original_id: str
    assessments: list[tuple[str, NewAssessment]]
    decisions: list[DecisionRow]
    motors: list[MotorRow]


def _loads(text: str | None) -> Any:
    return None if text is None else json.loads(text)


def _motor(row: sqlite3.Row) -> MotorRow:
    return MotorRow(**dict(row))


def _rocket(row: sqlite3.Row) -> RocketRow:
    return RocketRow(row["id"], row["name"], _loads(row["rocket_json"]), row["created_at"])


def _site(row: sqlite3.Row) -> SiteRow:
    return SiteRow(
        row["id"],
        row["name"],
        _loads(row["site_json"]),
        _loads(row["features_json"]),
        row["created_at"],
    )


def _plan(row: sqlite3.Row) -> PlanRow:
    keys = row.keys()
    return PlanRow(
        id=row["id"],
        name=row["name"],
        plan=_loads(row["plan_json"]),
        created_at=row["created_at"],
        imported_from=row["imported_from"],
        imported_at=row["imported_at"],
        assessment_count=row["assessment_count"] if "assessment_count" in keys else 0,
    )


def _assessment(row: sqlite3.Row) -> AssessmentRow:
    return AssessmentRow(
        id=row["id"],
        plan_id=row["plan_id"],
        wind=_loads(row["wind_json"]),
        wind_source=row["wind_source"],
        valid_from=row["valid_from"],
        valid_to=row["valid_to"],
        launch_time=row["launch_time"],
        input=_loads(row["input_json"]),
        answer_json=row["answer_json"],
        model_status=row["model_status"],
        seed=row["seed"],
        model_version=row["model_version"],
        created_at=row["created_at"],
    )


def _decision(row: sqlite3.Row) -> DecisionRow:
    return DecisionRow(**dict(row))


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
        conn: sqlite3.Connection | None = None
        try:
            conn = connect(path)
            mode = conn.execute("PRAGMA journal_mode = WAL").fetchone()[0]
        except sqlite3.Error as exc:
            if conn is not None:
                conn.close()
            raise StoreError(
                f"cannot use {path} as the database ({exc}): it is not an RSO Planner "
                "database, or it is damaged or unreadable; set RSO_DB_PATH to another file"
            ) from exc
        try:
            if str(mode).lower() != "wal":
                raise StoreError(f"cannot switch {path} to WAL mode (got {mode!r})")
            migrate(conn)
        finally:
            conn.close()
        return cls(path)

    def close(self) -> None:
        """Fold the write-ahead log back into the file (connections are per operation)."""
        with closing(connect(self.path)) as conn:
            conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")

    # -- connections -------------------------------------------------------------------

    @contextmanager
    def reading(self) -> Iterator[sqlite3.Connection]:
        """A connection for reads; a multi-statement read sees one snapshot."""
        with closing(connect(self.path)) as conn:
            conn.execute("BEGIN")
            yield conn
            conn.execute("COMMIT")

    @contextmanager
    def writing(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: committed if the block ends, rolled back if it raises."""
        with closing(connect(self.path)) as conn:
            # IMMEDIATE takes the write lock now, so two writers queue (busy timeout)
            # instead of one failing half-way with "database is locked".
            conn.execute("BEGIN IMMEDIATE")
            try:
                yield conn
            except BaseException:
                conn.execute("ROLLBACK")
                raise
            conn.execute("COMMIT")

    def _one(self, sql: str, params: Sequence[Any], make: Callable[[sqlite3.Row], T]) -> T | None:
        """The one row a read finds, made into ``make(row)``; None when it finds none."""
        with self.reading() as conn:
            row = conn.execute(sql, params).fetchone()
        return None if row is None else make(row)

    def _all(self, sql: str, params: Sequence[Any], make: Callable[[sqlite3.Row], T]) -> list[T]:
        """Every row a read finds, each made into ``make(row)``."""
        with self.reading() as conn:
            rows = conn.execute(sql, params).fetchall()
        return [make(r) for r in rows]

    # -- motors ------------------------------------------------------------------------

    def add_motor(self, designation: str, eng_text: str) -> str:
        """Save an uploaded motor (its RASP .eng text); return its id."""
        row = MotorRow(new_id(), designation, eng_text, now_utc())
        with self.writing() as conn:
            self._insert_motor(conn, row)
        return row.id

    @staticmethod
    def _insert_motor(conn: sqlite3.Connection, row: MotorRow) -> None:
        conn.execute(
            "INSERT INTO motors (id, designation, eng, created_at) VALUES (?, ?, ?, ?)",
            (row.id, row.designation, row.eng, row.created_at),
        )

    def get_motor(self, motor_id: str) -> str | None:
        """The .eng text of a saved motor, or None when the id names nothing."""
        return self._one("SELECT eng FROM motors WHERE id = ?", (motor_id,), lambda r: str(r[0]))

    def get_motor_row(self, motor_id: str) -> MotorRow | None:
        return self._one("SELECT * FROM motors WHERE id = ?", (motor_id,), _motor)

    def list_motors(self) -> Sequence[MotorRow]:
        return self._all("SELECT * FROM motors ORDER BY created_at, rowid", (), _motor)

    # -- rockets and sites -------------------------------------------------------------

    def add_rocket(self, name: str, rocket: dict[str, Any]) -> RocketRow:
        row = RocketRow(new_id(), name, rocket, now_utc())
        with self.writing() as conn:
            conn.execute(
                "INSERT INTO rockets (id, name, rocket_json, created_at) VALUES (?, ?, ?, ?)",
                (row.id, row.name, canonical_json(rocket), row.created_at),
            )
        return row

    def get_rocket(self, rocket_id: str) -> RocketRow | None:
        return self._one("SELECT * FROM rockets WHERE id = ?", (rocket_id,), _rocket)

    def list_rockets(self) -> list[RocketRow]:
        return self._all("SELECT * FROM rockets ORDER BY created_at, rowid", (), _rocket)

    def add_site(self, name: str, site: dict[str, Any], features: dict[str, Any] | None) -> SiteRow:
        row = SiteRow(new_id(), name, site, features, now_utc())
        with self.writing() as conn:
            conn.execute(
                "INSERT INTO sites (id, name, site_json, features_json, created_at)"
                " VALUES (?, ?, ?, ?, ?)",
                (
                    row.id,
                    name,
                    canonical_json(site),
                    None if features is None else canonical_json(features),
                    row.created_at,
                ),
            )
        return row

    def get_site(self, site_id: str) -> SiteRow | None:
        return self._one("SELECT * FROM sites WHERE id = ?", (site_id,), _site)

    def list_sites(self) -> list[SiteRow]:
        return self._all("SELECT * FROM sites ORDER BY created_at, rowid", (), _site)

    # -- plans (stage 1) ---------------------------------------------------------------

    def add_plan(self, name: str, plan: dict[str, Any]) -> PlanRow:
        row = PlanRow(new_id(), name, plan, now_utc(), None, None)
        with self.writing() as conn:
            conn.execute(
                "INSERT INTO plans (id, name, plan_json, created_at) VALUES (?, ?, ?, ?)",
                (row.id, name, canonical_json(plan), row.created_at),
            )
        return row

    _PLAN_WITH_COUNT = (
        "SELECT p.*, (SELECT count(*) FROM assessments a WHERE a.plan_id = p.id)"
        " AS assessment_count FROM plans p"
    )

    def get_plan(self, plan_id: str) -> PlanRow | None:
        return self._one(self._PLAN_WITH_COUNT + " WHERE p.id = ?", (plan_id,), _plan)

    def list_plans(self) -> list[PlanRow]:
        return self._all(self._PLAN_WITH_COUNT + " ORDER BY p.created_at, p.rowid", (), _plan)

    # -- assessments (stage 2) ---------------------------------------------------------

    def add_assessment(self, plan_id: str, new: NewAssessment) -> AssessmentRow:
        with self.writing() as conn:
            return self._insert_assessment(conn, plan_id, new_id(), new)

    @staticmethod
    def _insert_assessment(
        conn: sqlite3.Connection, plan_id: str, assessment_id: str, new: NewAssessment
    ) -> AssessmentRow:
        answer_json = canonical_json(new.answer)
        created_at = new.created_at or now_utc()
        conn.execute(
            "INSERT INTO assessments (id, plan_id, wind_json, wind_source, valid_from,"
            " valid_to, launch_time, input_json, answer_json, model_status, seed,"
            " model_version, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (
                assessment_id,
                plan_id,
                canonical_json(new.wind),
                new.wind_source,
                new.valid_from,
                new.valid_to,
                new.launch_time,
                canonical_json(new.input),
                answer_json,
                new.model_status,
                new.seed,
                new.model_version,
                created_at,
            ),
        )
        return AssessmentRow(
            id=assessment_id,
            plan_id=plan_id,
            wind=new.wind,
            wind_source=new.wind_source,
            valid_from=new.valid_from,
            valid_to=new.valid_to,
            launch_time=new.launch_time,
            input=new.input,
            answer_json=answer_json,
            model_status=new.model_status,
            seed=new.seed,
            model_version=new.model_version,
            created_at=created_at,
        )

    def get_assessment(self, assessment_id: str) -> AssessmentRow | None:
        return self._one("SELECT * FROM assessments WHERE id = ?", (assessment_id,), _assessment)

    def list_assessments(self, plan_id: str) -> list[AssessmentRow]:
        return self._all(
            "SELECT * FROM assessments WHERE plan_id = ? ORDER BY created_at, rowid",
            (plan_id,),
            _assessment,
        )

    def latest_assessment(self, plan_id: str) -> AssessmentRow | None:
        return self._one(
            "SELECT * FROM assessments WHERE plan_id = ?"
            " ORDER BY created_at DESC, rowid DESC LIMIT 1",
            (plan_id,),
            _assessment,
        )

    # -- decisions (append-only) -------------------------------------------------------

    def add_decision(
        self,
        assessment_id: str,
        status: str,
        name: str,
        role: str,
        note: str,
        supersedes: str | None = None,
    ) -> DecisionRow:
        """Append a decision. Raises LookupError for an unknown assessment, Conflict when
        ``supersedes`` names no decision of the same plan or one already superseded."""
        row = DecisionRow(new_id(), assessment_id, status, name, role, note, supersedes, now_utc())
        with self.writing() as conn:
            found = conn.execute(
                "SELECT plan_id FROM assessments WHERE id = ?", (assessment_id,)
            ).fetchone()
            if found is None:
                raise LookupError(f"no assessment {assessment_id}")
            if supersedes is not None:
                self._check_supersedes(conn, found["plan_id"], supersedes)
            self._insert_decision(conn, row)
        return row

    @staticmethod
    def _check_supersedes(conn: sqlite3.Connection, plan_id: str, supersedes: str) -> None:
        old = conn.execute(
            "SELECT a.plan_id FROM decisions d JOIN assessments a ON a.id = d.assessment_id"
            " WHERE d.id = ?",
            (supersedes,),
        ).fetchone()
        if old is None or old["plan_id"] != plan_id:
            raise Conflict(f"no decision {supersedes} in this plan's record")
        later = conn.execute(
            "SELECT id FROM decisions WHERE supersedes = ?", (supersedes,)
        ).fetchone()
        if later is not None:
            raise Conflict(
                f"decision {supersedes} is already superseded by {later['id']}; "
                "supersede that one instead"
            )

    @staticmethod
    def _insert_decision(conn: sqlite3.Connection, row: DecisionRow) -> None:
        conn.execute(
            "INSERT INTO decisions (id, assessment_id, status, name, role, note, supersedes,"
            " recorded_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
            (
                row.id,
                row.assessment_id,
                row.status,
                row.name,
                row.role,
                row.note,
                row.supersedes,
                row.recorded_at,
            ),
        )

    def get_decision(self, decision_id: str) -> DecisionRow | None:
        return self._one("SELECT * FROM decisions WHERE id = ?", (decision_id,), _decision)

    def list_decisions(self, plan_id: str) -> list[DecisionRow]:
        """The plan's decisions, oldest first."""
        return self._all(
            "SELECT d.* FROM decisions d JOIN assessments a ON a.id = d.assessment_id"
            " WHERE a.plan_id = ? ORDER BY d.recorded_at, d.rowid",
            (plan_id,),
            _decision,
        )

    # -- import ------------------------------------------------------------------------

    def import_plan(self, doc: ImportedPlan) -> PlanRow:
        """Write a whole exported plan in ONE transaction: all of it, or (on any error or a
        crash) none of it. Everything gets a new id; the old plan id is kept as
        ``imported_from``. Motors keep their ids (a plan's ``motor.motor_id`` names them)."""
        plan_id = new_id()
        imported_at = now_utc()
        assessment_ids = {old: new_id() for old, _ in doc.assessments}
        decision_ids = {d.id: new_id() for d in doc.decisions}
        with self.writing() as conn:
            for motor in doc.motors:
                existing = conn.execute(
                    "SELECT eng FROM motors WHERE id = ?", (motor.id,)
                ).fetchone()
                if existing is None:
                    self._insert_motor(conn, motor)
                elif existing["eng"] != motor.eng:
                    raise Conflict(f"motor {motor.id} exists here with a different .eng text")
            conn.execute(
                "INSERT INTO plans (id, name, plan_json, created_at, imported_from, imported_at)"
                " VALUES (?, ?, ?, ?, ?, ?)",
                (
                    plan_id,
                    doc.name,
                    canonical_json(doc.plan),
                    doc.created_at,
                    doc.original_id,
                    imported_at,
                ),
            )
            for old_id, assessment in doc.assessments:
                self._insert_assessment(conn, plan_id, assessment_ids[old_id], assessment)
            for d in doc.decisions:
                self._insert_decision(
                    conn,
                    DecisionRow(
                        id=decision_ids[d.id],
                        assessment_id=assessment_ids[d.assessment_id],
                        status=d.status,
                        name=d.name,
                        role=d.role,
                        note=d.note,
                        supersedes=None if d.supersedes is None else decision_ids[d.supersedes],
                        recorded_at=d.recorded_at,
                    ),
                )
        row = self.get_plan(plan_id)
        assert row is not None
        return row

    def counts(self) -> dict[str, int]:
        """Rows per table (for tests and the health of a field laptop's file)."""
        tables = ("motors", "rockets", "sites", "plans", "assessments", "decisions")
        with self.reading() as conn:
            return {t: conn.execute(f"SELECT count(*) FROM {t}").fetchone()[0] for t in tables}
