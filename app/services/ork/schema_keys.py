"""Which keys of a fragment the plan schema of this build takes: the rest is kept aside
and said in the notes, never dropped in silence."""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping
from typing import Any, get_args

from pydantic import BaseModel, ValidationError

from app.errors import PlanError
from app.schemas.plan import Plan

# --- the plan schema: which keys this build knows -----------------------------------------


def _model_of(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def split_known(
    model: type[BaseModel], data: Mapping[str, Any], prefix: str = ""
) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the keys the model has, {dotted path: value} of those it has not)."""
    known: dict[str, Any] = {}
    unknown: dict[str, Any] = {}
    for key, value in data.items():
        info = model.model_fields.get(key)
        path = f"{prefix}{key}"
        if info is None:
            unknown[path] = value
            continue
        sub = _model_of(info.annotation)
        if sub is not None and isinstance(value, Mapping) and key != "features":
            inner, missing = split_known(sub, value, path + ".")
            known[key] = inner
            unknown.update(missing)
        else:
            known[key] = value
    return known, unknown


def paths_of(data: Mapping[str, Any], prefix: str = "") -> list[str]:
    out = []
    for key, value in data.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping) and key not in {"drogue", "main", "source"}:
            out += paths_of(value, path + ".")
        else:
            out.append(path)
    return out


_PREFIX = re.compile(r"^(?:Value error, )?([A-Za-z_][\w.]*): (.+)$", re.DOTALL)
_WHOLE = ("rocket.geometry", "rocket.drogue", "rocket.main", "rocket.drag_curve", "wind")


def _error_path(err: Mapping[str, Any]) -> tuple[list[str], str]:
    """(plan path, message) of a pydantic error; a model validator names its field first."""
    parts = [str(p) for p in err.get("loc", ()) if not str(p).startswith("function-")]
    message = str(err.get("msg", "invalid"))
    match = _PREFIX.match(message)
    if match and err.get("type") == "value_error":
        parts += match.group(1).split(".")
        message = match.group(2)
    return parts, message.removeprefix("Value error, ")


def keep_what_the_plan_takes(
    known: dict[str, Any], unknown: dict[str, Any], notes: list[str]
) -> None:
    """Move out of the fragment each value the plan schema refuses (a 2-fin rocket for
    Barrowman's 3 to 8, a CG behind the fins, a negative margin), naming why, so that the
    fragment stays a plan; the value is kept in ``not_in_plan``."""
    for _ in range(30):
        trial = copy.deepcopy(known)
        rocket = trial.setdefault("rocket", {})
        length = (rocket.get("geometry") or {}).get("overall_length_m") or 1.0
        for key, filler in (("dry_mass_kg", 1.0), ("body_diameter_m", 0.1)):
            rocket.setdefault(key, filler)
        rocket.setdefault("body_length_m", length)
        flight = trial.setdefault("flight", {})
        flight.setdefault("apogee_m_agl", max(flight.get("main_deploy_m_agl") or 0.0, 1000.0))
        if rocket.get("main") is not None:
            flight.setdefault("main_deploy_m_agl", 0.0)
        try:
            Plan.model_validate(trial)
            return
        except ValidationError as exc:
            errors = exc.errors()
        moved = False
        for err in errors:
            parts, message = _error_path(err)
            node: Any = known
            found: list[str] = []
            for part in parts:
                if not isinstance(node, dict) or part not in node:
                    break
                found.append(part)
                node = node[part]
            dotted = ".".join(found)
            for whole in _WHOLE:
                if dotted.startswith(whole + "."):
                    found, dotted = whole.split("."), whole
            if len(found) < 2 and dotted != "wind":
                continue  # a whole section, or a filler: nothing of the file's to move
            holder: Any = known
            for part in found[:-1]:
                holder = holder[part]
            value = holder.pop(found[-1])
            unknown[dotted] = value
            shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
            notes.append(
                f"{dotted}: read as {shown} but the plan refuses it ({message}): not placed"
            )
            moved = True
            break
        if not moved:
            listed = "; ".join(
                f"{'.'.join(path)}: {message}" for path, message in map(_error_path, errors[:3])
            )
            notes.append(f"the fragment is not yet a plan: {listed}")
            return


def finite_or_error(data: Any, path: str = "") -> None:
    """A file whose numbers overflow (a length of 1e300 m) is refused, naming the value."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            finite_or_error(value, f"{path}.{key}" if path else key)
    elif isinstance(data, list):
        for i, value in enumerate(data):
            finite_or_error(value, f"{path}.{i}")
    elif isinstance(data, float) and not math.isfinite(data):
        raise PlanError.single("file", f"the file's values give {path} = {data} (out of range)")
