"""The body guard: size limits, content types and the JSON check, before any route reads.

:class:`BodyLimitMiddleware` answers 413 for a body over ``settings.max_body_bytes`` (over
``settings.max_upload_bytes`` for ``multipart/form-data`` and the JSON document upload routes
in :data:`UPLOAD_PATHS`; ``settings.max_archive_bytes`` for a season archive upload to
:data:`ARCHIVE_PATHS`), decided on ``Content-Length`` before anything is read and again on
the bytes actually streamed (a chunked request has no ``Content-Length``); 400 for a
``Content-Length`` that is not a number; 415 for a body sent to ``/api/`` in a type the API
does not read (it reads JSON, and multipart for uploads); 422 for a JSON body that
:func:`app.jsonsafe.loads` refuses (broken, not UTF-8, NaN, out-of-range numbers, unpaired
surrogates, nesting past ``MAX_JSON_DEPTH``), so no route's own ``json.loads`` or recursive
code meets such a body. The 415 also closes the door on cross-site "simple" POSTs
(``text/plain`` and form types need no CORS preflight; ``application/json`` does, and the
app answers no preflight).
"""

from __future__ import annotations

from fastapi.responses import JSONResponse
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import Headers
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app import jsonsafe
from app.errors import PlanError, error_body
from app.web.http_errors import answer_unless_started, error_response

_API_PREFIX = "/api/"
_BODY_METHODS = frozenset({"POST", "PUT", "PATCH"})
_UPLOAD_TYPE = "multipart/form-data"
# JSON routes that take a whole document (a plan export), so the upload limit applies.
UPLOAD_PATHS = frozenset({"/api/v1/plans/import"})
TILES_PATH = "/api/v1/tiles"  # an MBTiles upload: RSO_MAX_TILES_BYTES
# A season archive upload (a year of hours, docs/season.md): RSO_MAX_ARCHIVE_BYTES.
ARCHIVE_PATHS = frozenset({"/api/v1/archives", "/season"})
# A body larger than this is checked in a worker thread, not on the event loop (a 5 MB plan
# export takes tens of milliseconds to parse; a plan of a few kB, well under one).
_INLINE_CHECK_BYTES = 64_000


class BodyTooLarge(StarletteHTTPException):
    """Raised from ``receive`` when the streamed body passes the limit (answered 413)."""

    def __init__(self, limit: int) -> None:
        message = f"the request body is larger than this server's limit of {limit} bytes"
        super().__init__(413, message)
        self.limit = limit


def _media_type(content_type: str) -> str:
    return content_type.split(";", 1)[0].strip().lower()


def _is_json(media_type: str) -> bool:
    return media_type == "application/json" or (
        media_type.startswith("application/") and media_type.endswith("+json")
    )


def check_json(raw: bytes) -> None:
    """The body guard's check: :func:`app.jsonsafe.loads` on a non-empty body (an empty one
    is left to the route, "required"); raises its :class:`PlanError`."""
    if raw.strip():
        jsonsafe.loads(raw)


class BodyLimitMiddleware:
    """413 on a body over the limit (Content-Length or streamed), 415 on a wrong API type,
    422 on a JSON body that :func:`check_json` refuses."""

    def __init__(
        self,
        app: ASGIApp,
        max_body_bytes: int,
        max_upload_bytes: int,
        max_tiles_bytes: int | None = None,
        max_archive_bytes: int | None = None,
    ) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes
        self.max_upload_bytes = max_upload_bytes
        # An offline map (MBTiles) is larger than any plan document: its own limit.
        self.max_tiles_bytes = max_tiles_bytes or max_upload_bytes
        self.max_archive_bytes = max_archive_bytes or max_upload_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = Headers(scope=scope)
        media_type = _media_type(headers.get("content-type", ""))
        multipart = media_type == _UPLOAD_TYPE
        upload = multipart or scope["path"] in UPLOAD_PATHS
        limit = self.max_upload_bytes if upload else self.max_body_bytes
        if multipart and scope["path"] == TILES_PATH:
            limit = self.max_tiles_bytes
        if multipart and scope["path"] in ARCHIVE_PATHS:
            limit = self.max_archive_bytes

        declared: int | None = None
        raw_length = headers.get("content-length")
        if raw_length is not None:
            try:
                declared = int(raw_length)
                if declared < 0:
                    raise ValueError(raw_length)
            except ValueError:
                await error_response(400, "content-length", "not a byte count")(
                    scope, receive, send
                )
                return
            if declared > limit:
                await _too_large(declared, limit)(scope, receive, send)
                return

        chunked = "chunked" in headers.get("transfer-encoding", "").lower()
        has_body = chunked or bool(declared)
        is_json = _is_json(media_type)
        if (
            has_body
            and scope["method"] in _BODY_METHODS
            and scope["path"].startswith(_API_PREFIX)
            and not (is_json or multipart)
        ):
            got = media_type or "no Content-Type"
            await error_response(
                415,
                "content-type",
                f"send the body as JSON with 'Content-Type: application/json' (got {got})",
            )(scope, receive, send)
            return

        received = 0

        async def limited_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise BodyTooLarge(limit)
            return message

        app_receive: Receive = limited_receive
        if has_body and is_json and scope["method"] in _BODY_METHODS:
            # Read the whole (bounded) body, check it, and hand the same bytes on.
            try:
                raw, disconnected = await _read_body(limited_receive)
            except BodyTooLarge:
                await _too_large(None, limit)(scope, receive, send)
                return
            if disconnected:
                return
            try:
                if len(raw) > _INLINE_CHECK_BYTES:
                    await run_in_threadpool(check_json, raw)  # keep the event loop free
                else:
                    check_json(raw)
            except PlanError as exc:
                await JSONResponse(error_body(exc.errors), 422)(scope, receive, send)
                return
            app_receive = _replay(raw, receive)

        # Normally the routes' exception middleware answers a BodyTooLarge; this catches a
        # read made outside the routes.
        await answer_unless_started(
            self.app,
            scope,
            receive,
            send,
            app_receive=app_receive,
            caught=BodyTooLarge,
            answer=lambda: _too_large(None, limit),
        )


def _too_large(declared: int | None, limit: int) -> JSONResponse:
    size = f" ({declared} bytes)" if declared is not None else ""
    return error_response(
        413,
        "body",
        f"the request body{size} is larger than this server's limit of {limit} bytes",
        headers={"Connection": "close"},
    )


async def _read_body(receive: Receive) -> tuple[bytes, bool]:
    """The whole body, and whether the client went away before sending it."""
    chunks: list[bytes] = []
    while True:
        message = await receive()
        if message["type"] == "http.disconnect":
            return b"", True
        chunks.append(message.get("body", b""))
        if not message.get("more_body", False):
            return b"".join(chunks), False


def _replay(raw: bytes, receive: Receive) -> Receive:
    """A ``receive`` that gives the already-read body once, then the client's own events."""
    sent = False

    async def replay() -> Message:
        nonlocal sent
        if not sent:
            sent = True
            return {"type": "http.request", "body": raw, "more_body": False}
        return await receive()

    return replay
