"""The season: a plan assessed at every hour of a weather archive, summed by month x hour.

Each hour is the launch window's hour (:func:`app.services.window.assess_hour`: the same
model, the 20 mph surface-wind rule, the same findings) with its own seed,
:func:`hour_seed` of the plan's ``simulation.seed`` and the hour's time, so one hour
re-run alone (:func:`assess_one`) gives exactly its share of the season.

The work runs on Dask (``dask.distributed``, docs/season.md): :func:`run_dask` cuts the
hours into chunks, one task each (``client.map``, Dask's retries), and one more task on a
worker reduces the chunks' outcomes into the answer (:func:`summarise`). :func:`run_serial`
runs the same chunk function and the same reduction in this process: the answers are the
same JSON, whatever the number of workers (the reduction sorts by time first). The
answer is written by app/services/season_summary.py (its names are re-exported here).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any, TypedDict, Unpack

import numpy as np

from app.errors import PlanError
from app.formats.archive import ArchiveHour, BadLine, write_jsonl
from app.physics.sun import solar_elevation_deg
from app.schemas.plan import Plan, Weather, Wind
from app.services import window
from app.services.ballistic import MotorLookup
from app.services.season_summary import iso_utc, summarise, summary_text, timezone_of, to_csv

DEFAULT_CHUNK_HOURS = 48
Progress = Callable[[int, int, float | None], None]  # hours done, hours in all, seconds left


class Cancelled(RuntimeError):
    """The season run was cancelled; its tasks were cancelled on the cluster."""


@dataclass(frozen=True)
class Sampling:
    """Which hours of the archive are assessed: every ``every``-th (1 = all), and only
    those with the sun above the horizon at the site when ``daylight_only``."""

    every: int = 1
    daylight_only: bool = False


def hour_seed(plan_seed: int, when: datetime) -> int:
    """The hour's seed: numpy's SeedSequence of (the plan's seed, the hour's Unix time),
    folded to the plan's 63-bit range. Independent of the order or the worker the hour
    runs in, so an hour re-run alone gives the same samples."""
    stamp = int(when.astimezone(UTC).timestamp())
    state = np.random.SeedSequence([plan_seed, stamp]).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & (2**63 - 1)


def with_motor_text(plan: Plan, motors: MotorLookup | None) -> Plan:
    """The plan with an uploaded motor's .eng text in it (workers have no store)."""
    if plan.motor is None or plan.motor.motor_id is None or motors is None:
        return plan
    eng = motors(plan.motor.motor_id)
    if eng is None:
        raise PlanError.single("motor.motor_id", f"no uploaded motor {plan.motor.motor_id!r}")
    data = plan.model_dump()
    data["motor"] = {"eng": eng, "designation": plan.motor.designation}
    return Plan.model_validate(data)


def _seeded(plan: Plan, when: datetime, *, own_sky: bool = False) -> Plan:
    """The plan with the hour's seed; without its weather block when the hour has its own
    sky (the plan's block is one day's sky, the archive's is the hour's)."""
    data = plan.model_dump()
    data["simulation"]["seed"] = hour_seed(plan.simulation.seed, when)
    if own_sky:
        data["weather"] = None
    return Plan.model_validate(data)


def assess_one(
    plan: Plan, when: datetime, wind: Wind, weather: Weather | None = None
) -> dict[str, Any]:
    """One hour's outcome (plain data): status, causes, mean landing, or its error.

    ``weather`` is the archive hour's sky: the hour is then judged on it by the same rules
    as the launch window's hour (cloud, cover, visibility, the 20 mph rule on the gust)."""
    iso = iso_utc(when)
    try:
        hour = window.assess_hour(
            _seeded(plan, when, own_sky=weather is not None),
            when,
            wind,
            weather=weather,
            green_zone=False,
        )
    except PlanError as exc:
        return {"time": iso, "status": "error", "message": str(exc)}
    causes = sorted({f.rule for f in hour.findings if f.severity in ("no_go", "judgement")})
    landing = hour.mean_landing
    return {
        "time": iso,
        "status": hour.status,
        "causes": causes if hour.status != "go" else [],
        "landing": None if landing is None else [landing.east_m, landing.north_m],
    }


HourIn = tuple[datetime, Wind, Weather | None]


def assess_chunk(plan: Plan, hours: Sequence[HourIn]) -> list[dict[str, Any]]:
    """The unit of work of one Dask task: a run of hours, in order."""
    return [assess_one(plan, when, wind, weather) for when, wind, weather in hours]


def select(hours: Sequence[ArchiveHour], plan: Plan, sampling: Sampling) -> list[ArchiveHour]:
    """The hours to assess: every Nth of the archive (by position, oldest first), then
    only the daylit ones (sun above the horizon at the site, app/physics/sun.py)."""
    if sampling.every < 1:
        raise PlanError.single("every", f"{sampling.every}: must be 1 or more")
    chosen = list(hours)[:: sampling.every]
    if sampling.daylight_only:
        if plan.site.lat is None or plan.site.lon is None:
            raise PlanError.single("site.lat", "needed (with site.lon) for daylight hours only")
        if not chosen:
            return chosen
        doy = np.array([h.time.timetuple().tm_yday for h in chosen], dtype=np.float64)
        hod = np.array([h.time.hour + h.time.minute / 60 for h in chosen], dtype=np.float64)
        up = solar_elevation_deg(plan.site.lat, plan.site.lon, doy, hod) > 0.0
        chosen = [h for h, lit in zip(chosen, up, strict=True) if lit]
    return chosen


def chunks(hours: Sequence[ArchiveHour], size: int = DEFAULT_CHUNK_HOURS) -> list[list[HourIn]]:
    if size < 1:
        raise PlanError.single("chunk_hours", f"{size}: must be 1 or more")
    pairs = [(h.time, h.wind, h.weather) for h in hours]
    return [pairs[i : i + size] for i in range(0, len(pairs), size)]


def inputs_digest(plan: Plan, hours: Sequence[ArchiveHour]) -> dict[str, str]:
    """SHA-256 of the plan (canonical JSON) and of the archive's hours (JSON Lines)."""
    plan_text = json.dumps(plan.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return {
        "plan_sha256": hashlib.sha256(plan_text.encode()).hexdigest(),
        "archive_sha256": hashlib.sha256(write_jsonl(hours).encode()).hexdigest(),
    }


class RunOptions(TypedDict, total=False):
    """The options :func:`run_serial` and :func:`run_dask` share (all optional): which hours
    (``sampling``, default all), the ``timezone`` of the month x hour table (default UTC), the
    archive's ``bad_lines`` (said in the answer), ``chunk_hours`` (hours a task, default
    :data:`DEFAULT_CHUNK_HOURS`), ``progress`` (called as chunks finish) and ``motors`` (an
    uploaded motor's .eng text by id)."""

    sampling: Sampling
    timezone: str | None
    bad_lines: Sequence[BadLine]
    chunk_hours: int
    progress: Progress | None
    motors: MotorLookup | None


@dataclass(frozen=True)
class _Prepared:
    """A season run's plan (with the motor's text), chosen hours and answer header."""

    plan: Plan
    chosen: list[ArchiveHour]
    meta: dict[str, Any]
    chunks: list[list[HourIn]]
    progress: Progress | None


def _prepare(plan: Plan, hours: Sequence[ArchiveHour], options: RunOptions) -> _Prepared:
    sampling = options.get("sampling", Sampling())
    timezone = options.get("timezone")
    plan = with_motor_text(plan, options.get("motors"))
    timezone_of(timezone)
    chosen = select(hours, plan, sampling)
    meta = _meta(plan, hours, chosen, sampling, timezone, options.get("bad_lines", ()))
    parts = chunks(chosen, options.get("chunk_hours", DEFAULT_CHUNK_HOURS))
    return _Prepared(plan, chosen, meta, parts, options.get("progress"))


def run_serial(
    plan: Plan, hours: Sequence[ArchiveHour], **options: Unpack[RunOptions]
) -> dict[str, Any]:
    """The season in this process (the reference the Dask runs must equal)."""
    run = _prepare(plan, hours, options)
    parts: list[list[dict[str, Any]]] = []
    started, done = time.monotonic(), 0
    for chunk in run.chunks:
        parts.append(assess_chunk(run.plan, chunk))
        done += len(chunk)
        if run.progress is not None:
            run.progress(done, len(run.chosen), _eta(started, done, len(run.chosen)))
    return summarise(run.meta, parts)


def run_dask(
    client: Any,
    plan: Plan,
    hours: Sequence[ArchiveHour],
    *,
    should_stop: Callable[[], bool] | None = None,
    retries: int = 2,
    **options: Unpack[RunOptions],
) -> dict[str, Any]:
    """The season on a ``distributed.Client``: one task per chunk of hours, then one task
    on a worker that reduces them (Dask schedules, moves the data and retries a task whose
    worker died, ``retries`` times). ``should_stop`` is polled as chunks finish: when it
    says so every task still pending or running is cancelled and :class:`Cancelled` raised.
    """
    from distributed import as_completed

    run = _prepare(plan, hours, options)
    plan, chosen, meta, parts, progress = run.plan, run.chosen, run.meta, run.chunks, run.progress
    tag = hashlib.sha256(f"{time.time_ns()}-{id(parts)}".encode()).hexdigest()[:12]
    plan_future = client.scatter(plan, broadcast=False, hash=False)
    futures = client.map(
        assess_chunk,
        [plan_future] * len(parts),
        parts,
        key=[f"season-{tag}-chunk-{i}" for i in range(len(parts))],
        retries=retries,
    )
    total = client.submit(summarise, meta, futures, key=f"season-{tag}-reduce", retries=retries)
    sizes = {f.key: len(p) for f, p in zip(futures, parts, strict=True)}
    started, done = time.monotonic(), 0
    try:
        if progress is not None:
            progress(0, len(chosen), None)
        for finished in as_completed(futures):
            if finished.status == "error":
                finished.result()  # raises the task's own error
            done += sizes[finished.key]
            if progress is not None:
                progress(done, len(chosen), _eta(started, done, len(chosen)))
            if should_stop is not None and should_stop():
                raise Cancelled(f"cancelled after {done} of {len(chosen)} hours")
        result: dict[str, Any] = total.result()
        return result
    except BaseException:
        client.cancel([*futures, total, plan_future], force=True)
        raise


def open_client(*, workers: int | None = None, scheduler: str | None = None) -> Any:
    """A ``distributed.Client`` of the scheduler at ``scheduler`` (``tcp://host:8786``),
    else of a new LocalCluster of ``workers`` worker processes (default: one per core),
    one thread each (the drift
    is numpy: processes, not threads, use the cores). ``client.close()`` then, for a local
    one, ``client.cluster.close()`` (see :func:`close_client`)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="10s")
        except OSError as exc:
            raise PlanError.single(
                "scheduler", f"no Dask scheduler answers at {scheduler}: {exc}"
            ) from exc
    if workers is not None and workers < 1:
        raise PlanError.single("workers", f"{workers}: must be 1 or more")
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
    )
    return Client(cluster)


def close_client(client: Any) -> None:
    """Close ``client`` and the LocalCluster it made (a remote cluster is left running)."""
    from distributed import LocalCluster

    cluster = client.cluster
    client.close()
    if isinstance(cluster, LocalCluster):
        cluster.close()


@contextmanager
def dask_client(*, workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """:func:`open_client` for a ``with`` block."""
    client = open_client(workers=workers, scheduler=scheduler)
    try:
        yield client
    finally:
        close_client(client)


def _eta(started: float, done: int, total: int) -> float | None:
    if done <= 0:
        return None
    return (time.monotonic() - started) / done * (total - done)


def _meta(
    plan: Plan,
    hours: Sequence[ArchiveHour],
    chosen: Sequence[ArchiveHour],
    sampling: Sampling,
    timezone: str | None,
    bad_lines: Sequence[BadLine],
) -> dict[str, Any]:
    first = iso_utc(hours[0].time) if hours else None
    last = iso_utc(hours[-1].time) if hours else None
    return {
        "site": {
            "name": plan.site.name,
            "lat": plan.site.lat,
            "lon": plan.site.lon,
            "elevation_m": plan.site.elevation_m,
        },
        "timezone": timezone,
        "archive": {
            "hours": len(hours),
            "first": first,
            "last": last,
            "bad_lines": len(bad_lines),
            "bad": [b.as_dict() for b in bad_lines],
        },
        "sampling": {"every": sampling.every, "daylight_only": sampling.daylight_only},
        "hours_selected": len(chosen),
        "samples_per_hour": plan.simulation.samples,
        "seed": plan.simulation.seed,
        "seed_rule": "hour seed = SeedSequence([simulation.seed, unix time of the hour])",
        "surface_wind_limit_mph": window.SURFACE_WIND_LIMIT_MPH,
        "sky": {"hours_with_sky": sum(h.weather is not None for h in chosen)},
        "notes": sky_notes(plan, chosen),
    }


def sky_notes(plan: Plan, chosen: Sequence[ArchiveHour]) -> list[str]:
    """What the answer's sky rests on: the archive hours' own sky (an Open-Meteo archive),
    the plan's weather block, or nothing (an IGRA2, Wyoming or CSV archive has no sky)."""
    with_sky = sum(h.weather is not None for h in chosen)
    without = len(chosen) - with_sky
    notes = []
    if with_sky:
        notes.append(
            f"{with_sky} of {len(chosen)} hours carry their own sky (cloud, visibility, "
            "gusts): they are judged on it by the launch window's rules (cloud base below "
            "the apogee or cover over 5/10, visibility under 5 statute miles, gusts over "
            "20 mph are no go)"
            + ("; it replaces the plan's weather block at those hours" if plan.weather else "")
        )
    if without:
        what = (
            "the plan's weather block is used for them"
            if plan.weather is not None
            else "no cloud, visibility or gust rule could stop them (only the wind profile's "
            "surface wind is checked against 20 mph)"
        )
        notes.append(
            f"{without} of {len(chosen)} hours have no sky in the archive (IGRA2, Wyoming "
            f"and CSV soundings carry none): {what}"
        )
    return notes


__all__ = ["Cancelled", "Sampling", "assess_one", "run_dask", "run_serial", "summarise"]
__all__ += ["summary_text", "timezone_of", "to_csv"]
