"""Preparing the offline map as a job of the server (docs/launch-day.md).

The same jobs as the season run (the ``jobs`` table of app/store.py, GET /api/v1/jobs/{id},
cancel with DELETE or POST .../cancel, a page with a progress bar): a job of kind ``tiles``
counts tiles in ``hours_total`` / ``hours_done`` (its ``inputs.unit`` says ``tiles``). The
work is network-bound, so it runs in one thread of the server, not on Dask. One preparation
at a time (they share one tile server's rate limit): a second one is refused while one runs.
"""

from __future__ import annotations

import hashlib
import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

from app.errors import PlanError
from app.services import tiles_prepare
from app.services.tiles_area import Target
from app.store import Store
from app.web.job_threads import JobThreads, Progress

log = logging.getLogger(__name__)


class TileJobs(JobThreads):
    kind = "tiles"
    stopped = (tiles_prepare.Stopped,)
    failures = (tiles_prepare.FetchFailed, PlanError)
    log = log

    def start(self, store: Store, target: Target) -> str:
        """Record the job and start its thread; the job's id. No tile server set, or a
        second preparation while one runs, is a PlanError now, not a failed job."""
        settings = self._settings
        template = tiles_prepare.check_url(settings.tile_url)
        tile_set = target.tile_set
        with self._lock:
            if any(t.is_alive() for t in self._threads.values()):
                raise PlanError.single(
                    "job", "an offline map is being prepared already: wait for it, or cancel it"
                )
            inputs: dict[str, Any] = {
                "unit": "tiles",
                **target.origin,
                "name": target.name,
                "tiles": tile_set.as_dict(),
                "rate_per_s": settings.tile_rate,
                "attribution": settings.tile_attribution,
                "source_sha256": tiles_prepare.source_digest(template),
            }
            area_key = repr(tile_set.as_dict()).encode()
            digests = {
                "plan_sha256": target.digest,
                "archive_sha256": hashlib.sha256(area_key).hexdigest(),
            }
            job = store.add_job("tiles", inputs, digests, tile_set.count)

            def work(progress: Progress, should_stop: Callable[[], bool]) -> dict[str, Any]:
                result = tiles_prepare.prepare(
                    Path(settings.db_path),
                    tile_set,
                    url_template=template,
                    attribution=settings.tile_attribution,
                    rate_per_s=settings.tile_rate,
                    name=target.name,
                    progress=progress,
                    should_stop=should_stop,
                )
                progress(tile_set.count, tile_set.count, 0.0)
                return result.as_dict()

            self.launch(store, job.id, work)
        return job.id
