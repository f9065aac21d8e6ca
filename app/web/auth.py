"""Write protection: a bearer token for the API, a login session and CSRF for the pages.

With ``RSO_API_TOKEN`` set, every write needs it: the API takes ``Authorization: Bearer
<token>``; the pages take a login form that starts a session. Reads stay open. Without a
token, :func:`bind_problem` keeps ``rsoplan serve`` on the loopback interface and
app/web/hosts.py refuses writes that arrive on any other (whatever started the server).

Sessions live in the database (``sessions``): the cookie holds 256 random bits, the table
their SHA-256, the token's fingerprint and the expiry. A logout deletes the row, and a new
token ends every session made under the old one, so a copied cookie stops working.

Page forms always carry a CSRF token, because even a loopback-only server can be posted to
by a hostile web page open in the same browser: with a session, the HMAC of the session's
id (bound to it: another session's token, or one from before the login, is refused);
without one, the HMAC of a random nonce kept in a cookie. HMAC-SHA256 from the standard
library, keyed by ``RSO_SECRET_KEY`` or, when unset, a random key per process.

Failed logins and wrong bearer tokens are counted per client (app/web/ratelimit.py): after
a few, 429 with ``Retry-After`` and a backoff that doubles. Cookies are ``Secure`` when the
request came over HTTPS (directly, or from a proxy listed in RSO_TRUSTED_PROXIES).
"""

from __future__ import annotations

import hashlib
import hmac
import ipaddress
import re
import secrets
from typing import Annotated, Any
from urllib.parse import quote

from fastapi import APIRouter, Depends, FastAPI, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import HTMLResponse, JSONResponse, RedirectResponse
from starlette.datastructures import FormData

from app.config import Settings
from app.store import Store
from app.web.ratelimit import Backoff, TooManyAttempts, client_key
from app.web.templating import render

SESSION_COOKIE = "rso_session"
CSRF_COOKIE = "rso_csrf"
CSRF_FIELD = "csrf_token"
CSRF_HEADER = "X-CSRF-Token"
SESSION_SECONDS = 12 * 3600
# A session cookie as create_session makes it (token_urlsafe(32)): anything else is no
# session, without a database read (and never a 500, whatever bytes the cookie holds).
_SESSION_VALUE = re.compile(r"[A-Za-z0-9_-]{43}")


class NotAuthorized(Exception):
    """An API write without the token (401)."""


class LoginRequired(Exception):
    """A page write without a session: off to the login form, then back."""

    def __init__(self, next_path: str) -> None:
        super().__init__(next_path)
        self.next_path = next_path


class CsrfRejected(Exception):
    """A page form without a valid CSRF token (403)."""


# -- signing -----------------------------------------------------------------------------


def _key(request: Request) -> bytes:
    key: bytes = request.app.state.session_key
    return key


def _sign(key: bytes, message: str) -> str:
    return hmac.new(key, message.encode("utf-8"), hashlib.sha256).hexdigest()


def _same(a: str, b: str) -> bool:
    return hmac.compare_digest(a.encode("utf-8"), b.encode("utf-8"))


def _settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def token_required(settings: Settings) -> bool:
    return bool(settings.api_token)


def token_fingerprint(settings: Settings) -> str:
    # Kept with each session, so a changed token ends every session made with the old one.
    return hashlib.sha256((settings.api_token or "").encode("utf-8")).hexdigest()[:16]


def _store(request: Request) -> Store:
    store: Store = request.app.state.store
    return store


def https(request: Request) -> bool:
    """Whether the browser reached us over HTTPS (the scheme a trusted proxy reported)."""
    return request.url.scheme == "https"


def make_session(request: Request) -> str:
    """Start a server-side session; the cookie's value."""
    cookie, session_id = _store(request).create_session(
        token_fingerprint(_settings(request)), SESSION_SECONDS
    )
    request.state.session_id = session_id
    return cookie


def current_session(request: Request) -> str | None:
    """The id of this request's live session (looked up once per request), or None."""
    if hasattr(request.state, "session_id"):
        found: str | None = request.state.session_id
        return found
    value = request.cookies.get(SESSION_COOKIE, "")
    found = None
    if token_required(_settings(request)) and _SESSION_VALUE.fullmatch(value):
        found = _store(request).find_session(value, token_fingerprint(_settings(request)))
    request.state.session_id = found
    return found


def session_valid(request: Request) -> bool:
    return current_session(request) is not None


def csrf_token(request: Request) -> str:
    """The token for this browser's forms: bound to its session when it has one, else to
    a nonce, which :func:`attach_csrf_cookie` sets as a cookie on the response."""
    session_id = current_session(request)
    if session_id is not None:
        return _sign(_key(request), f"csrf-session:{session_id}")
    nonce = request.cookies.get(CSRF_COOKIE)
    if not nonce:
        nonce = getattr(request.state, "new_csrf_nonce", None) or secrets.token_hex(16)
        request.state.new_csrf_nonce = nonce
    return _sign(_key(request), f"csrf:{nonce}")


def attach_csrf_cookie(request: Request, response: Response) -> Response:
    """Set the nonce cookie when :func:`csrf_token` made a new one for this response."""
    nonce = getattr(request.state, "new_csrf_nonce", None)
    if nonce:
        response.set_cookie(
            CSRF_COOKIE, nonce, httponly=True, samesite="strict", secure=https(request)
        )
    return response


def render_form_page(
    request: Request, name: str, context: dict[str, Any], status_code: int = 200
) -> HTMLResponse:
    """Render a page whose forms carry ``csrf_token`` (put in the context here)."""
    context = {**context, "csrf_token": csrf_token(request), "login": login_data(request)}
    response = render(request, name, context, status_code)
    attach_csrf_cookie(request, response)
    return response


def _csrf_ok(request: Request, token: object) -> bool:
    if not isinstance(token, str):
        return False
    session_id = current_session(request)
    if session_id is not None:
        return _same(token, _sign(_key(request), f"csrf-session:{session_id}"))
    nonce = request.cookies.get(CSRF_COOKIE)
    if not nonce:
        return False
    return _same(token, _sign(_key(request), f"csrf:{nonce}"))


# -- the checks --------------------------------------------------------------------------


def check_page_write(request: Request, form: Any, *, login: bool = True) -> None:
    """A page form's POST: a valid CSRF token always (the form's field, or the header the
    pages' scripts send); a session when a token is set."""
    if not _csrf_ok(request, form.get(CSRF_FIELD) or request.headers.get(CSRF_HEADER)):
        raise CsrfRejected("the form's CSRF token is missing or wrong; reload the page")
    if login and token_required(_settings(request)) and not session_valid(request):
        raise LoginRequired(request.url.path)


async def page_form(request: Request, *, login: bool = True) -> FormData:
    """The body of a page form's POST, checked by :func:`check_page_write` before anything
    reads it: the head of every page route that writes or computes."""
    form = await request.form()
    check_page_write(request, form, login=login)
    return form


def require_api_write(request: Request) -> None:
    """An API write: the bearer token, or (for the pages' own scripts) a session plus the
    CSRF header. Nothing is needed when no token is configured (loopback only)."""
    settings = _settings(request)
    if not token_required(settings):
        return
    authorization = request.headers.get("authorization", "")
    if authorization:
        limiter = _failures(request)
        key = client_key(request)
        limiter.check(key, "tokens")
        scheme, _, given = authorization.partition(" ")
        if scheme.lower() == "bearer" and _same(given.strip(), settings.api_token or ""):
            limiter.succeeded(key)
            request.state.authenticated = True
            return
        limiter.failed(key)
    elif session_valid(request) and _csrf_ok(request, request.headers.get(CSRF_HEADER)):
        request.state.authenticated = True
        return
    raise NotAuthorized(
        "this server needs its token for writes: send 'Authorization: Bearer <RSO_API_TOKEN>'"
    )


def _failures(request: Request) -> Backoff:
    limiter: Backoff = request.app.state.auth_failures
    return limiter


def authenticated(request: Request) -> bool:
    """Whether this request carries the token or a session (for the fair share of the
    simulations: app/web/runner.py). Without a token configured, every request is."""
    settings = _settings(request)
    if not token_required(settings):
        return True
    if getattr(request.state, "authenticated", False) or session_valid(request):
        return True
    scheme, _, given = request.headers.get("authorization", "").partition(" ")
    return scheme.lower() == "bearer" and _same(given.strip(), settings.api_token or "")


def require_page_login(request: Request) -> None:
    """A page form that writes, on a server with a token: a session first, checked from
    the cookie before the form's body is read (its CSRF token, in the body, after)."""
    if token_required(_settings(request)) and not session_valid(request):
        raise LoginRequired(request.url.path)


PageLogin = Depends(require_page_login)
ApiWrite = Depends(require_api_write)
ApiWriteDep = Annotated[None, ApiWrite]


# -- serving -----------------------------------------------------------------------------


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def published_host(published_on: str) -> str | None:
    """The host address of a Docker-style publish spec: "127.0.0.1:8000" -> 127.0.0.1,
    "[::1]:8000" -> ::1, "8000" (every interface) -> 0.0.0.0; None when unset."""
    spec = published_on.strip()
    if not spec:
        return None
    if spec.startswith("["):
        return spec[1:].split("]", 1)[0]
    host, sep, _port = spec.rpartition(":")
    return host if sep and host else "0.0.0.0"


def bind_problem(settings: Settings) -> str | None:
    """Why the server must not start on this host, or None."""
    if token_required(settings):
        return None
    published = published_host(settings.published_on)
    if published is not None and not _is_loopback(published):
        return (
            f"refusing to start: the port is published on {published} (RSO_PUBLISH), beyond "
            "this laptop, and there is no token: anyone on the network could change plans "
            "and decisions. Set RSO_API_TOKEN (16 characters or more), or publish on "
            "127.0.0.1 only."
        )
    if _is_loopback(settings.host):
        return None
    if settings.allow_remote_without_token:
        return None
    return (
        f"refusing to listen on {settings.host} without a token: anyone on the network could "
        "change plans and decisions. Set RSO_API_TOKEN, or listen on 127.0.0.1. (A container "
        "that binds 0.0.0.0 inside but is published on 127.0.0.1 only may set "
        "RSO_ALLOW_REMOTE_WITHOUT_TOKEN=1.)"
    )


def startup_message(settings: Settings) -> str:
    if token_required(settings):
        return "writes need the token (RSO_API_TOKEN); reads are open"
    if _is_loopback(settings.host):
        return (
            "no RSO_API_TOKEN: listening on this machine only (127.0.0.1); "
            "set RSO_API_TOKEN to share the app on a network"
        )
    return (
        f"no RSO_API_TOKEN and listening on {settings.host} because "
        "RSO_ALLOW_REMOTE_WITHOUT_TOKEN is set: publish the port on 127.0.0.1 only"
    )


# -- wiring ------------------------------------------------------------------------------


def install(app: FastAPI, settings: Settings) -> None:
    """The signing key, the handlers of the three refusals and the login pages."""
    app.state.session_key = (
        settings.secret_key.encode("utf-8") if settings.secret_key else secrets.token_bytes(32)
    )
    # Failed logins and wrong bearer tokens, per client (one table: a guesser cannot get
    # twice the tries by alternating the two).
    app.state.auth_failures = Backoff()

    @app.exception_handler(TooManyAttempts)
    async def _too_many(request: Request, exc: TooManyAttempts) -> Response:
        headers = {"Retry-After": exc.retry_after}
        if request.url.path == "/login" and request.method == "POST":
            context = _login_context(request, error=str(exc))
            response = render_form_page(request, "login.html", context, 429)
            response.headers.update(headers)
            return response
        body = {"errors": [{"field": "authorization", "message": str(exc)}]}
        return JSONResponse(body, 429, headers=headers)

    @app.exception_handler(NotAuthorized)
    async def _unauthorized(_request: Request, exc: NotAuthorized) -> JSONResponse:
        body = {"errors": [{"field": "authorization", "message": str(exc)}]}
        return JSONResponse(body, 401, headers={"WWW-Authenticate": "Bearer"})

    @app.exception_handler(LoginRequired)
    async def _login(_request: Request, exc: LoginRequired) -> RedirectResponse:
        return RedirectResponse(f"/login?next={quote(exc.next_path)}", 303)

    @app.exception_handler(CsrfRejected)
    async def _csrf(request: Request, exc: CsrfRejected) -> Response:
        accept = request.headers.get("accept", "")
        if request.url.path.endswith(".json") or (
            "application/json" in accept and "text/html" not in accept
        ):
            body = {"errors": [{"field": CSRF_FIELD, "message": str(exc)}]}
            return JSONResponse(body, 403)
        context = _login_context(request, error=str(exc))
        return render_form_page(request, "login.html", context, 403)

    app.include_router(router)


# -- the login pages ---------------------------------------------------------------------

router = APIRouter(tags=["pages"])


def _safe_next(value: object) -> str:
    # Only a path on this site: never an absolute URL or "//host" (an open redirect).
    if isinstance(value, str) and value.startswith("/") and not value.startswith("//"):
        return value
    return "/plans"


def _login_context(
    request: Request, error: str | None = None, nxt: str = "/plans"
) -> dict[str, Any]:
    return {**login_data(request), "next": _safe_next(nxt), "error": error}


def login_data(request: Request) -> dict[str, Any]:
    return {
        "token_required": token_required(_settings(request)),
        "logged_in": session_valid(request),
    }


@router.get("/login", response_class=HTMLResponse)
def login_page(request: Request, next: str = "/plans") -> HTMLResponse:
    return render_form_page(request, "login.html", _login_context(request, nxt=next))


@router.get("/login.json")
def login_json(request: Request) -> dict[str, Any]:
    return login_data(request)


@router.post("/login", response_model=None)
async def login(request: Request) -> Response:
    form = await page_form(request, login=False)
    settings = _settings(request)
    target = _safe_next(form.get("next"))
    if not token_required(settings):
        return RedirectResponse(target, 303)
    limiter, key = _failures(request), client_key(request)
    limiter.check(key, "logins")  # a 429 while locked out, right token or not
    given = form.get("token")
    if not isinstance(given, str) or not _same(given, settings.api_token or ""):
        limiter.failed(key)
        context = _login_context(request, error="that is not this server's token", nxt=target)
        return render_form_page(request, "login.html", context, 401)
    limiter.succeeded(key)
    old = request.cookies.get(SESSION_COOKIE)
    if old:
        await run_in_threadpool(_store(request).end_session, old)
    response = RedirectResponse(target, 303)
    response.set_cookie(
        SESSION_COOKIE,
        await run_in_threadpool(make_session, request),
        max_age=SESSION_SECONDS,
        httponly=True,
        samesite="strict",
        secure=https(request),
    )
    return response


@router.post("/logout", response_model=None)
async def logout(request: Request) -> Response:
    await page_form(request, login=False)
    cookie = request.cookies.get(SESSION_COOKIE)
    if cookie:
        # The server forgets the session: a copy of the cookie is worth nothing now.
        await run_in_threadpool(_store(request).end_session, cookie)
    response = RedirectResponse("/plans", 303)
    response.delete_cookie(SESSION_COOKIE, httponly=True, samesite="strict", secure=https(request))
    return response
