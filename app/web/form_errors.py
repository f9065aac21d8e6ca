"""Plan errors -> the form: each error on its field (or listed on top), in the form's words
and units; the form's state as a page shows it (split from :mod:`app.web.forms`, issue 17
point 3)."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from app.errors import FieldError, PlanError
from app.quantities import Units
from app.units import INCH
from app.web import form_units
from app.web.form_fields import (
    BY_NAME,
    CHUTE_FIELDS,
    CHUTES,
    FIELDS,
    LEVEL_KEY,
    SHAPE_LENGTHS,
    SHAPE_UNIT_NAME,
    SHAPE_UNITS,
    SYSTEM_CHOICES,
    WIND_COLUMN_WORDS,
    WIND_COLUMNS,
    WIND_NAME,
    chute_unit,
    field_label,
    system_of,
)
from app.web.form_values import wind_rows_in


@dataclass
class FormState:
    """What the form shows: the typed values, the wind rows, and the errors per field."""

    values: dict[str, str]
    wind_rows: list[int]
    errors: dict[str, list[str]] = field(default_factory=dict)
    general_errors: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what a wind import read or assumed
    from_file: set[str] = field(default_factory=set)  # fields an OpenRocket file filled
    ork_notes: list[str] = field(default_factory=list)  # what the OpenRocket reader assumed

    def value(self, name: str) -> str:
        return self.values.get(name, "")

    @property
    def system(self) -> str:
        """The unit system the form's numbers are typed in."""
        return system_of(self.values)

    def chute_unit(self, suffix: str) -> str:
        """A parachute field's unit in the form's system ("in" / "cm", "ft/s" / "m/s")."""
        return chute_unit(suffix, self.system)[0]

    def error(self, name: str) -> str:
        return "; ".join(self.errors.get(name, []))

    def add_error(self, name: str, message: str) -> None:
        self.errors.setdefault(name, []).append(message)

    def label(self, name: str) -> str:
        """A field's label as the page shows it; a wind cell is named by its row as the
        table shows it, counted from 1 ("Wind row 3, speed")."""
        match = WIND_NAME.match(name)
        if match:
            column, row = match.group(1), int(match.group(2))
            shown = self.wind_rows.index(row) + 1 if row in self.wind_rows else row + 1
            return f"Wind row {shown}, {WIND_COLUMN_WORDS.get(column, column)}"
        return field_label(name)

    @property
    def has_errors(self) -> bool:
        return bool(self.errors or self.general_errors)


class FormInvalid(Exception):
    """The form cannot become a valid plan; ``state`` carries the values and the errors."""

    def __init__(self, state: FormState, errors: list[FieldError]) -> None:
        self.state = state
        self.errors = errors  # in plan paths (the API's vocabulary) where one is known
        super().__init__("; ".join(f"{e.field}: {e.message}" for e in errors))


_PATH_TO_NAME = {spec.path: spec.name for spec in FIELDS}
for _chute_name in CHUTES:
    for _suffix, (_key, *_rest) in CHUTE_FIELDS.items():
        _PATH_TO_NAME[f"rocket.{_chute_name}.{_key}"] = f"{_chute_name}_{_suffix}"
    _PATH_TO_NAME[f"rocket.{_chute_name}.sea_level_descent_rate_ms"] = f"{_chute_name}_rate"
    _PATH_TO_NAME[f"rocket.{_chute_name}"] = f"{_chute_name}_way"
_PATH_TO_NAME["features"] = "features_geojson"
_PATH_TO_NAME["motor"] = "motor_file"
_PATH_TO_NAME["motor.eng"] = "motor_file"
# The shape as a whole (the service's "unstable: the static margin is ..."): on its first
# length, and on the CG, the other half of the margin.
_PATH_TO_NAME["rocket.geometry"] = "geometry_overall_length"
_PATH_TO_NAME[SHAPE_UNIT_NAME] = SHAPE_UNIT_NAME  # the unit select (no plan path)
_ALSO_MARKED = {"rocket.geometry": ("rocket_cg_from_nose",)}
_LEVEL_PATH = re.compile(r"^wind\.levels\.(\d+)\.(\w+)")


def form_name_for(path: str, level_rows: list[int]) -> str | None:
    """The form field a plan path belongs to (``wind.levels.2.speed`` -> ``wind_speed_5``)."""
    match = _LEVEL_PATH.match(path)
    if match:
        index, key = int(match.group(1)), match.group(2)
        column = {v: k for k, v in LEVEL_KEY.items()}.get(key, "variable")
        if index < len(level_rows):
            return f"wind_{column}_{level_rows[index]}"
        return "wind_table"
    if path.startswith("features"):
        return "features_geojson"
    if path in ("wind", "wind.levels") or path.startswith("wind.levels"):
        return "wind_table"
    candidate = path
    while candidate:
        if candidate in _PATH_TO_NAME:
            return _PATH_TO_NAME[candidate]
        candidate = candidate.rpartition(".")[0]
    return None


def _filled_level_rows(values: Mapping[str, str], rows: list[int]) -> list[int]:
    """Rows that became plan levels (empty rows are skipped), so indexes map back."""
    filled = []
    for row in rows:
        if any(values.get(f"wind_{c}_{row}", "").strip() for c in WIND_COLUMNS):
            filled.append(row)
    return filled


_BOUND = re.compile(
    r"^Input should be (greater than or equal to|greater than|less than or equal to|less than)"
    r" (-?[\d.eE+-]+)$"
)
_BOUND_WORDS = {
    "greater than or equal to": "at least",
    "greater than": "more than",
    "less than or equal to": "at most",
    "less than": "less than",
}
_PHRASES = (
    (re.compile(r"^Input should be a valid (number|integer|float).*$"), "must be a number"),
    (re.compile(r"^Input should be a valid datetime.*$"), "must be a date and time"),
    (re.compile(r"^Input should be a valid boolean.*$"), "must be yes or no"),
    (re.compile(r"^Input should be a finite number$"), "must be a finite number"),
    (re.compile(r"^Field required$"), "required"),
    (re.compile(r"^String should have at most (\d+) characters?$"), r"at most \1 characters"),
    (re.compile(r"^String should have at least (\d+) characters?$"), r"at least \1 characters"),
    (re.compile(r"^Input should be (.+)$"), r"choose \1"),
)


def shape_unit(values: Mapping[str, str]) -> tuple[float, str]:
    """The unit the shape's lengths are typed in (its factor to metres and its name):
    the choice beside them, the form's system's own when there is none (in / cm), inches
    for an unknown one (marked on its select)."""
    default = SYSTEM_CHOICES[system_of(values)][SHAPE_UNIT_NAME]
    chosen = (values.get(SHAPE_UNIT_NAME) or default).strip()
    return (SHAPE_UNITS[chosen], chosen) if chosen in SHAPE_UNITS else (INCH, "in")


def page_message(
    name: str | None,
    message: str,
    length_unit: tuple[float, str] = (INCH, "in"),
    system: str = "us",
) -> str:
    """A validator's message in the form's words and units, for a page: "Input should be
    greater than 0" -> "must be more than 0 ft AMSL" (the bound converted from SI to the
    field's unit in ``system``; the shape's lengths in ``length_unit``, the one chosen
    beside them). Plan paths in it become the form's labels, its other numbers with units
    the system's ("above main deployment (914 m)" -> "(3,000 ft)"). The API keeps
    pydantic's."""
    spec = BY_NAME.get(name or "")
    bound = _BOUND.match(message)
    chute, _, suffix = (name or "").partition("_")
    if bound:
        value = float(bound.group(2))
        unit = ""
        if spec is not None and spec.name in SHAPE_LENGTHS:
            value, unit = value / length_unit[0], length_unit[1]
        elif spec is not None:
            value, unit = value / spec.factor_in(system), spec.unit_in(system)
        elif chute in CHUTES and suffix in CHUTE_FIELDS:
            unit, factor = chute_unit(suffix, system)
            value /= factor
        elif name and (m := WIND_NAME.match(name)) and m.group(1) == "direction":
            unit = "deg"
        whole = abs(value - round(value)) < 1e-6 * max(1.0, abs(value))
        number = f"{round(value):,}" if whole else f"{value:,.3f}".rstrip("0")
        return f"must be {_BOUND_WORDS[bound.group(1)]} {number} {unit}".strip()
    for pattern, words in _PHRASES:
        if pattern.match(message):
            return pattern.sub(words, message)
    if spec is not None and spec.name in SHAPE_LENGTHS:
        message = _in_length_unit(message, length_unit)
    for plan_words, form_words in _KEY_WORDS:
        message = message.replace(plan_words, form_words)
    if spec is not None and spec.path.startswith("failure_modes."):
        message = _SUM.sub(
            lambda m: f"add up to {float(m.group(1)) * 100:g} % (over 100 %)", message
        )
    return Units("metric" if system == "metric" else "us").text(in_form_words(message))


# The shape's messages name lengths in metres and the plan's keys: on the form, inches and
# words (the API's answer keeps both).
_METRES = re.compile(r"(-?\d+(?:\.\d+)?(?:e-?\d+)?) m\b")
_SHAPE_WORDS = (
    ("overall_length_m ", "overall length "),
    ("ascent_model point_mass ignores", 'the "Ascent model" point mass ignores'),
)
# A plan's bare keys in a validator's message ("500 m is above the apogee apogee_m_agl
# 300 m"): the form's words.
_KEY_WORDS = (("the apogee apogee_m_agl", "the apogee"),)
_SUM = re.compile(r"add up to (\d+(?:\.\d+)?) > 1")


def _in_length_unit(message: str, length_unit: tuple[float, str]) -> str:
    factor, unit = length_unit
    for plan_words, form_words in _SHAPE_WORDS:
        message = message.replace(plan_words, form_words)
    digits = 0 if unit == "mm" else 1
    return _METRES.sub(lambda m: f"{float(m.group(1)) / factor:,.{digits}f} {unit}", message)


def _path_words(path: str) -> str:
    """A plan path the form has no field for, in words ("wind.levels" -> "Wind levels")."""
    label = _LABEL_BY_PATH.get(path)
    if label:
        return label
    match = _LEVEL_PATH.match(path)
    if match:
        return f"Wind row {int(match.group(1)) + 1}, {match.group(2).replace('_', ' ')}"
    words = path.replace(".", " ").replace("_", " ").strip()
    return (words[:1].upper() + words[1:]) or "The plan"


def state_with_errors(
    values: Mapping[str, str], rows: list[int], errors: Iterable[FieldError]
) -> FormState:
    """The form as typed, with each error attached to its field (or listed on top), in the
    form's words (:func:`page_message`): no plan path or validator phrase on the page."""
    values = form_units.normalised(values)
    system = system_of(values)
    state = FormState(values=values, wind_rows=rows or [0])
    level_rows = _filled_level_rows(values, rows)
    length_unit = shape_unit(values)
    for err in errors:
        name = form_name_for(err.field, level_rows)
        if name is None:
            words = page_message(None, err.message, system=system)
            state.general_errors.append(f"{_path_words(err.field)}: {words}")
        else:
            state.add_error(name, page_message(name, err.message, length_unit, system))
            if err.message.startswith("unstable"):
                for also in _ALSO_MARKED.get(err.field, ()):
                    state.add_error(also, page_message(also, err.message, length_unit, system))
    return state


def state_for_plan_error(values: Mapping[str, str], exc: PlanError) -> FormState:
    """A service's :class:`PlanError` (after validation) marked on the form."""
    return state_with_errors(values, wind_rows_in(values), exc.errors)


_LABEL_BY_PATH = {spec.path: spec.label for spec in FIELDS}
_LABEL_BY_PATH["rocket.geometry"] = "Rocket shape"
_PLAN_PATH = re.compile(
    r"\b(?:site|rocket|flight|motor|ballistic|atmosphere|simulation|zones|wind|dispersion"
    r"|failure_modes)"
    r"(?:\.[a-z0-9_]+)+"
)


def in_form_words(message: str) -> str:
    """A service's message with each plan path the form shows named by the form's label
    (``give site.min_dimension_m`` -> ``give "Smallest site dimension"``), for the pages
    only: the API's answer keeps the plan paths, its contract."""

    def label(match: re.Match[str]) -> str:
        found = _LABEL_BY_PATH.get(match.group(0))
        return f'"{found}"' if found else match.group(0)

    return _PLAN_PATH.sub(label, message)
