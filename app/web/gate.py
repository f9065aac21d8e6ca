"""Writes from another site are refused, and API writes are authorised before their body
is read.

- :class:`SameOriginWritesMiddleware`: a request other than GET/HEAD/OPTIONS that a browser
  marks as coming from another site is refused with 403: ``Sec-Fetch-Site`` other than
  ``same-origin`` or ``none`` (typed or bookmarked), or, from a browser too old to send
  that, an ``Origin`` that is not this server's own (scheme and Host; ``null``
  included). Browsers send these on every cross-site POST, including the "simple" ones (a
  multipart or text/plain form) that need no CORS preflight, which is how a hostile page
  could otherwise write motors to a tokenless server on 127.0.0.1. A client that is not a
  browser (curl, the CLI, scripts) sends neither and is not affected; the token and CSRF
  rules still apply to it.
- :class:`WriteAuthMiddleware`: an API route that needs the token (``ApiWrite``) is checked
  for it (or a session and its CSRF header) from the headers alone, before the body guard
  reads and parses a body of up to a megabyte, so an unauthorised client cannot make the
  server parse its bodies. The route's own dependency checks again (the same rule).
- :class:`BodyTimeoutMiddleware`: a request body that does not arrive within
  ``RSO_BODY_TIMEOUT_S`` between two chunks (a client trickling bytes to hold a
  connection and a slot) is answered 408 and the connection closed.
"""

from __future__ import annotations

import asyncio
import re
from collections.abc import Iterator
from typing import Any

from fastapi import FastAPI
from fastapi.routing import APIRoute
from starlette.datastructures import Headers
from starlette.requests import Request
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.config import Settings
from app.web.http_errors import answer_unless_started, error_response

SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
ALLOWED_FETCH_SITES = frozenset({"same-origin", "none"})


def cross_site_reason(scope: Scope) -> str | None:
    """Why this write looks cross-site, or None."""
    headers = Headers(scope=scope)
    site = headers.get("sec-fetch-site")
    if site is not None:
        # The browser's own word, when it gives it. (Origin alone would not do: under the
        # pages' Referrer-Policy no-referrer, a browser sends "Origin: null" on a form POST
        # of this very site.)
        if site.strip().lower() not in ALLOWED_FETCH_SITES:
            return f"a write from another site (Sec-Fetch-Site: {site}) is refused"
        return None
    origin = headers.get("origin")
    if origin is not None:
        own = f"{scope.get('scheme', 'http')}://{headers.get('host', '')}".lower()
        if origin.strip().lower() != own:
            return f"a write from another origin ({origin}, this server is {own}) is refused"
    return None


class SameOriginWritesMiddleware:
    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and scope["method"] not in SAFE_METHODS:
            reason = cross_site_reason(scope)
            if reason is not None:
                await error_response(403, "origin", reason)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def _routes(routes: Any) -> Iterator[Any]:
    """Every API route (with its full path), through FastAPI's included routers."""
    for route in routes:
        if isinstance(route, APIRoute):
            yield route
        elif hasattr(route, "effective_route_contexts"):
            yield from route.effective_route_contexts()


def _needs_token(dependant: Any, check: Any) -> bool:
    stack = [dependant]
    while stack:
        node = stack.pop()
        if getattr(node, "call", None) is check:
            return True
        stack.extend(getattr(node, "dependencies", []))
    return False


class WriteAuthMiddleware:
    def __init__(self, app: ASGIApp, fastapi_app: FastAPI, settings: Settings) -> None:
        self.app = app
        self.fastapi_app = fastapi_app
        self.settings = settings
        self._guarded: list[tuple[re.Pattern[str], frozenset[str]]] | None = None

    def guarded(self) -> list[tuple[re.Pattern[str], frozenset[str]]]:
        """The (path pattern, methods) of the routes that need the token (found once)."""
        if self._guarded is None:
            from app.web.auth import require_api_write

            self._guarded = [
                (route.path_regex, frozenset(route.methods or ()))
                for route in _routes(self.fastapi_app.router.routes)
                if _needs_token(route.dependant, require_api_write)
            ]
        return self._guarded

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if (
            scope["type"] != "http"
            or scope["method"] in SAFE_METHODS
            or not self.settings.api_token
            or not any(
                scope["method"] in methods and pattern.match(scope["path"])
                for pattern, methods in self.guarded()
            )
        ):
            await self.app(scope, receive, send)
            return
        from app.web.auth import NotAuthorized, require_api_write
        from app.web.ratelimit import TooManyAttempts

        request = Request(scope)  # headers and cookies only: the body is not touched
        request.scope.setdefault("app", self.fastapi_app)
        try:
            require_api_write(request)
        except NotAuthorized as exc:
            headers = {"WWW-Authenticate": "Bearer"}
            await error_response(401, "authorization", str(exc), headers=headers)(
                scope, receive, send
            )
            return
        except TooManyAttempts as exc:
            headers = {"Retry-After": exc.retry_after}
            await error_response(429, "authorization", str(exc), headers=headers)(
                scope, receive, send
            )
            return
        await self.app(scope, receive, send)


class _SlowBody(Exception):
    pass


class BodyTimeoutMiddleware:
    def __init__(self, app: ASGIApp, timeout_s: float) -> None:
        self.app = app
        self.timeout_s = timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        body_done = False

        async def timed_receive() -> Message:
            nonlocal body_done
            if body_done:  # after the body: waiting for a disconnect is not a slow body
                return await receive()
            try:
                message = await asyncio.wait_for(receive(), self.timeout_s)
            except TimeoutError as exc:
                raise _SlowBody from exc
            if message["type"] != "http.request" or not message.get("more_body", False):
                body_done = True
            return message

        message = f"the request body did not arrive within {self.timeout_s:g} s"
        await answer_unless_started(
            self.app,
            scope,
            receive,
            send,
            app_receive=timed_receive,
            caught=_SlowBody,
            answer=lambda: error_response(408, "body", message, headers={"Connection": "close"}),
        )


def install(app: FastAPI, settings: Settings) -> None:
    """The guards, outside the body guard (called from app.web.hosts.install)."""
    app.add_middleware(BodyTimeoutMiddleware, timeout_s=settings.body_timeout_s)
    app.add_middleware(WriteAuthMiddleware, fastapi_app=app, settings=settings)
    app.add_middleware(SameOriginWritesMiddleware)
