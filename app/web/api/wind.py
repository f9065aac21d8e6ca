"""JSON routes for wind (see ../shared/spec/API.md); routes are added by the issue that builds them."""

from __future__ import annotations

from fastapi import APIRouter

router = APIRouter(prefix="/api/v1", tags=["wind"])
