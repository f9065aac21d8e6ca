"""What the job pages share (the season's and the offline map's): the cancel button's POST.

Both pages show a job of the store's jobs table with a progress bar; their Cancel form posts
here through :func:`cancel_and_return`, which checks the page's CSRF token, marks the job
cancelled and goes back to the job's page (a 404 for a job the store does not have).
"""

from __future__ import annotations

from fastapi import Request
from fastapi.responses import RedirectResponse
from starlette.concurrency import run_in_threadpool

from app.errors import NotFound
from app.store import Store
from app.web.auth import page_form


async def cancel_and_return(
    request: Request, store: Store, job_id: str, back: str
) -> RedirectResponse:
    """Cancel ``job_id`` from its page's form and go ``back`` (303); NotFound (the 404
    page) when there is no such job."""
    await page_form(request)
    if await run_in_threadpool(store.cancel_job, job_id) is None:
        raise NotFound(f"no job {job_id}")
    return RedirectResponse(back, 303)
