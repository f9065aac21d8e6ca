"""Shared fixtures: a real app on a real SQLite file in a temporary folder, the example plan."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from app.config import Settings, get_settings
from app.examples import example_plan
from app.main import create_app


@pytest.fixture
def settings(tmp_path: Path) -> Settings:
    return get_settings(db_path=tmp_path / "rso.sqlite3", workers=2, queue_size=8)


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(settings)) as c:
        yield c


@pytest.fixture
def plan() -> dict[str, Any]:
    return example_plan()
