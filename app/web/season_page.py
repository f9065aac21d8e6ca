"""The season pages: GET /season (start a run), GET /season/{id} (its progress bar, then
the month x hour heat map and the monthly landing clouds on the site's features).

The job page polls GET /api/v1/jobs/{id} (static/job_progress.js) and reloads itself when the
job ends; a reload at any time shows the job's state from SQLite.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
from fastapi import APIRouter, Request, Response
from fastapi.responses import HTMLResponse, RedirectResponse
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import UploadFile

from app import jsonsafe, plots
from app.config import Settings
from app.errors import FieldError, NotFound, PlanError, validate
from app.formats.archive import Archive
from app.schemas.plan import Plan
from app.services import archives, season
from app.web import unitsys
from app.web.auth import page_form, render_form_page
from app.web.deps import SettingsDep, StoreDep, check_sample_cap
from app.web.job_pages import cancel_and_return
from app.web.results import features_local
from app.web.unitsys import Units

router = APIRouter(include_in_schema=False)
MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]
MONTH_COLOURS = [
    "#1f77b4", "#aec7e8", "#2ca02c", "#98df8a", "#bcbd22", "#ff7f0e",
    "#d62728", "#ff9896", "#9467bd", "#8c564b", "#e377c2", "#17becf",
]  # fmt: skip


def heatmap_figure(answer: dict[str, Any], local: bool = False) -> plots.Figure:
    """Share of go hours by month (rows) x hour of day (columns); no marker = no hour."""
    key, rows = ("hour_local", "hours_local") if local else ("hour_utc", "hours")
    z: list[list[float | None]] = [[None] * 24 for _ in range(12)]
    text: list[list[str]] = [[""] * 24 for _ in range(12)]
    for month in answer["months"]:
        for cell in month.get(rows, []):
            i, j = month["month"] - 1, cell[key]
            z[i][j] = round(cell["go"] / cell["n"], 4) if cell["n"] else None
            causes = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in cell["causes"].items())
            causes = causes or "none"
            text[i][j] = (
                f"{cell['go']} go, {cell['judgement']} judgement, {cell['no_go']} no go of "
                f"{cell['n']}; causes: {causes}"
            )
    zone = f" ({answer['timezone']})" if local else " (UTC)"
    # One square marker per month x hour with hours. No colour bar: plotly's colour bar
    # (as its heatmap trace) sets an inline style the page's CSP refuses; the page says
    # the scale in words and each cell's hover gives its counts.
    cells = [(i, j) for i in range(12) for j in range(24) if z[i][j] is not None]
    return {
        "data": [
            {
                "type": "scatter",
                "mode": "markers",
                "x": [j for _, j in cells],
                "y": [MONTHS[i] for i, _ in cells],
                "text": [text[i][j] for i, j in cells],
                "marker": {
                    "symbol": "square",
                    "size": 18,
                    "color": [z[i][j] for i, j in cells],
                    "cmin": 0,
                    "cmax": 1,
                    "colorscale": [[0, "#b2182b"], [0.5, "#fddbc7"], [1, "#1a9850"]],
                    "showscale": False,
                },
                "name": "go share",
                "hovertemplate": "%{y} %{x}:00: %{text}<extra></extra>",
            }
        ],
        "layout": plots.figure_layout(
            "Go share by month and hour" + zone,
            # Every third hour labelled: 24 labels overlap on a phone (the hover names
            # each square's hour).
            xaxis={
                "title": {"text": "hour of day" + zone},
                "tick0": 0,
                "dtick": 3,
                "range": [-0.5, 23.5],
            },
            yaxis={"categoryorder": "array", "categoryarray": MONTHS, "autorange": "reversed"},
            showlegend=False,
        ),
        "config": plots.CONFIG,
    }


def landings_figure(
    answer: dict[str, Any], features: list[plots.FeatureLocal], units: Units | None = None
) -> plots.Figure:
    """Each month's hours' mean landings and their 95 % ellipse, over the site features,
    east and north of the pad in ``units``' far unit (mi or km, as the zones plot; metric
    without one)."""
    scale = plots.scale_for(units)
    far = scale.far_si
    data: list[dict[str, Any]] = list(plots.feature_traces_local(features, scale))
    for month in answer["months"]:
        landing = month.get("landing")
        if not landing:
            continue
        colour = MONTH_COLOURS[month["month"] - 1]
        name = MONTHS[month["month"] - 1]
        pts = np.array(landing["points"], dtype=float).reshape(-1, 2) / far
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "x": np.round(pts[:, 0], 4).tolist(),
                "y": np.round(pts[:, 1], 4).tolist(),
                "hovertemplate": f"{name}: %{{x:.2f}} {scale.far} E, %{{y:.2f}} {scale.far} N"
                "<extra></extra>",
                "name": f"{name} ({landing['n']} hours)",
                "legendgroup": name,
                "marker": {"size": 4, "color": colour, "opacity": 0.5},
            }
        )
        ellipse = landing.get("ellipse95")
        if ellipse:
            east, north = plots.ellipse_xy(
                landing["mean_east_m"],
                landing["mean_north_m"],
                ellipse["semi_major_m"],
                ellipse["semi_minor_m"],
                ellipse["major_axis_bearing_deg"],
            )
            data.append(
                {
                    "type": "scatter",
                    "mode": "lines",
                    "x": np.round(east / far, 4).tolist(),
                    "y": np.round(north / far, 4).tolist(),
                    "name": f"{name} 95 %",
                    "legendgroup": name,
                    "showlegend": False,
                    "line": {"color": colour, "width": 2},
                }
            )
    data.append(
        {
            "type": "scatter",
            "mode": "markers",
            "x": [0],
            "y": [0],
            "name": "Launch site",
            "marker": {"symbol": "x", "size": 10, "color": "#000000"},
        }
    )
    return {
        "data": data,
        "layout": plots.figure_layout(
            "Mean landing of each hour, by month, with the 95 % region",
            xaxis={"title": {"text": f"east ({scale.far})"}},
            yaxis={"title": {"text": f"north ({scale.far})"}, "scaleanchor": "x"},
            annotations=plots.site_marks(features, scale),
        ),
        "config": plots.CONFIG,
    }


def _start_page(
    request: Request,
    settings: Settings,
    errors: list[FieldError] | None = None,
    status: int = 200,
) -> HTMLResponse:
    context = {
        "errors": errors or [],
        "active": "season",
        "stored": archives.all_stored(settings.db_path),
        "max_archive_mb": settings.max_archive_bytes / 1e6,
    }
    return render_form_page(request, "season_start.html", context, status)


@router.get("/season", response_class=HTMLResponse)
def season_start(request: Request, settings: SettingsDep) -> Response:
    return _start_page(request, settings)


async def _archive_of(form: Any, settings: Settings) -> tuple[Archive, str]:
    """The archive the form names: a stored one (``archive_id``) or the file uploaded,
    which is stored first (gzip allowed, RSO_MAX_ARCHIVE_BYTES) so that it can be run again
    by its id."""
    chosen = str(form.get("archive_id") or "").strip()
    upload = form.get("archive")
    uploaded = isinstance(upload, UploadFile) and bool(upload.filename)
    if chosen and uploaded:
        raise PlanError.single("archive", "choose a file or a stored archive, not both")
    if chosen:
        try:
            got = await run_in_threadpool(archives.load, settings.db_path, chosen)
        except NotFound as exc:
            raise PlanError.single("archive_id", str(exc)) from exc
        return got, chosen
    if not isinstance(upload, UploadFile) or not upload.filename:
        raise PlanError.single(
            "archive", "choose the archive's JSON Lines file (or .gz), or a stored archive"
        )
    data = await upload.read()
    try:
        stored, got = await run_in_threadpool(
            partial(
                archives.save_and_read,
                settings.db_path,
                data,
                upload.filename,
                max_bytes=settings.max_archive_bytes,
            )
        )
    except PlanError as exc:
        raise PlanError([FieldError("archive", e.message) for e in exc.errors]) from exc
    return got, stored.id


@router.post("/season", response_class=HTMLResponse)
async def season_submit(request: Request, store: StoreDep, settings: SettingsDep) -> Response:
    form = await page_form(request)
    try:
        plan_text = form.get("plan")
        if not isinstance(plan_text, str) or not plan_text.strip():
            raise PlanError.single("plan", "paste the plan's JSON")
        plan = validate(Plan, jsonsafe.loads(plan_text, "plan"))
        check_sample_cap(plan, settings)
        archive, archive_id = await _archive_of(form, settings)
        every_text = str(form.get("every") or "1")
        if not every_text.isdigit():
            raise PlanError.single("every", f"{every_text!r}: a whole number of 1 or more")
        timezone = str(form.get("timezone") or "").strip() or None
        job_id = await run_in_threadpool(
            request.app.state.season_jobs.start,
            store,
            plan,
            list(archive.hours),
            sampling=season.Sampling(int(every_text), form.get("daylight_only") == "on"),
            timezone=timezone,
            bad_lines=list(archive.bad),
            chunk_hours=season.DEFAULT_CHUNK_HOURS,
            archive_id=archive_id,
        )
    except PlanError as exc:
        return _start_page(request, settings, exc.errors, 422)
    return RedirectResponse(f"/season/{job_id}", 303)


@router.get("/season/{job_id}", response_class=HTMLResponse)
def season_job_page(request: Request, job_id: str, store: StoreDep) -> Response:
    row = store.get_job(job_id)
    if row is None:
        raise NotFound(f"no job {job_id}")
    figures: dict[str, Any] = {}
    answer = row.result if row.state == "done" else None
    if answer is not None:
        figures["heat"] = heatmap_figure(answer)
        if answer.get("timezone"):
            figures["heat_local"] = heatmap_figure(answer, local=True)
        plan_data = row.inputs.get("plan")
        features = features_local(Plan.model_validate(plan_data)) if plan_data else []
        figures["landings"] = landings_figure(answer, features, unitsys.for_request(request))
    site = (row.inputs.get("plan") or {}).get("site") or {}
    context = {
        "job": row,
        "answer": answer,
        "figures": figures,
        "active": "season",
        "site_name": site.get("name", "Launch site"),
    }
    return render_form_page(request, "season_job.html", context)


@router.post("/season/{job_id}/cancel", response_class=HTMLResponse)
async def season_cancel(request: Request, job_id: str, store: StoreDep) -> Response:
    return await cancel_and_return(request, store, job_id, f"/season/{job_id}")
