"""The thread registry the season and offline-map jobs share (app/web/job_threads.py), on a
real SQLite store: every way a job's work can end leaves its row finished, and the thread
is forgotten."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from app.config import Settings
from app.errors import PlanError
from app.store import Store
from app.web.job_threads import JobThreads, Progress
from app.web.jobs import SeasonJobs
from app.web.tile_jobs import TileJobs


class Halted(Exception):
    pass


class ToyJobs(JobThreads):
    kind = "toy"
    stopped = (Halted,)
    log = logging.getLogger("tests.toy_jobs")

    def run(self, store: Store, work: Callable[[Progress, Callable[[], bool]], Any]) -> str:
        job = store.add_job("toy", {}, {"plan_sha256": "p", "archive_sha256": "a"}, 3)
        self.launch(store, job.id, work)
        return job.id


@pytest.fixture()
def store(tmp_path: Path) -> Store:
    return Store.open(tmp_path / "jobs.sqlite3")


def _finished(store: Store, jobs: ToyJobs, job_id: str) -> Any:
    jobs.wait(job_id, 10.0)
    assert not jobs.running()
    row = store.get_job(job_id)
    assert row is not None
    return row


def test_done_keeps_the_result_and_the_progress(store: Store, tmp_path: Path) -> None:
    jobs = ToyJobs(Settings(db_path=tmp_path / "jobs.sqlite3"))
    seen: list[str] = []

    def work(progress: Progress, should_stop: Callable[[], bool]) -> dict[str, Any]:
        progress(2, 3, 1.5)
        assert not should_stop()
        seen.append(threading.current_thread().name)
        return {"answer": 42}

    job_id = jobs.run(store, work)
    row = _finished(store, jobs, job_id)
    assert (row.state, row.result, row.hours_done, row.error) == ("done", {"answer": 42}, 2, None)
    assert seen == [f"toy-job-{job_id}"]


@pytest.mark.parametrize(
    ("error", "state", "text"),
    [
        (Halted("stopped at hour 2"), "cancelled", "stopped at hour 2"),
        (PlanError.single("plan", "no site"), "failed", None),
        (ZeroDivisionError("division by zero"), "failed", "ZeroDivisionError: division by zero"),
    ],
)
def test_every_ending_finishes_the_row(
    store: Store, tmp_path: Path, error: Exception, state: str, text: str | None
) -> None:
    jobs = ToyJobs(Settings(db_path=tmp_path / "jobs.sqlite3"))

    def work(_progress: Progress, _should_stop: Callable[[], bool]) -> dict[str, Any]:
        raise error

    row = _finished(store, jobs, jobs.run(store, work))
    assert row.state == state
    assert row.error == (str(error) if text is None else text)


def test_the_cancel_flag_reaches_the_work(store: Store, tmp_path: Path) -> None:
    jobs = ToyJobs(Settings(db_path=tmp_path / "jobs.sqlite3"))
    asked = threading.Event()
    flags: list[bool] = []

    def work(_progress: Progress, should_stop: Callable[[], bool]) -> dict[str, Any]:
        asked.wait(10.0)
        flags.append(should_stop())
        raise Halted("cancelled")

    job_id = jobs.run(store, work)
    assert jobs.running()
    store.cancel_job(job_id)
    asked.set()
    row = _finished(store, jobs, job_id)
    assert flags == [True] and row.state == "cancelled"


def test_both_job_kinds_use_the_registry() -> None:
    assert issubclass(SeasonJobs, JobThreads) and SeasonJobs.kind == "season"
    assert issubclass(TileJobs, JobThreads) and TileJobs.kind == "tiles"
