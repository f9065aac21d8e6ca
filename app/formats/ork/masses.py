"""Masses and centres of gravity of the laid-out components, with OpenRocket's overrides."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from xml.etree.ElementTree import Element

import numpy as np

from app.formats.ork.model import FIN_TAGS, NOT_WEIGHED_TAGS, POD_TAGS
from app.formats.ork.shapes import fin_planform, nose_profile, polygon_area, shell_volume
from app.formats.ork.tree import Placed
from app.formats.ork.values import child_number, child_text, flag_in, material_density, name_of

# --- masses --------------------------------------------------------------------------------


def count_in_cluster(elem: Element) -> int:
    text = (child_text(elem, "clusterconfiguration") or "single").lower()
    if text == "single":
        return 1
    if text == "double":
        return 2
    match = re.match(r"(\d+)", text)
    return int(match.group(1)) if match else 1


def _instances(elem: Element) -> int:
    value = child_number(elem, "instancecount")
    return max(int(value), 1) if value is not None else 1


def _annulus(outer: float | None, inner: float | None, length: float, rho: float | None) -> float:
    if outer is None or rho is None or length <= 0:
        return 0.0
    inner = min(max(inner or 0.0, 0.0), outer)
    return math.pi * (outer * outer - inner * inner) * length * rho


def _own_mass_cg(
    node: Placed, parent: Placed | None, siblings: list[Placed]
) -> tuple[float, float]:
    elem = node.elem
    tag = elem.tag
    middle = node.x_top + node.length / 2
    rho = material_density(elem)
    length = node.length
    if tag == "bodytube":
        return _annulus(node.outer_radius, node.inner_radius, length, rho), middle
    if tag in {"nosecone", "transition"}:
        return _body_of_revolution(node, rho)
    if tag in FIN_TAGS:
        planform = fin_planform(elem)
        thickness = child_number(elem, "thickness") or 0.0
        count = int(child_number(elem, "fincount") or child_number(elem, "instancecount") or 1)
        if planform is None or rho is None:
            return 0.0, middle
        area, cx = polygon_area(planform[0])
        return area * thickness * count * rho, node.x_top + cx
    if tag in {"innertube", "tubecoupler"}:
        count = count_in_cluster(elem) if tag == "innertube" else 1
        return count * _annulus(node.outer_radius, node.inner_radius, length, rho), middle
    if tag in {"centeringring", "bulkhead", "engineblock"}:
        outer = child_number(elem, "outerradius")
        if outer is None:
            outer = parent.inner_radius if parent is not None else None
        inner = child_number(elem, "innerradius") if tag == "centeringring" else None
        if tag == "centeringring" and inner is None:
            tubes = [s.outer_radius for s in siblings if s.elem.tag == "innertube"]
            inner = max((r for r in tubes if r is not None), default=0.0)
        if tag == "engineblock":
            thickness = child_number(elem, "thickness") or 0.0
            inner = max((outer or 0.0) - thickness, 0.0)
        return _instances(elem) * _annulus(outer, inner, length, rho), middle
    if tag == "launchlug":
        outer = child_number(elem, "radius")
        thickness = child_number(elem, "thickness") or 0.0
        inner = (outer - thickness) if outer is not None else None
        return _instances(elem) * _annulus(outer, inner, length, rho), middle
    if tag == "masscomponent":
        return child_number(elem, "mass") or 0.0, middle
    if tag == "shockcord":
        return (child_number(elem, "cordlength") or 0.0) * (rho or 0.0), middle
    if tag == "parachute":
        diameter = child_number(elem, "diameter") or 0.0
        canopy = math.pi * diameter**2 / 4 * (rho or 0.0)
        lines = (child_number(elem, "linecount") or 0.0) * (child_number(elem, "linelength") or 0.0)
        return canopy + lines * (material_density(elem, "linematerial") or 0.0), middle
    if tag == "streamer":
        area = (child_number(elem, "striplength") or 0.0) * (
            child_number(elem, "stripwidth") or 0.0
        )
        return area * (rho or 0.0), middle
    return 0.0, middle


def _body_of_revolution(node: Placed, rho: float | None) -> tuple[float, float]:
    elem = node.elem
    if rho is None or node.length <= 0:
        return 0.0, node.x_top + node.length / 2
    shape = (child_text(elem, "shape") or "conical").lower()
    parameter = child_number(elem, "shapeparameter")
    aft = child_number(elem, "aftradius") or node.outer_radius or 0.0
    fore = 0.0 if elem.tag == "nosecone" else (child_number(elem, "foreradius") or aft)
    filled = (child_text(elem, "thickness") or "").lower() == "filled"
    thickness = None if filled else (child_number(elem, "thickness") or 0.0)
    x_rel = np.linspace(0.0, 1.0, 201)
    if elem.tag == "nosecone" and (child_text(elem, "isflipped") or "").lower() == "true":
        x_rel = x_rel[::-1].copy()
    fineness = node.length / aft if aft > 0 else 5.0
    profile = nose_profile(shape, parameter, x_rel, fineness)
    radius = fore + (aft - fore) * profile
    xs = node.x_top + np.linspace(0.0, node.length, 201)
    volume, cg = shell_volume(radius, xs, thickness)
    mass = volume * rho
    moment = mass * cg
    for end, sign_x in (("aft", node.x_top + node.length), ("fore", node.x_top)):
        s_len = child_number(elem, f"{end}shoulderlength") or 0.0
        s_rad = child_number(elem, f"{end}shoulderradius") or 0.0
        s_thk = child_number(elem, f"{end}shoulderthickness") or 0.0
        if s_len <= 0 or s_rad <= 0:
            continue
        s_mass = _annulus(s_rad, s_rad - s_thk, s_len, rho)
        if (child_text(elem, f"{end}shouldercapped") or "").lower() == "true":
            s_mass += math.pi * s_rad**2 * s_thk * rho
        centre = sign_x + s_len / 2 if end == "aft" else sign_x - s_len / 2
        mass += s_mass
        moment += s_mass * centre
    return mass, (moment / mass if mass > 0 else node.x_top + node.length / 2)


@dataclass
class _Sum:
    mass: float = 0.0
    moment: float = 0.0

    def add(self, mass: float, cg: float) -> None:
        self.mass += mass
        self.moment += mass * cg

    @property
    def cg(self) -> float | None:
        return self.moment / self.mass if self.mass > 0 else None


def weigh(
    node: Placed,
    parent: Placed | None,
    siblings: list[Placed],
    overrides: list[str],
    skipped: list[str],
    version_minor: int,
) -> tuple[float, float | None]:
    """(mass, cg) of a component and what it holds, with the file's overrides."""
    elem = node.elem
    if elem.tag in POD_TAGS:
        skipped.append(f"{elem.tag} '{name_of(elem)}' and what it holds")
        return 0.0, None
    if elem.tag in NOT_WEIGHED_TAGS:
        skipped.append(f"{elem.tag} '{name_of(elem)}'")
        return 0.0, None
    assembly = elem.tag in {"stage", "rocket"}
    own_mass, own_cg = (0.0, node.x_top) if assembly else _own_mass_cg(node, parent, siblings)
    subtotal = _Sum()
    for child in node.children:
        m, cg = weigh(child, node, node.children, overrides, skipped, version_minor)
        if cg is not None:
            subtotal.add(m, cg)
    old_flag = flag_in(child_text(elem, "overridesubcomponents"))
    mass_sub = flag_in(child_text(elem, "overridesubcomponentsmass"))
    cg_sub = flag_in(child_text(elem, "overridesubcomponentscg"))
    if mass_sub is None:
        mass_sub = old_flag if old_flag is not None else assembly
    if cg_sub is None:
        cg_sub = old_flag if old_flag is not None else assembly
    override_mass = child_number(elem, "overridemass")
    override_cg = child_number(elem, "overridecg")
    if override_mass is not None or override_cg is not None:
        overrides.append(name_of(elem))
    if override_mass is not None and not mass_sub:
        own_mass = override_mass
    if override_cg is not None and not cg_sub:
        own_cg = node.x_top + override_cg
    total = _Sum()
    total.add(own_mass, own_cg)
    total.add(subtotal.mass, subtotal.cg if subtotal.cg is not None else own_cg)
    mass, cg = total.mass, total.cg
    if override_mass is not None and mass_sub:
        mass = override_mass
    if override_cg is not None and cg_sub:
        cg = node.x_top + override_cg
    return mass, cg
