"""One field of the plan form: its form name, the plan path it fills, its label, its unit and
factor to SI in each unit system, its kind (the base of the field tables
:mod:`app.web.form_fields` and :mod:`app.web.form_fields_flight`).

The form speaks one unit system at a time (US or metric, the hidden ``form_units`` field of the
form; docs/launch-day.md "The form's units"): a quantity's field has a US unit and a metric
one (:data:`QUANTITIES`), its name says no unit (``site_elevation``), and the number typed is
read in the unit its label showed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from app.units import FT, INCH, KT, NMI, STATUTE_MILE

Kind = Literal["float", "int", "text", "textarea", "select", "datetime"]
System = Literal["us", "metric"]
SYSTEM_FIELD = "form_units"  # the form's hidden field: the system its numbers are typed in

# A quantity's unit in each system: (US unit, its factor to SI), (metric unit, factor).
QUANTITIES: dict[str, tuple[tuple[str, float], tuple[str, float]]] = {
    "height": (("ft", FT), ("m", 1.0)),  # altitudes, elevations, distances on the ground
    "length": (("ft", FT), ("m", 1.0)),  # a rail
    "speed": (("ft/s", FT), ("m/s", 1.0)),  # flight and descent speeds
    "wind": (("kt", KT), ("m/s", 1.0)),  # the wind at the pad and its gusts (as METARs)
    "small": (("in", INCH), ("cm", 0.01)),  # the body's and the parachutes' sizes
    "small_area": (("sq in", INCH**2), ("cm²", 1e-4)),
    "area": (("sq ft", FT**2), ("m²", 1.0)),
    "far": (("NM", NMI), ("km", 1000.0)),  # the waiver's circle
    "visibility": (("statute miles", STATUTE_MILE), ("km", 1000.0)),
}
# The decimals a number in each unit is shown with when it comes from a plan (SI) or from
# the other system: its input's step (a metres round trip shows 8,000 ft, not 7,999.99).
DECIMALS: dict[str, int] = {
    "ft": 1,
    "m": 2,
    "ft/s": 1,
    "m/s": 1,
    "kt": 1,
    "mph": 1,
    "km/h": 1,
    "in": 3,
    "cm": 2,
    "mm": 1,
    "sq in": 2,
    "cm²": 2,
    "sq ft": 2,
    "m²": 4,
    "NM": 2,
    "km": 3,
    "statute miles": 2,
    "lb": 3,
    "kg": 3,
}


@dataclass(frozen=True)
class FormField:
    """One input: its form name, the plan path it fills, and how to convert it.

    ``unit``/``factor`` are the US system's (and the only ones of a field whose unit is the
    same in both, "deg", "%", "kg/m³"); ``metric_unit``/``metric_factor`` the metric
    system's when it differs (a factor of 0: the same as US)."""

    name: str
    path: str
    label: str
    unit: str = ""
    factor: float = 1.0  # plan value (SI) = form value * factor
    kind: Kind = "float"
    required: bool = False  # blank is an error (others: blank = plan default / none)
    options: tuple[tuple[str, str], ...] = ()
    hint: str = ""
    metric_unit: str = ""
    metric_factor: float = 0.0
    metric_hint: str = ""  # the hint when it names a number in the unit ("default 100")

    def unit_in(self, system: str) -> str:
        """The unit the label shows in ``system`` ("ft AGL" / "m AGL")."""
        return self.metric_unit if system == "metric" and self.metric_factor else self.unit

    def factor_in(self, system: str) -> float:
        """SI per typed unit in ``system``."""
        return self.metric_factor if system == "metric" and self.metric_factor else self.factor

    def hint_in(self, system: str) -> str:
        return self.metric_hint if system == "metric" and self.metric_hint else self.hint

    @property
    def converts(self) -> bool:
        """Whether the number is typed in another unit in the other system."""
        return bool(self.metric_factor)


def quantity(kind: str, words: str = "") -> dict[str, Any]:
    """The unit keywords of a field of quantity ``kind`` (:data:`QUANTITIES`), ``words``
    after the unit ("AMSL", "AGL", "1σ")."""
    (us_unit, us_factor), (metric_unit, metric_factor) = QUANTITIES[kind]
    tail = f" {words}" if words else ""
    return {
        "unit": us_unit + tail,
        "factor": us_factor,
        "metric_unit": metric_unit + tail,
        "metric_factor": metric_factor,
    }


def base_unit(unit: str) -> str:
    """A label's unit without the words after it ("ft AMSL" -> "ft", "m 1σ" -> "m")."""
    for known in sorted(DECIMALS, key=len, reverse=True):
        if unit == known or unit.startswith(known + " "):
            return known
    return unit


def field(
    name: str, path: str, label: str, unit: str = "", factor: float = 1.0, **kw: Any
) -> FormField:
    return FormField(name, path, label, unit, factor, **kw)
