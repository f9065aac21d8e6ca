"""Typed text <-> plan values: numbers as people type them, times in UTC, the parachute
and wind-table fields, and the collector that remembers each reading error against its
form field (split from :mod:`app.web.forms`, issue 17 point 3)."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from typing import Any

from app.units import INCH
from app.web.form_fields import (
    CHUTE_FIELDS,
    LEVEL_KEY,
    SHAPE_LENGTHS,
    WIND_COLUMNS,
    WIND_HIDDEN,
    WIND_NAME,
    FormField,
    chute_unit,
)
from app.web.form_spec import DECIMALS, base_unit

# --- plan -> form ---------------------------------------------------------------------


def fmt_number(value: float | int | None) -> str:
    """A number as a person would type it: 750 not 750.0000000001, 0.0762 not 7.62e-02."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    if value == 0:
        return "0"
    text = f"{value:.6g}"
    if "e" in text:
        text = f"{value:.10f}".rstrip("0").rstrip(".")
    return text


def in_unit(si: float, factor: float, unit: str) -> str:
    """An SI value as typed in ``unit`` (``factor`` SI per unit), rounded to the unit's
    step (:data:`app.web.form_spec.DECIMALS`): 2,438.4 m is "8000" ft, not "7999.99"."""
    digits = DECIMALS.get(base_unit(unit))
    value = si / factor
    if digits is None:
        return fmt_number(value)
    return fmt_number(round(value, digits))


def get_path(data: Mapping[str, Any], path: str) -> Any:
    node: Any = data
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def display(spec: FormField, raw: Any, system: str = "us") -> str:
    """A plan value (SI) as the field shows it in ``system``."""
    if raw is None:
        return ""
    if spec.kind in ("text", "textarea", "select"):
        return str(raw)
    if spec.kind == "datetime":
        moment = raw if isinstance(raw, datetime) else parse_iso(str(raw))
        if moment is None:
            return str(raw)
        if moment.tzinfo is not None:
            moment = moment.astimezone(UTC)
        return moment.strftime("%Y-%m-%dT%H:%M")
    if spec.kind == "int":
        return str(raw)
    if spec.factor == 1.0 and not spec.converts:
        return fmt_number(float(raw))  # a number in SI on both systems: as the plan has it
    return in_unit(float(raw), spec.factor_in(system), spec.unit_in(system))


def parse_time(text: str) -> datetime | None:
    """A typed UTC time (``YYYY-MM-DDTHH:MM`` or ISO 8601), or None when it is not one."""
    moment = parse_iso(text.strip()) if text.strip() else None
    if moment is not None and moment.tzinfo is None:
        moment = moment.replace(tzinfo=UTC)
    return moment


def parse_iso(text: str) -> datetime | None:
    try:
        return datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        return None


def chute_values(chute: str, data: Mapping[str, Any] | None, system: str = "us") -> dict[str, str]:
    values = {f"{chute}_{suffix}": "" for suffix in CHUTE_FIELDS}
    if not data:
        values[f"{chute}_way"] = "none"
        return values
    if data.get("cd_area_m2") is not None:
        way = "cd_area"
    elif data.get("descent_rate_ms") is not None:
        way = "rate"
    elif data.get("sea_level_descent_rate_ms") is not None:
        way = "sea_level_rate"
    else:
        way = "size"
    values[f"{chute}_way"] = way
    for suffix, (key, _label, _kind) in CHUTE_FIELDS.items():
        raw = data.get(key)
        if suffix == "rate" and way == "sea_level_rate":
            raw = data.get("sea_level_descent_rate_ms")
        if raw is not None:
            unit, factor = chute_unit(suffix, system)
            values[f"{chute}_{suffix}"] = in_unit(float(raw), factor, unit)
    return values


# --- form -> plan ---------------------------------------------------------------------


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
# Commas as thousands separators: 24,000 and 1,234,567.5 (groups of three after the first).
_THOUSANDS = re.compile(r"^[+-]?\d{1,3}(,\d{3})+(\.\d*)?$")


def parse_number(text: str) -> float:
    """A typed number. Spaces and commas are allowed as thousands separators ("24,000",
    "24 000"); a comma that is not one ("4,5", "24,00") is refused, never guessed."""
    cleaned = text.strip().replace(" ", "").replace("\u202f", "").replace("_", "")
    if "," in cleaned:
        if not _THOUSANDS.match(cleaned):
            raise ValueError(
                f"{text.strip()!r}: a comma separates thousands (24,000); "
                "write decimals with a point (4.5)"
            )
        cleaned = cleaned.replace(",", "")
    if not _NUMBER.match(cleaned):
        raise ValueError(f"{text.strip()!r} is not a number")
    value = float(cleaned)
    if not math.isfinite(value):
        raise ValueError("must be a finite number")
    return value


def set_path(data: dict[str, Any], path: str, value: Any) -> None:
    parts = path.split(".")
    node = data
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


class Collector:
    """Converts typed strings, remembering each error against its form field."""

    def __init__(self, values: Mapping[str, str]) -> None:
        self.values = values
        self.errors: list[tuple[str, str, str]] = []  # (form name, plan path, message)

    def text(self, name: str) -> str:
        return self.values.get(name, "").strip()

    def number(self, name: str, path: str, factor: float = 1.0, *, integer: bool = False) -> Any:
        text = self.text(name)
        if not text:
            return None
        try:
            value = parse_number(text)
        except ValueError as exc:
            self.errors.append((name, path, str(exc)))
            return None
        if integer:
            if value != int(value):
                self.errors.append((name, path, "must be a whole number"))
                return None
            return int(value)
        return value * factor


def convert(
    spec: FormField,
    got: Collector,
    mass_factor: float,
    length_factor: float = INCH,
    system: str = "us",
) -> Any:
    """A typed field as its plan value (SI), read in ``system``'s unit; the mass and the
    shape's lengths in the unit chosen beside them."""
    if spec.required and not got.text(spec.name):
        got.errors.append((spec.name, spec.path, "required"))
        return None
    if spec.kind in ("text", "textarea", "select"):
        return got.text(spec.name) or None
    if spec.kind == "datetime":
        text = got.text(spec.name)
        if not text:
            return None
        moment = parse_iso(text)
        if moment is None:
            got.errors.append((spec.name, spec.path, "give the time as YYYY-MM-DD HH:MM (UTC)"))
            return None
        moment = moment.replace(tzinfo=UTC) if moment.tzinfo is None else moment
        return moment.astimezone(UTC).isoformat().replace("+00:00", "Z")
    factor = spec.factor_in(system)
    if spec.name == "rocket_mass":
        factor = mass_factor
    elif spec.name in SHAPE_LENGTHS:
        factor = length_factor
    return got.number(spec.name, spec.path, factor, integer=spec.kind == "int")


def chute_block(chute: str, got: Collector, system: str = "us") -> dict[str, Any] | None:
    way = got.text(f"{chute}_way") or "size"
    if way == "none":
        return None
    path = f"rocket.{chute}"
    fields = {
        "size": (("diameter", "diameter_m"), ("cd", "cd")),
        "rate": (("rate", "descent_rate_ms"),),
        "sea_level_rate": (("rate", "sea_level_descent_rate_ms"),),
        "cd_area": (("cd_area", "cd_area_m2"),),
    }.get(way)
    if fields is None:
        got.errors.append((f"{chute}_way", path, f"unknown way {way!r}"))
        return None
    out = {}
    for suffix, key in fields:
        factor = chute_unit(suffix, system)[1]
        name = f"{chute}_{suffix}"
        if not got.text(name):
            # Say it in the form's words, on the field, not the plan's "give one way".
            got.errors.append((name, f"{path}.{key}", "required for this way (or choose none)"))
        out[key] = got.number(name, f"{path}.{key}", factor)
    return out


def wind_rows_in(values: Iterable[str]) -> list[int]:
    """The wind table's row numbers present in the submitted form, in order."""
    rows = {int(m.group(2)) for name in values if (m := WIND_NAME.match(name))}
    return sorted(rows)


def wind_levels(rows: list[int], got: Collector) -> list[dict[str, Any]]:
    levels = []
    for index, row in enumerate(rows):
        typed = [got.text(f"wind_{column}_{row}") for column in WIND_COLUMNS]
        if not any(typed):
            continue  # an empty row is ignored, as on the paper form
        level: dict[str, Any] = {}
        for column in WIND_COLUMNS:
            name = f"wind_{column}_{row}"
            path = f"wind.levels.{index}.{LEVEL_KEY[column]}"
            if not got.text(name):
                got.errors.append((name, path, "required in a filled row"))
            level[LEVEL_KEY[column]] = got.number(name, path)
        level["variable"] = bool(got.text(f"wind_variable_{row}"))
        for column, key in WIND_HIDDEN.items():
            level[key] = got.number(f"wind_{column}_{row}", f"wind.levels.{index}.{key}")
        levels.append(level)
    return levels
