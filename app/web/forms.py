"""The plan form <-> the plan: the units people use on the field (ft, in, kt in the US
system; m, cm, m/s in the metric one: the form's hidden ``form_units`` field), SI behind it.

The field table is :mod:`app.web.form_fields`, the reading of typed text
:mod:`app.web.form_values`, the errors in the form's words :mod:`app.web.form_errors`; this
module turns a whole plan into the form and the form into a plan, and is what the pages
import (the names of the other three are re-exported here).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from functools import lru_cache
from typing import Any

from pydantic import ValidationError

from app import jsonsafe
from app.errors import FieldError, PlanError, field_errors_from_pydantic
from app.schemas.plan import Plan
from app.web import form_units
from app.web.form_errors import (
    FormInvalid,
    FormState,
    form_name_for,
    in_form_words,
    page_message,
    shape_unit,
    state_for_plan_error,
    state_with_errors,
)
from app.web.form_fields import (
    ATMOSPHERE,
    BY_NAME,
    CHUTE_FIELDS,
    CHUTE_WAYS,
    CHUTES,
    DISPERSION,
    EXTRA_PATHS,
    EXTRA_WORDS,
    FAILURES,
    FIELDS,
    FLIGHT,
    LEVEL_KEY,
    MASS_UNITS,
    MOTOR,
    ROCKET,
    SHAPE,
    SHAPE_LENGTHS,
    SHAPE_REQUIRED,
    SHAPE_UNIT_NAME,
    SHAPE_UNITS,
    SIMULATION,
    SITE,
    SPEED_LABELS,
    SYSTEM_CHOICES,
    SYSTEM_FIELD,
    WAIVER,
    WEATHER,
    WIND_CHOICES,
    WIND_COLUMNS,
    WIND_HIDDEN,
    WIND_NAME,
    FormField,
    System,
    field_label,
    system_of,
)
from app.web.form_units import switched
from app.web.form_values import (
    Collector,
    chute_block,
    chute_values,
    convert,
    display,
    fmt_number,
    get_path,
    in_unit,
    parse_number,
    parse_time,
    set_path,
    wind_levels,
    wind_rows_in,
)

__all__ = [
    "ATMOSPHERE",
    "CHUTES",
    "DISPERSION",
    "FAILURES",
    "SHAPE",
    "SHAPE_LENGTHS",
    "CHUTE_FIELDS",
    "CHUTE_WAYS",
    "EXTRA_PATHS",
    "FIELDS",
    "FLIGHT",
    "MOTOR",
    "ROCKET",
    "SIMULATION",
    "SITE",
    "SPEED_LABELS",
    "WAIVER",
    "WEATHER",
    "WIND_CHOICES",
    "FormField",
    "FormInvalid",
    "FormState",
    "extras_of",
    "extras_words",
    "form_warnings",
    "field_label",
    "fmt_number",
    "form_from_plan",
    "form_name_for",
    "in_form_words",
    "page_message",
    "parse_number",
    "parse_time",
    "plan_data_from_form",
    "plan_from_form",
    "state_for_plan_error",
    "state_with_errors",
    "switched",
    "system_of",
    "wind_rows_in",
    "with_ork",
    "with_wind",
]

# --- plan -> form ---------------------------------------------------------------------


def form_from_plan(plan: Mapping[str, Any], system: System = "us") -> FormState:
    """The form filled from a plan (JSON data, SI) in ``system``'s units: the example on a
    first visit, a saved plan. Each number is rounded to its unit's step."""
    values: dict[str, str] = {SYSTEM_FIELD: system}
    choices = SYSTEM_CHOICES[system]
    for spec in FIELDS:
        raw = get_path(plan, spec.path)
        if spec.name in SHAPE_LENGTHS and raw is not None:
            unit = choices[SHAPE_UNIT_NAME]
            values[spec.name] = in_unit(float(raw), SHAPE_UNITS[unit], unit)
        elif spec.name == "rocket_mass" and raw is not None:
            unit = choices["rocket_mass_unit"]
            values[spec.name] = in_unit(float(raw), MASS_UNITS[unit], unit)
        else:
            values[spec.name] = display(spec, raw, system)
    values["rocket_mass_unit"] = choices["rocket_mass_unit"]
    values[SHAPE_UNIT_NAME] = choices[SHAPE_UNIT_NAME]
    wind = form_units.wind_in_system(get_path(plan, "wind") or {}, system)
    values["wind_altitude_unit"] = wind.get("altitude_unit") or choices["wind_altitude_unit"]
    values["wind_speed_unit"] = wind.get("speed_unit") or choices["wind_speed_unit"]
    defaults = {"wind_direction": "from", "sim_error_model": "correlated"}
    for name, default in defaults.items():
        values[name] = values[name] or default
    for chute in CHUTES:
        values.update(chute_values(chute, get_path(plan, f"rocket.{chute}"), system))
    features = plan.get("features")
    values["features_geojson"] = json.dumps(features, indent=1) if features else ""
    levels = wind.get("levels") or []
    for row, level in enumerate(levels):
        for column in WIND_COLUMNS:
            values[f"wind_{column}_{row}"] = fmt_number(level.get(LEVEL_KEY[column]))
        if level.get("variable"):
            values[f"wind_variable_{row}"] = "on"
        for column, key in WIND_HIDDEN.items():
            if level.get(key) is not None:
                values[f"wind_{column}_{row}"] = fmt_number(level[key])
    defaults = _extra_defaults()
    extras = {path: get_path(plan, path) for path in EXTRA_PATHS}
    extras = {
        path: value
        for path, value in extras.items()
        if value is not None and value != [] and value != defaults.get(path)
    }
    _without_typed_motor(extras)
    values["plan_extras"] = json.dumps(extras, sort_keys=True) if extras else ""
    return FormState(values=values, wind_rows=list(range(len(levels))))


def _without_typed_motor(extras: dict[str, Any]) -> None:
    """The hidden motor block without the keys the form shows (its position): the typed
    field alone says it, so clearing the field clears it."""
    motor = extras.get("motor")
    if isinstance(motor, dict):
        motor = {k: v for k, v in motor.items() if k != "position"}
        if motor:
            extras["motor"] = motor
        else:
            extras.pop("motor")


@lru_cache(maxsize=1)
def _extra_defaults() -> dict[str, Any]:
    """The plan's own defaults of :data:`EXTRA_PATHS` (a default is nothing to carry)."""
    minimal = {"rocket": {"dry_mass_kg": 1.0, "body_diameter_m": 0.1, "body_length_m": 1.0}}
    data = Plan.model_validate({**minimal, "flight": {"apogee_m_agl": 100.0}}).model_dump(
        mode="json"
    )
    return {path: get_path(data, path) for path in EXTRA_PATHS}


def extras_words(values: Mapping[str, str]) -> list[str]:
    """What the form carries unseen, in the form's words (the banner above the form)."""
    return [EXTRA_WORDS.get(path, path) for path in sorted(extras_of(values))]


def form_warnings(values: Mapping[str, str] | None, plan: Plan) -> list[str]:
    """What the results page says about the form itself: a motor position typed with no
    thrust curve flies no ascent (the plan has no motor: the apogee typed is used)."""
    if not values:
        return []
    values = form_units.normalised(values)
    position = (values.get("motor_position") or "").strip()
    if not position or plan.motor is not None:
        return []
    unit = shape_unit(values)[1]
    return [
        f'Motor position given ("Motor aft end from the nose" {position} {unit}) but no '
        "thrust curve: the ascent is not flown (no .eng file was uploaded), so the rocket "
        "shape and the dispersions are not used and the apogee typed is. Upload the motor's "
        ".eng on the form to fly the ascent."
    ]


def extras_of(values: Mapping[str, str]) -> dict[str, Any]:
    """The plan parts the form carries unseen (``plan_extras``); {} when none or unreadable."""
    try:
        extras = jsonsafe.loads(values.get("plan_extras") or "{}", "plan_extras")
    except PlanError:
        return {}
    return {k: v for k, v in extras.items() if k in EXTRA_PATHS} if isinstance(extras, dict) else {}


# --- form -> plan ---------------------------------------------------------------------


def _drop_none(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _drop_none(v) for k, v in data.items() if v is not None}
    if isinstance(data, list):
        return [_drop_none(v) for v in data]
    return data


def _merge_missing(data: dict[str, Any], path: str, value: Any) -> None:
    """Put ``value`` at ``path`` where the form left it empty (dicts: key by key)."""
    here = get_path(data, path)
    if here is None:
        set_path(data, path, value)
    elif isinstance(here, dict) and isinstance(value, dict):
        for key, item in value.items():
            _merge_missing(here, key, item)


def plan_data_from_form(
    values: Mapping[str, str],
    features_upload: str | None = None,
    motor_upload: str | None = None,
) -> tuple[dict[str, Any], list[int], list[tuple[str, str, str]]]:
    """The plan as JSON data (SI) from the typed values, the wind rows, and the parse errors.

    Blank optional fields are left out, so the plan's defaults (docs/model.md, the spreadsheet's
    atmosphere) apply; blank required ones become the plan's own "required" error.
    """
    values = form_units.normalised(values)
    system = system_of(values)
    got = Collector(values)
    mass_unit = got.text("rocket_mass_unit") or "kg"
    mass_factor = MASS_UNITS.get(mass_unit, 1.0)
    if mass_unit not in MASS_UNITS:
        got.errors.append(("rocket_mass_unit", "rocket.dry_mass_kg", "choose kg or lb"))
    length_factor = shape_unit(values)[0]
    if got.text(SHAPE_UNIT_NAME) not in ("", *SHAPE_UNITS):
        message = f"choose {', '.join(SHAPE_UNITS)}"
        got.errors.append((SHAPE_UNIT_NAME, SHAPE_UNIT_NAME, message))
    data: dict[str, Any] = {}
    for spec in FIELDS:
        if spec.path.startswith("wind."):
            continue
        set_path(data, spec.path, convert(spec, got, mass_factor, length_factor, system))
    rocket = data.setdefault("rocket", {})
    for chute in CHUTES:
        rocket[chute] = chute_block(chute, got, system)
    rows = wind_rows_in(values)
    levels = wind_levels(rows, got)
    if levels:
        wind: dict[str, Any] = {
            spec.path.split(".")[1]: convert(spec, got, 1.0) for spec in WIND_CHOICES
        }
        wind["levels"] = levels
        data["wind"] = wind
    if motor_upload and motor_upload.strip():
        data.setdefault("motor", {})["eng"] = motor_upload
    for path, value in extras_of(values).items():
        if path.startswith("wind.") and "wind" not in data:
            continue
        _merge_missing(data, path, value)
    motor = data.get("motor") or {}
    if not motor.get("eng") and not motor.get("motor_id"):
        if motor.get("designation"):
            message = "upload the motor's .eng file (the designation picks one motor of it)"
            got.errors.append(("motor_file", "motor", message))
        data.pop("motor", None)
    features_text = (features_upload or "").strip() or got.text("features_geojson")
    if features_text:
        try:
            data["features"] = jsonsafe.loads(features_text, "features", "features")
        except PlanError as exc:
            for err in exc.errors:
                path = err.field if err.field == "features" else f"features.{err.field}"
                got.errors.append(("features_geojson", path, err.message))
    cleaned = _drop_none(data)
    _shape_given(cleaned, got)
    for block in ("dispersion", "failure_modes"):
        if not cleaned.get(block):
            cleaned.pop(block, None)  # all blank: the documented defaults
    if set(cleaned.get("waiver") or {}) <= {"ceiling_ref"}:
        cleaned.pop("waiver", None)  # only the select's default: no waiver given
    if not cleaned.get("weather"):
        cleaned.pop("weather", None)
    if not cleaned.get("ballistic"):
        cleaned.pop("ballistic", None)  # "automatic" and no angles: no block at all
    return cleaned, rows, got.errors


def _shape_given(data: dict[str, Any], got: Collector) -> None:
    """The rocket's shape: none when only the nose-shape select (which always sends a
    value) is there; else every length it needs, each missing one marked on its field."""
    rocket = data.get("rocket") or {}
    shape = rocket.get("geometry")
    if shape is None:
        return
    if set(shape) <= {"nose_shape"}:
        rocket.pop("geometry")
        return
    for key in SHAPE_REQUIRED:
        name = f"geometry_{key}"
        if f"{key}_m" not in shape and not got.text(name):
            message = "needed for the rocket's shape (or clear the shape's lengths)"
            got.errors.append((name, f"rocket.geometry.{key}_m", message))
    if "fin_count" not in shape and not got.text("geometry_fin_count"):
        message = "needed for the rocket's shape (or clear the shape's lengths)"
        got.errors.append(("geometry_fin_count", "rocket.geometry.fin_count", message))


def plan_from_form(
    values: Mapping[str, str],
    features_upload: str | None = None,
    motor_upload: str | None = None,
) -> tuple[Plan, FormState]:
    """Validate the typed form as a :class:`Plan`, or raise :class:`FormInvalid`."""
    data, rows, parse_errors = plan_data_from_form(values, features_upload, motor_upload)
    errors = [FieldError(path, message) for _name, path, message in parse_errors]
    plan: Plan | None = None
    try:
        plan = Plan.model_validate(data)
    except ValidationError as exc:
        parsed_paths = {path for _n, path, _m in parse_errors}
        # A field that could not be read is left out of the data; pydantic would then call
        # it "required", which is not the user's problem: keep our own message.
        # The same for a block left empty by such fields (a parachute without its numbers).
        errors += [
            e
            for e in field_errors_from_pydantic(exc)
            if not any(p == e.field or p.startswith(e.field + ".") for p in parsed_paths)
        ]
    if errors or plan is None:
        raise FormInvalid(state_with_errors(values, rows, errors), errors)
    return plan, FormState(values=form_units.normalised(values), wind_rows=rows)


def with_wind(values: Mapping[str, str], wind: Mapping[str, Any]) -> FormState:
    """The typed form with its wind table and wind choices replaced by ``wind`` (a plan
    ``wind`` block as JSON data, converted into the form's unit system when it is in the
    other's), everything else as the user left it."""
    values = form_units.normalised(values)
    kept = {
        k: v
        for k, v in values.items()
        if not WIND_NAME.match(k) and k not in {f.name for f in WIND_CHOICES}
    }
    filled = form_from_plan({"wind": wind}, system_of(values))
    wind_values = {
        k: v
        for k, v in filled.values.items()
        if WIND_NAME.match(k) or k in {f.name for f in WIND_CHOICES}
    }
    extras = {k: v for k, v in extras_of(values).items() if not k.startswith("wind.")}
    extras.update(extras_of(filled.values))
    kept["plan_extras"] = json.dumps(extras, sort_keys=True) if extras else ""
    return FormState(values={**kept, **wind_values}, wind_rows=filled.wind_rows)


def with_ork(
    values: Mapping[str, str],
    fragment: Mapping[str, Any],
    unplaced: Mapping[str, Any] | None = None,
) -> FormState:
    """The typed form with every field the OpenRocket fragment (a plan fragment, SI) gives
    replaced by the file's value and marked as from the file; the rest as typed.

    The wind table is kept as typed (the file's simulation wind is the designer's, not the
    day's); parts of the fragment the form has no field for (drag curve, geometry, motor
    curve, ``rocket.source``) travel in ``plan_extras``, and so does the motor's position
    when the file has no thrust curve (``unplaced["motor.position"]``), for the .eng the
    user uploads.
    """
    kept = form_units.normalised(values)
    system = system_of(kept)
    kept[SYSTEM_FIELD] = system
    marked: set[str] = set()
    for spec in FIELDS:
        if spec.path.startswith("wind."):
            continue
        raw = get_path(fragment, spec.path)
        if raw is None:
            continue
        kept[spec.name] = _file_value(kept, spec, raw, system)
        marked.add(spec.name)
    for chute in CHUTES:
        data = get_path(fragment, f"rocket.{chute}")
        if data:
            filled = chute_values(chute, data, system)
            kept.update(filled)
            marked.update(name for name, value in filled.items() if value)
    extras = {
        k: v
        for k, v in extras_of(values).items()
        if not k.startswith("rocket.") and not (k == "motor" and "motor" in fragment)
    }
    extras.update(
        {path: get_path(fragment, path) for path in EXTRA_PATHS if get_path(fragment, path)}
    )
    _without_typed_motor(extras)
    position = (unplaced or {}).get("motor.position")
    if "motor" not in fragment and position is not None:
        # no curve in the file: the motor's place waits in its field for the .eng upload
        spec = BY_NAME["motor_position"]
        kept[spec.name] = _file_value(kept, spec, position, system)
        marked.add(spec.name)
    kept["plan_extras"] = json.dumps(extras, sort_keys=True) if extras else ""
    return FormState(values=kept, wind_rows=wind_rows_in(values) or [0], from_file=marked)


def _file_value(values: dict[str, str], spec: FormField, raw: Any, system: System) -> str:
    """A value of a file (SI) in the form's units: the mass and the shape's lengths in the
    units chosen beside them (a choice left blank or unknown becomes the system's own)."""
    choices = SYSTEM_CHOICES[system]
    if spec.name in SHAPE_LENGTHS:
        if values.get(SHAPE_UNIT_NAME) not in SHAPE_UNITS:
            values[SHAPE_UNIT_NAME] = choices[SHAPE_UNIT_NAME]
        factor, unit = shape_unit(values)
        return in_unit(float(raw), factor, unit)
    if spec.name == "rocket_mass":
        unit = values.get("rocket_mass_unit") or ""
        if unit not in MASS_UNITS:
            unit = values["rocket_mass_unit"] = choices["rocket_mass_unit"]
        return in_unit(float(raw), MASS_UNITS[unit], unit)
    return display(spec, raw, system)
