"""GET /healthz: liveness, answered on the event loop without touching the simulation pool."""

from __future__ import annotations

from fastapi import APIRouter

from app import MODEL_VERSION, __version__

router = APIRouter()


@router.get("/healthz", tags=["health"])
async def healthz() -> dict[str, str]:
    return {"status": "ok", "version": __version__, "model_version": MODEL_VERSION}
