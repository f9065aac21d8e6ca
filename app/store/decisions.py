"""The ``decisions`` table: the RSO's go / no-go, append-only, one chain per assessment."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass

from app.store import succession
from app.store.assessments import plan_of
from app.store.base import StoreBase
from app.store.chain import append_link
from app.store.db import Conflict, new_id, now_utc
from app.store.table import Table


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
    # The SHA-256 (hex) of the data pack PDF the RSO signed; None before schema 5.
    datapack_sha256: str | None = None


TABLE = Table("decisions", DecisionRow)


class Decisions(StoreBase):
    """The store's decision methods."""

    def add_decision(
        self,
        assessment_id: str,
        status: str,
        name: str,
        role: str,
        note: str,
        supersedes: str | None = None,
        datapack_sha256: str | None = None,
    ) -> DecisionRow:
        """Append a decision. Raises LookupError for an unknown assessment, Conflict when
        ``supersedes`` names no decision of the same assessment or one already superseded,
        or is missing while the assessment has a decision in force (its chain's head).
        ``datapack_sha256``: the hex SHA-256 of the data pack PDF this decision signs."""
        row = DecisionRow(
            new_id(),
            assessment_id,
            status,
            name,
            role,
            note,
            supersedes,
            now_utc(),
            datapack_sha256,
        )
        with self.writing() as conn:
            plan_id = plan_of(conn, assessment_id)
            self._check_supersedes(conn, plan_id, assessment_id, supersedes)
            self._insert_decision(conn, row)
            append_link(conn, plan_id, "decisions", row.id)
        return row

    @staticmethod
    def _check_supersedes(
        conn: sqlite3.Connection, plan_id: str, assessment_id: str, supersedes: str | None
    ) -> None:
        """The triggers refuse the same; this says it in words the RSO can act on."""
        if supersedes is None:
            succession.refuse_a_second_head(conn, "decisions", assessment_id, "a new decision")
            return
        old = conn.execute(
            "SELECT a.plan_id, d.assessment_id FROM decisions d"
            " JOIN assessments a ON a.id = d.assessment_id WHERE d.id = ?",
            (supersedes,),
        ).fetchone()
        if old is None or old["plan_id"] != plan_id:
            raise Conflict(f"no decision {supersedes} in this plan's record")
        if old["assessment_id"] != assessment_id:
            raise Conflict(
                f"decision {supersedes} is on assessment {old['assessment_id']}: a decision "
                "supersedes only one of its own assessment (a decision on a new assessment "
                "supersedes nothing)"
            )
        succession.refuse_a_fork(conn, "decisions", supersedes)

    @staticmethod
    def _insert_decision(conn: sqlite3.Connection, row: DecisionRow) -> None:
        TABLE.write(conn, row)

    def get_decision(self, decision_id: str) -> DecisionRow | None:
        return self._get(TABLE, decision_id)

    def list_decisions(self, plan_id: str) -> list[DecisionRow]:
        """The plan's decisions in the order they were written (the record's order)."""
        return self._all(succession.plan_rows_sql(TABLE), (plan_id,), TABLE.from_row)
