"""Small readers of an element's text: numbers, flags, densities, children, placement."""

from __future__ import annotations

import math
import re
from xml.etree.ElementTree import Element

from app.formats.ork.model import OrkError

# --- small readers -------------------------------------------------------------------------


def child_text(elem: Element | None, tag: str) -> str | None:
    if elem is None:
        return None
    child = elem.find(tag)
    if child is None or child.text is None:
        return None
    return child.text.strip()


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|NaN|-?Inf(?:inity)?")


def number_in(text: str | None) -> float | None:
    """A number of the file; "auto 0.0125" gives 0.0125, "auto" alone or text gives None."""
    if text is None:
        return None
    for token in text.replace(",", " ").split():
        if _NUMBER.fullmatch(token):
            try:
                value = float(token.replace("Inf", "inf"))
            except ValueError:
                continue
            return value if math.isfinite(value) else None
    return None


MAX_MAGNITUDE = 1e6
"""No size, mass, density or angle of a design is a million units: past that the file is
refused (a typo of 1e300 would overflow the volumes) rather than read."""


def child_number(elem: Element | None, tag: str) -> float | None:
    value = number_in(child_text(elem, tag))
    if value is not None and abs(value) > MAX_MAGNITUDE:
        where = name_of(elem) if elem is not None else "the file"
        raise OrkError(f"<{tag}> of {where!r}: {value:g} is out of range")
    return value


def _is_auto(elem: Element, tag: str) -> bool:
    text = child_text(elem, tag)
    return text is not None and text.lower().startswith("auto")


def flag_in(text: str | None) -> bool | None:
    if text is None:
        return None
    return text.strip().lower() == "true"


def material_density(elem: Element, tag: str = "material") -> float | None:
    child = elem.find(tag)
    if child is None:
        return None
    value = number_in(child.get("density"))
    if value is not None and abs(value) > MAX_MAGNITUDE:
        raise OrkError(f"material of {name_of(elem)!r}: density {value:g} is out of range")
    return value


def children_of(elem: Element) -> list[Element]:
    sub = elem.find("subcomponents")
    return list(sub) if sub is not None else []


def name_of(elem: Element) -> str:
    return child_text(elem, "name") or elem.tag


def axial_placement(elem: Element) -> tuple[str, float]:
    """(method, offset): ``<axialoffset method>`` (>= 1.8) else ``<position type>``."""
    for tag, attr in (("axialoffset", "method"), ("position", "type")):
        child = elem.find(tag)
        if child is not None:
            return (child.get(attr) or "after").lower(), number_in(child.text) or 0.0
    return "after", 0.0
