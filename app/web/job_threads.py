"""The thread registry every kind of server job shares (the season run, the offline map).

A job's row lives in the store (app/store/jobs.py, the ``jobs`` table); its work runs in a
daemon thread of the server that this registry starts, remembers while it runs and forgets
when it ends. The thread reports progress and polls the job's cancel flag through the
store, and always finishes the row: ``done`` with the work's result, ``cancelled`` when the
work stopped on the flag, ``failed`` with the error's text otherwise (an unexpected error is
logged with its traceback; the server carries on). Each kind of job is a small subclass
(app/web/jobs.py, app/web/tile_jobs.py) that checks its inputs, records the row and hands
:meth:`JobThreads.launch` the work.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from typing import Any, ClassVar

from app.config import Settings
from app.errors import PlanError
from app.store import Store

# The work's progress report: items done, items in all, seconds left (an estimate).
Progress = Callable[[int, int, float | None], None]

# The work of one job: given where to report progress and how to ask whether the job was
# cancelled, the job's result (the JSON the row keeps).
Work = Callable[[Progress, Callable[[], bool]], dict[str, Any]]


class JobThreads:
    """Start, remember and wait for the threads of one kind of job.

    Subclasses name their ``kind`` (the store's job kind, also the thread's name prefix),
    the exceptions that mean the work stopped on the cancel flag (``stopped``) and those
    whose text is the job's failure for the user (``failures``; any other exception is a
    failure with its type's name, logged with its traceback on ``log``).
    """

    kind: ClassVar[str]
    stopped: ClassVar[tuple[type[Exception], ...]]
    failures: ClassVar[tuple[type[Exception], ...]] = (PlanError,)
    log: ClassVar[logging.Logger]

    def __init__(self, settings: Settings) -> None:
        self._settings = settings
        self._lock = threading.Lock()
        self._threads: dict[str, threading.Thread] = {}

    def running(self) -> bool:
        """Whether a job of this kind is running now."""
        with self._lock:
            return any(t.is_alive() for t in self._threads.values())

    def launch(self, store: Store, job_id: str, work: Work) -> None:
        """Run ``work`` for the recorded job ``job_id`` in a daemon thread of its own."""
        thread = threading.Thread(
            target=self._drive,
            args=(store, job_id, work),
            name=f"{self.kind}-job-{job_id}",
            daemon=True,
        )
        self._threads[job_id] = thread
        thread.start()

    def _drive(self, store: Store, job_id: str, work: Work) -> None:
        def progress(done: int, _total: int, left_s: float | None) -> None:
            store.job_progress(job_id, done, left_s)

        try:
            result = work(progress, lambda: store.cancel_requested(job_id))
        except self.stopped as exc:
            store.finish_job(job_id, "cancelled", error=str(exc))
        except self.failures as exc:
            store.finish_job(job_id, "failed", error=str(exc))
        except Exception as exc:  # the job fails, the server does not
            self.log.exception("%s job %s failed", self.kind, job_id)
            store.finish_job(job_id, "failed", error=f"{type(exc).__name__}: {exc}")
        else:
            store.finish_job(job_id, "done", result)
        finally:
            self._threads.pop(job_id, None)

    def wait(self, job_id: str, timeout_s: float | None = None) -> None:
        """Wait for the job's thread to end (at most ``timeout_s``); at once if none runs."""
        thread = self._threads.get(job_id)
        if thread is not None:
            thread.join(timeout_s)
