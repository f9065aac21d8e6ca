"""The ``assessments`` table: stage-2 runs of a plan (a record table, chained)."""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass, fields
from typing import Any

from app.store.base import StoreBase
from app.store.chain import append_link
from app.store.db import canonical_json, new_id, now_utc
from app.store.table import Table


@dataclass(frozen=True)
class AssessmentRun:
    """What a stage-2 run was given and what its model said: the fields a new run
    (:class:`NewAssessment`) and its stored row (:class:`AssessmentRow`) share, named once."""

    wind: dict[str, Any]
    wind_source: str | None
    valid_from: str | None
    valid_to: str | None
    launch_time: str | None
    input: dict[str, Any]
    model_status: str | None
    seed: int
    model_version: str


@dataclass(frozen=True)
class AssessmentRow(AssessmentRun):
    """A stage-2 run. ``answer_json`` is kept as stored (canonical JSON) to compare bytes.
    Its columns: the run's (:class:`AssessmentRun`), then these."""

    id: str
    plan_id: str
    answer_json: str
    created_at: str

    @property
    def answer(self) -> dict[str, Any]:
        answer: dict[str, Any] = json.loads(self.answer_json)
        return answer


@dataclass(frozen=True)
class NewAssessment(AssessmentRun):
    """What a stage-2 run adds (the store gives it an id and a time)."""

    answer: dict[str, Any]
    created_at: str | None = None

    def stored(self, plan_id: str, assessment_id: str) -> AssessmentRow:
        """The row this run is stored as (its answer as canonical JSON, a time if none)."""
        run = {f.name: getattr(self, f.name) for f in fields(AssessmentRun)}
        return AssessmentRow(
            **run,
            id=assessment_id,
            plan_id=plan_id,
            answer_json=canonical_json(self.answer),
            created_at=self.created_at or now_utc(),
        )


TABLE = Table("assessments", AssessmentRow, json=["wind", "input"])
# A plan's assessments with their place in the plan's chain (the order they were written).
_IN_ORDER = (
    TABLE.select("a") + " LEFT JOIN record_chain c"
    " ON c.record_table = 'assessments' AND c.record_id = a.id WHERE a.plan_id = ?"
)


def plan_of(conn: sqlite3.Connection, assessment_id: str) -> str:
    """The plan an assessment belongs to; LookupError when there is no such assessment."""
    found = conn.execute("SELECT plan_id FROM assessments WHERE id = ?", (assessment_id,))
    row = found.fetchone()
    if row is None:
        raise LookupError(f"no assessment {assessment_id}")
    return str(row["plan_id"])


class Assessments(StoreBase):
    """The store's assessment methods."""

    def add_assessment(self, plan_id: str, new: NewAssessment) -> AssessmentRow:
        with self.writing() as conn:
            return self._insert_assessment(conn, plan_id, new_id(), new)

    @staticmethod
    def _insert_assessment(
        conn: sqlite3.Connection, plan_id: str, assessment_id: str, new: NewAssessment
    ) -> AssessmentRow:
        row = new.stored(plan_id, assessment_id)
        TABLE.write(conn, row)
        append_link(conn, plan_id, "assessments", assessment_id)
        return row

    def get_assessment(self, assessment_id: str) -> AssessmentRow | None:
        return self._get(TABLE, assessment_id)

    def list_assessments(self, plan_id: str) -> list[AssessmentRow]:
        """The plan's assessments in the order they were written."""
        return self._all(_IN_ORDER + " ORDER BY c.seq, a.rowid", (plan_id,), TABLE.from_row)

    def latest_assessment(self, plan_id: str) -> AssessmentRow | None:
        """The assessment written last (not the one with the latest time)."""
        return self._one(
            _IN_ORDER + " ORDER BY c.seq DESC, a.rowid DESC LIMIT 1", (plan_id,), TABLE.from_row
        )
