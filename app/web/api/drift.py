"""JSON routes for drift (API.md); the issue that builds them adds the routes."""

from __future__ import annotations

from fastapi import APIRouter

router = APIRouter(prefix="/api/v1", tags=["drift"])
