"""The ``jobs`` table: long jobs (the season run, docs/season.md), their inputs' digests,
progress and result. Not the record: a job's row is updated as it runs and may be deleted;
what it decides is not the day's record."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from app.store.base import StoreBase
from app.store.db import (
    dumps_or_none,
    new_id,
    now_utc,
)
from app.store.table import Table


@dataclass(frozen=True)
class JobRow:
    id: str
    kind: str
    state: str
    inputs: dict[str, Any]
    plan_sha256: str
    archive_sha256: str
    hours_total: int
    hours_done: int
    seconds_left: float | None
    cancel_requested: bool
    result: Any
    error: str | None
    created_at: str
    updated_at: str


TABLE = Table("jobs", JobRow, json=["inputs", "result"], flags=["cancel_requested"])


class Jobs(StoreBase):
    """The store's job methods."""

    def add_job(
        self, kind: str, inputs: dict[str, Any], digests: dict[str, str], hours_total: int
    ) -> JobRow:
        now = now_utc()
        row = JobRow(
            id=new_id(),
            kind=kind,
            state="queued",
            inputs=inputs,
            plan_sha256=digests["plan_sha256"],
            archive_sha256=digests["archive_sha256"],
            hours_total=hours_total,
            hours_done=0,
            seconds_left=None,
            cancel_requested=False,
            result=None,
            error=None,
            created_at=now,
            updated_at=now,
        )
        with self.writing() as conn:
            TABLE.write(conn, row)
        return row

    def get_job(self, job_id: str) -> JobRow | None:
        return self._get(TABLE, job_id)

    def job_progress(self, job_id: str, hours_done: int, seconds_left: float | None) -> None:
        with self.writing() as conn:
            conn.execute(
                "UPDATE jobs SET state = 'running', hours_done = ?, seconds_left = ?,"
                " updated_at = ? WHERE id = ? AND state IN ('queued', 'running')",
                (hours_done, seconds_left, now_utc(), job_id),
            )

    def finish_job(
        self, job_id: str, state: str, result: Any = None, error: str | None = None
    ) -> None:
        with self.writing() as conn:
            conn.execute(
                "UPDATE jobs SET state = ?, result_json = ?, error = ?, seconds_left = ?,"
                " updated_at = ? WHERE id = ?",
                (
                    state,
                    dumps_or_none(result),
                    error,
                    0.0 if state == "done" else None,
                    now_utc(),
                    job_id,
                ),
            )

    def cancel_job(self, job_id: str) -> JobRow | None:
        """Ask a queued or running job to stop (the runner cancels its tasks)."""
        with self.writing() as conn:
            conn.execute(
                "UPDATE jobs SET cancel_requested = 1, updated_at = ? WHERE id = ?"
                " AND state IN ('queued', 'running')",
                (now_utc(), job_id),
            )
        return self.get_job(job_id)

    def cancel_requested(self, job_id: str) -> bool:
        row = self.get_job(job_id)
        return row is not None and row.cancel_requested

    def interrupt_jobs(self) -> int:
        """At start: jobs left queued or running by a stopped server cannot finish."""
        with self.writing() as conn:
            cur = conn.execute(
                "UPDATE jobs SET state = 'failed', error = 'the server stopped before the job"
                " finished: submit it again', updated_at = ? WHERE state IN ('queued', 'running')",
                (now_utc(),),
            )
            return int(cur.rowcount)
