"""HTML pages (Jinja). Every page has a JSON twin built by the same function."""

from __future__ import annotations

from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from app.paths import plotly_js, static_dir

router = APIRouter(tags=["pages"])


@router.get("/static/vendor/plotly.min.js", include_in_schema=False)
def plotly_bundle() -> FileResponse:
    """plotly.js from the installed plotly package: no copy in the repository, no CDN."""
    return FileResponse(
        plotly_js(),
        media_type="text/javascript",
        headers={"Cache-Control": "public, max-age=86400"},
    )


def mount_static(app: FastAPI) -> None:
    """Serve static/ at /static (after the routers, so the plotly route above wins)."""
    app.mount("/static", StaticFiles(directory=str(static_dir())), name="static")
