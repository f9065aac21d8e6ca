"""The ``landings`` table: where the rocket came down (issue 13), append-only like
decisions (one chain per assessment) and linked into the plan's hash chain."""

from __future__ import annotations

import dataclasses
import sqlite3
from dataclasses import dataclass
from typing import Any

from app.store import assessments, succession
from app.store.assessments import AssessmentRow, plan_of
from app.store.base import StoreBase
from app.store.chain import append_link
from app.store.db import Conflict, column_list, new_id, now_utc
from app.store.table import Table


@dataclass(frozen=True)
class LandingRow:
    """Where the rocket of an assessment came down (east/north metres from the launch
    site; lat/lon when the site has coordinates). ``file`` says which GPS file gave it."""

    id: str
    assessment_id: str
    east_m: float
    north_m: float
    lat: float | None
    lon: float | None
    landed_at: str | None
    source: str
    note: str
    file: dict[str, Any] | None
    supersedes: str | None
    recorded_at: str


TABLE = Table("landings", LandingRow, json=["file"])


class Landings(StoreBase):
    """The store's landing methods."""

    def add_landing(self, new: LandingRow) -> LandingRow:
        """Append a landing (``new.id`` and ``new.recorded_at`` are replaced). Raises
        LookupError for an unknown assessment, Conflict when ``supersedes`` is not the
        landing in force of the same assessment or is missing while one is in force."""
        row = dataclasses.replace(new, id=new_id(), recorded_at=now_utc())
        with self.writing() as conn:
            plan_id = plan_of(conn, row.assessment_id)
            self._check_landing_supersedes(conn, row.assessment_id, row.supersedes)
            self._insert_landing(conn, row)
            append_link(conn, plan_id, "landings", row.id)
        return row

    @staticmethod
    def _check_landing_supersedes(
        conn: sqlite3.Connection, assessment_id: str, supersedes: str | None
    ) -> None:
        """The triggers refuse the same; this says it in words the RSO can act on."""
        if supersedes is None:
            succession.refuse_a_second_head(conn, "landings", assessment_id, "a correction")
            return
        old = conn.execute(
            "SELECT assessment_id FROM landings WHERE id = ?", (supersedes,)
        ).fetchone()
        if old is None or old["assessment_id"] != assessment_id:
            raise Conflict(f"no landing {supersedes} on this assessment")
        succession.refuse_a_fork(conn, "landings", supersedes)

    @staticmethod
    def _insert_landing(conn: sqlite3.Connection, row: LandingRow) -> None:
        TABLE.write(conn, row)

    def get_landing(self, landing_id: str) -> LandingRow | None:
        return self._get(TABLE, landing_id)

    def list_landings(self, plan_id: str) -> list[LandingRow]:
        """The plan's landings in the order they were written (the record's order)."""
        return self._all(succession.plan_rows_sql(TABLE), (plan_id,), TABLE.from_row)

    def landings_in_force(self) -> list[tuple[LandingRow, AssessmentRow]]:
        """Every assessment's landing in force (the head of its chain) with its assessment,
        over all plans, in the order they were written."""
        with self.reading() as conn:
            rows = conn.execute(
                succession.in_force_sql("landings", column_list(TABLE.columns, "r"))
            ).fetchall()
            out = []
            for r in rows:
                a = conn.execute(
                    assessments.TABLE.select() + " WHERE id = ?", (r["assessment_id"],)
                ).fetchone()
                out.append((TABLE.from_row(r), assessments.TABLE.from_row(a)))
        return out
