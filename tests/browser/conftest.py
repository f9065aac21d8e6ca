"""The app served by uvicorn on 127.0.0.1 (a free port, a temporary SQLite file) and a
headless Debian chromium driven by Playwright, recording every request the page makes."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"
LAUNCH_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-gpu",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    from app.config import get_settings
    from app.main import create_app
    from tests.ops.conftest import live_server

    db = tmp_path_factory.mktemp("browser") / "rso.sqlite3"
    with live_server(create_app(get_settings(db_path=db, workers=2, queue_size=8))) as base:
        yield base


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    if not CHROMIUM.exists():
        pytest.skip(
            "Debian's chromium is not installed at /usr/bin/chromium (apt-get install chromium)"
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        chromium = pw.chromium.launch(executable_path=str(CHROMIUM), args=LAUNCH_ARGS)
        yield chromium
        chromium.close()


class RecordedPage:
    """A page with every request URL it made (to prove nothing left 127.0.0.1)."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.requests: list[str] = []
        self.console_errors: list[str] = []
        page.on("request", lambda request: self.requests.append(request.url))
        page.on(
            "console",
            lambda msg: self.console_errors.append(msg.text) if msg.type == "error" else None,
        )
        page.on("pageerror", lambda exc: self.console_errors.append(str(exc)))

    def outside_requests(self) -> list[str]:
        local = ("http://127.0.0.1:", "data:", "blob:", "about:")
        return [url for url in self.requests if not url.startswith(local)]

    def screenshot(self, name: str) -> Path:
        ARTIFACTS.mkdir(exist_ok=True)
        path = ARTIFACTS / name
        self.page.screenshot(path=str(path), full_page=True)
        return path


def open_page(browser: Any, width: int, height: int) -> tuple[Any, RecordedPage]:
    context = browser.new_context(viewport={"width": width, "height": height})
    return context, RecordedPage(context.new_page())


@pytest.fixture
def desktop(browser: Any) -> Iterator[RecordedPage]:
    context, page = open_page(browser, 1366, 768)
    yield page
    context.close()


@pytest.fixture
def tablet(browser: Any) -> Iterator[RecordedPage]:
    context, page = open_page(browser, 800, 1280)
    yield page
    context.close()
