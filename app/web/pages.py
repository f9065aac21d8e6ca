"""HTML pages (Jinja). Every page has a JSON twin built by the same function."""

from __future__ import annotations

from fastapi import APIRouter

router = APIRouter(tags=["pages"])
