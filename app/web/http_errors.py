"""The one error shape for answers made outside the routes, and Starlette's own HTTP errors
(404, 405, 400 on an unreadable body) in that shape instead of FastAPI's ``{"detail": ...}``;
/openapi.json describes the 422 the app really sends.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.responses import Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from app.errors import FieldError, error_body


def error_response(status: int, field: str, message: str, **kwargs: Any) -> JSONResponse:
    """An answer in the one error shape."""
    return JSONResponse(error_body([FieldError(field, message)]), status, **kwargs)


async def answer_unless_started(
    app: ASGIApp,
    scope: Scope,
    receive: Receive,
    send: Send,
    *,
    app_receive: Receive,
    caught: type[Exception],
    answer: Callable[[], Response],
) -> None:
    """A guard's call of the app inside it (``app_receive``: the guard's own receive): when
    the app raises ``caught`` before its response has started, the client gets ``answer()``
    instead; once the response has started it re-raises (half an answer cannot be taken
    back)."""
    started = False

    async def watching_send(message: Message) -> None:
        nonlocal started
        if message["type"] == "http.response.start":
            started = True
        await send(message)

    try:
        await app(scope, app_receive, watching_send)
    except caught:
        if started:
            raise
        await answer()(scope, receive, send)


_HTTP_FIELDS = {
    404: "path",
    405: "method",
    413: "body",
    415: "content-type",
}


async def _http_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    status = exc.status_code
    field = _HTTP_FIELDS.get(status, "request")
    if status == 404:
        message = f"no page or API route at {request.url.path}"
    elif status == 405:
        message = f"{request.method} is not allowed on {request.url.path}"
    elif status == 400 and exc.detail == "There was an error parsing the body":
        field, message = "body", "the body cannot be read"
    elif isinstance(exc.detail, str):
        message = exc.detail
    else:
        message = json.dumps(exc.detail)
    headers = dict(exc.headers or {})
    if status == 413:
        headers.setdefault("Connection", "close")
    return error_response(status, field, message, headers=headers or None)


_FIELD_ERROR_SCHEMA: dict[str, Any] = {
    "title": "FieldError",
    "type": "object",
    "required": ["field", "message"],
    "properties": {
        "field": {"type": "string", "title": "Field", "examples": ["rocket.dry_mass_kg"]},
        "message": {"type": "string", "title": "Message", "examples": ["must be > 0"]},
    },
}
_ERROR_BODY_SCHEMA: dict[str, Any] = {
    "title": "ErrorBody",
    "type": "object",
    "required": ["errors"],
    "properties": {
        "errors": {
            "type": "array",
            "title": "Errors",
            "items": {"$ref": "#/components/schemas/ValidationError"},
        }
    },
}


def _document_error_shape(app: FastAPI) -> None:
    """Make /openapi.json describe the 422 the app really sends (``{"errors": [...]}``).

    FastAPI documents its own ``{"detail": [...]}`` for every 422; the app answers in its one
    shape (main._install_error_handlers). The two schemas FastAPI refers to are replaced in
    place, so every ``$ref`` to them stays valid.
    """
    build = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = build()
            schemas = schema.get("components", {}).get("schemas", {})
            if "HTTPValidationError" in schemas:
                schemas["HTTPValidationError"] = _ERROR_BODY_SCHEMA
                schemas["ValidationError"] = _FIELD_ERROR_SCHEMA
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]


def install(app: FastAPI) -> None:
    """Answer Starlette's HTTP errors in the one shape and document it in /openapi.json."""
    app.add_exception_handler(StarletteHTTPException, _http_error)
    _document_error_shape(app)
