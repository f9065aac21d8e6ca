"""Long jobs of the server (the season run, docs/season.md), kept in SQLite.

A job's row (app/store/jobs.py, ``jobs``) holds its inputs' digests, progress and result, so a
page reloaded (or another browser) sees the same job. The work runs on Dask: one
``distributed.Client`` per server, made on the first job (``RSO_DASK_SCHEDULER``, else a
LocalCluster of ``RSO_WORKERS`` worker processes) and closed at shutdown. A thread of the
server drives each job (app/web/job_threads.py): it submits the tasks, writes the progress
as chunks finish and polls the job's cancel flag, cancelling the job's tasks on the cluster
when it is set.
A server that stops leaves its unfinished jobs ``failed`` at the next start (they cannot
be resumed: the archive is not kept, only its digest).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any

from app.config import Settings
from app.formats.archive import ArchiveHour, BadLine
from app.schemas.plan import Plan
from app.services import season
from app.store import Store
from app.web.job_threads import JobThreads, Progress

log = logging.getLogger(__name__)


class SeasonJobs(JobThreads):
    kind = "season"
    stopped = (season.Cancelled,)
    log = log

    def __init__(self, settings: Settings) -> None:
        super().__init__(settings)
        self._client: Any = None

    def client(self) -> Any:
        with self._lock:
            if self._client is None:
                self._client = season.open_client(
                    workers=self._settings.workers, scheduler=self._settings.dask_scheduler
                )
            return self._client

    def start(
        self,
        store: Store,
        plan: Plan,
        hours: Sequence[ArchiveHour],
        *,
        sampling: season.Sampling,
        timezone: str | None,
        bad_lines: Sequence[BadLine],
        chunk_hours: int,
        archive_id: str | None = None,
    ) -> str:
        """Check the inputs (a bad one is a PlanError now, not a failed job), record the
        job and start its thread; the job's id. ``archive_id``: the stored archive the
        hours were read from (kept in the job's inputs)."""
        season.timezone_of(timezone)
        chosen = season.select(hours, plan, sampling)
        inputs = {
            "every": sampling.every,
            "daylight_only": sampling.daylight_only,
            "timezone": timezone,
            "chunk_hours": chunk_hours,
            "samples": plan.simulation.samples,
            "seed": plan.simulation.seed,
            "archive_hours": len(hours),
            "bad_lines": len(bad_lines),
            "plan": plan.model_dump(mode="json", exclude_none=True),
        }
        if archive_id is not None:
            inputs["archive_id"] = archive_id
        job = store.add_job("season", inputs, season.inputs_digest(plan, hours), len(chosen))
        all_hours, all_bad = list(hours), list(bad_lines)

        def work(progress: Progress, should_stop: Callable[[], bool]) -> dict[str, Any]:
            return season.run_dask(
                self.client(),
                plan,
                all_hours,
                sampling=sampling,
                timezone=timezone,
                bad_lines=all_bad,
                chunk_hours=chunk_hours,
                progress=progress,
                should_stop=should_stop,
            )

        self.launch(store, job.id, work)
        return job.id

    def shutdown(self) -> None:
        with self._lock:
            client, self._client = self._client, None
        if client is not None:
            season.close_client(client)
