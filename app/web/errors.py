"""One error shape everywhere: ``{"errors": [{"field": "a.b", "message": "..."}]}``."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from app.errors import FieldError

_FIELD_PREFIX = re.compile(r"^(?:Value error, )?([A-Za-z_][\w.]*): (.+)$", re.DOTALL)
_LOC_ROOTS = {"body", "query", "path", "header", "cookie"}


def field_errors_from_pydantic(errors: Iterable[Mapping[str, Any]]) -> list[FieldError]:
    """Turn pydantic's error list into ours.

    A model-level validator names the field it rejects at the start of its message
    (``"main_deploy_m_agl: ..."``, see app/schemas/plan.py); that name joins the location.
    """
    out: list[FieldError] = []
    for err in errors:
        loc: Sequence[Any] = err.get("loc", ())
        parts = [str(p) for p in loc if not (loc and p == loc[0] and p in _LOC_ROOTS)]
        # pydantic adds the tag of a union/function wrapper to the location; drop those.
        parts = [p for p in parts if not p.startswith("function-")]
        message = str(err.get("msg", "invalid"))
        match = _FIELD_PREFIX.match(message)
        if match and err.get("type") == "value_error":
            parts.append(match.group(1))
            message = match.group(2)
        elif message.startswith("Value error, "):
            message = message.removeprefix("Value error, ")
        if err.get("type") == "missing":
            message = "required"
        elif err.get("type") == "extra_forbidden":
            message = "unknown field (check the spelling; see API.md)"
        out.append(FieldError(".".join(parts) or "body", message))
    return out


def error_body(errors: Iterable[FieldError]) -> dict[str, list[dict[str, str]]]:
    return {"errors": [e.as_dict() for e in errors]}
