"""The component tree laid out along the rocket: each component's place from the nose tip."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from xml.etree.ElementTree import Element

from app.formats.ork.model import (
    BODY_TAGS,
    FIN_TAGS,
    INTERNAL_TAGS,
    NOT_WEIGHED_TAGS,
    POD_TAGS,
    RECOVERY_TAGS,
)
from app.formats.ork.shapes import fin_planform
from app.formats.ork.values import axial_placement, child_number, children_of, name_of

# --- the component tree --------------------------------------------------------------------


@dataclass
class Placed:
    elem: Element
    x_top: float
    length: float
    children: list[Placed] = field(default_factory=list)
    outer_radius: float | None = None  # body tube / inner tube outer radius
    inner_radius: float | None = None


def _component_length(elem: Element) -> float:
    tag = elem.tag
    if tag in FIN_TAGS:
        planform = fin_planform(elem)
        return planform[1] if planform else 0.0
    if tag in RECOVERY_TAGS or tag in {"masscomponent", "shockcord"}:
        return child_number(elem, "packedlength") or 0.0
    return child_number(elem, "length") or 0.0


def _place(elem: Element, parent: Placed, previous_end: float) -> Placed:
    method, offset = axial_placement(elem)
    length = _component_length(elem)
    if method == "absolute":
        x = offset
    elif method == "top":
        x = parent.x_top + offset
    elif method == "middle":
        x = parent.x_top + (parent.length - length) / 2 + offset
    elif method == "bottom":
        x = parent.x_top + parent.length - length + offset
    else:  # after
        x = previous_end + offset
    return Placed(elem, x, length)


def layout_stage(stage: Element, x_top: float, ignored: list[str]) -> Placed:
    placed = Placed(stage, x_top, 0.0)
    cursor = x_top
    body: list[Placed] = []
    last_radius: float | None = None
    for child in children_of(stage):
        if child.tag not in BODY_TAGS:
            if child.tag in POD_TAGS:
                body_child = Placed(child, cursor, 0.0)
                placed.children.append(body_child)
            else:
                ignored.append(f"{child.tag} '{name_of(child)}' directly in a stage")
            continue
        node = _place(child, placed, cursor)
        cursor = node.x_top + node.length
        if child.tag == "bodytube":
            node.outer_radius = child_number(child, "radius")
            thickness = child_number(child, "thickness")
            if node.outer_radius is not None and thickness is not None:
                node.inner_radius = max(node.outer_radius - thickness, 0.0)
        elif child.tag in {"nosecone", "transition"}:
            node.outer_radius = child_number(child, "aftradius")
        body.append(node)
        placed.children.append(node)
    # An "auto" radius with no value follows the neighbour (OpenRocket's automatic radius).
    for i, node in enumerate(body):
        if node.outer_radius is None:
            neighbours = [n.outer_radius for n in body[i - 1 : i] + body[i + 1 : i + 2]]
            known = [r for r in neighbours if r is not None]
            node.outer_radius = known[0] if known else last_radius
        last_radius = node.outer_radius or last_radius
    placed.length = cursor - x_top
    for node in body:
        _layout_inside(node, ignored)
    return placed


def _layout_inside(parent: Placed, ignored: list[str]) -> None:
    previous_end = parent.x_top
    for child in children_of(parent.elem):
        if child.tag in POD_TAGS:
            parent.children.append(Placed(child, parent.x_top, 0.0))
            continue
        if child.tag not in FIN_TAGS | RECOVERY_TAGS | INTERNAL_TAGS | NOT_WEIGHED_TAGS:
            ignored.append(f"{child.tag} '{name_of(child)}'")
            continue
        node = _place(child, parent, previous_end)
        previous_end = node.x_top + node.length
        if child.tag in {"innertube", "tubecoupler"}:
            node.outer_radius = child_number(child, "outerradius")
            thickness = child_number(child, "thickness")
            if node.outer_radius is None and parent.inner_radius is not None:
                node.outer_radius = parent.inner_radius
            if node.outer_radius is not None and thickness is not None:
                node.inner_radius = max(node.outer_radius - thickness, 0.0)
        parent.children.append(node)
        _layout_inside(node, ignored)


def walk_placed(node: Placed) -> Iterable[Placed]:
    yield node
    for child in node.children:
        yield from walk_placed(child)
