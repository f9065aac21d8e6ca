"""Issue 16: writes from another site refused (Origin / Sec-Fetch-Site), and API writes
authorised before their body is read."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from app.config import get_settings
from app.main import create_app
from app.web import bodyguard

K450 = b"K450 54 400 0 1.2 2.5 TEST\n0.1 500\n2.0 400\n3.0 0\n"
TOKEN = "correct-horse-battery-staple"


def _client(tmp_path: Path, **overrides: Any) -> TestClient:
    settings = get_settings(db_path=tmp_path / "rso.sqlite3", workers=1, **overrides)
    return TestClient(create_app(settings))


def _motors(c: TestClient) -> int:
    n: int = c.app.state.store.counts()["motors"]  # type: ignore[attr-defined]
    return n


def test_a_cross_site_multipart_post_to_motors_is_refused(tmp_path: Path) -> None:
    """The hole: a hostile page's form (multipart needs no CORS preflight) wrote motors to
    a tokenless server on 127.0.0.1 through the RSO's browser."""
    files = {"file": ("k.eng", K450, "text/plain")}
    with _client(tmp_path) as c:
        for headers in (
            {"Origin": "https://evil.example", "Sec-Fetch-Site": "cross-site"},
            {"Origin": "https://evil.example"},  # an older browser: Origin only
            {"Sec-Fetch-Site": "cross-site"},
            {"Sec-Fetch-Site": "same-site"},  # another port of this host: another origin
            {"Origin": "null"},  # a sandboxed frame or a data: page (old browser)
        ):
            r = c.post("/api/v1/motors", files=files, headers=headers)
            assert r.status_code == 403, headers
            assert r.json()["errors"][0]["field"] == "origin"
        assert _motors(c) == 0
        # The app's own page (same origin), a typed request, and a script with no browser.
        own = {"Origin": "http://testserver", "Sec-Fetch-Site": "same-origin"}
        assert c.post("/api/v1/motors", files=files, headers=own).status_code == 201
        typed = {"Sec-Fetch-Site": "none"}
        assert c.post("/api/v1/motors", files=files, headers=typed).status_code == 201
        # Under Referrer-Policy no-referrer a browser's own form POST says "Origin: null".
        own_form = {"Origin": "null", "Sec-Fetch-Site": "same-origin"}
        assert c.post("/api/v1/motors", files=files, headers=own_form).status_code == 201
        assert c.post("/api/v1/motors", files=files).status_code == 201
        # Reads are not affected.
        assert c.get("/api/v1/motors", headers={"Sec-Fetch-Site": "cross-site"}).status_code == 200


def test_a_cross_site_page_form_is_refused(tmp_path: Path) -> None:
    with _client(tmp_path) as c:
        r = c.post("/plans", data={"plan": "{}"}, headers={"Origin": "https://evil.example"})
        assert r.status_code == 403


def test_api_writes_are_authorised_before_the_body_is_read(
    tmp_path: Path, monkeypatch: Any
) -> None:
    checked: list[int] = []
    real = bodyguard.check_json

    def watched(raw: bytes, *args: Any) -> None:
        checked.append(len(raw))
        real(raw, *args)

    monkeypatch.setattr(bodyguard, "check_json", watched)
    body = b'{"name": "' + b"x" * 500_000 + b'"}'
    with _client(tmp_path, api_token=TOKEN) as c:
        headers = {"content-type": "application/json"}
        r = c.post("/api/v1/rockets", content=body, headers=headers)
        assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
        assert checked == []  # refused on its headers: the body was never parsed
        r = c.post("/api/v1/rockets", content=body, headers={**headers, "Authorization": "x"})
        assert r.status_code == 401 and checked == []
        # A read-only computation (no token needed) still has its body checked.
        c.post("/api/v1/motors/parse", content=b'{"text": "x"}', headers=headers)
        assert checked == [13]
        ok = c.post(
            "/api/v1/rockets",
            content=b"{}",
            headers={**headers, "Authorization": f"Bearer {TOKEN}"},
        )
        assert ok.status_code == 422 and checked == [13, 2]  # authorised, then parsed


def test_a_trickled_body_is_cut_off_with_408(tmp_path: Path) -> None:
    import socket
    import time

    from tests.ops.conftest import live_server

    app = create_app(get_settings(db_path=tmp_path / "rso.sqlite3", body_timeout_s=0.5))
    with live_server(app) as base:
        port = int(base.rsplit(":", 1)[1])
        with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
            s.sendall(
                b"POST /api/v1/motors/parse HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                b"Content-Type: application/json\r\nContent-Length: 100\r\n\r\n" + b'{"text": '
            )
            start = time.monotonic()
            answer = s.recv(4096)
            waited = time.monotonic() - start
            # The head and the body may come in separate packets on a busy machine: read
            # on until the server closes or the body is in.
            while b"did not arrive" not in answer:
                more = s.recv(4096)
                if not more:
                    break
                answer += more
    assert answer.startswith(b"HTTP/1.1 408"), answer[:200]
    assert b"did not arrive within 0.5 s" in answer
    assert 0.4 < waited < 5


def test_page_writes_check_the_session_before_reading_the_form(
    tmp_path: Path, monkeypatch: Any
) -> None:
    from starlette.requests import Request

    read: list[str] = []
    real = Request.form

    def watched(self: Request, *args: Any, **kwargs: Any) -> Any:
        read.append(self.url.path)
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Request, "form", watched)
    files = {"file": ("plan.json", b"{" + b" " * 400_000 + b"}", "application/json")}
    with _client(tmp_path, api_token=TOKEN) as c:
        for path in ("/plans", "/plans/import", "/plans/p/assessments", "/assessments/a/decisions"):
            r = c.post(path, files=files, follow_redirects=False)
            assert r.status_code == 303 and r.headers["location"] == f"/login?next={path}"
        assert read == []  # sent to the login form on the cookie alone
