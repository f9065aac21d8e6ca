"""Shapes: the nose profile, shells of revolution, fin planforms and their equivalent
trapezoid."""

from __future__ import annotations

import math
from collections.abc import Sequence
from xml.etree.ElementTree import Element

import numpy as np

from app.formats.ork.model import OrkError
from app.formats.ork.values import MAX_MAGNITUDE, child_number, name_of, number_in

# --- shapes --------------------------------------------------------------------------------


def nose_profile(
    shape: str, parameter: float | None, x_over_l: np.ndarray, fineness: float = 5.0
) -> np.ndarray:
    """The radius over the aft radius of OpenRocket's nose / transition shapes at x / L.

    Formulas (OpenRocket technical documentation, section 3.1.1 "Nose cones"; Crowell,
    "The descriptive geometry of nose cones", 1996): conical r = x; tangent ogive of
    ``fineness`` L/R (parameter 1; other parameters are approximated by it); ellipsoid
    r = sqrt(2x - x^2);
    power series r = x^k; parabolic series r = (2x - k x^2) / (2 - k); Haack series
    theta = acos(1 - 2x), r = sqrt(theta - sin(2 theta)/2 + k sin^3 theta) / sqrt(pi).
    """
    x = np.clip(x_over_l, 0.0, 1.0)
    k = parameter
    if shape == "conical":
        return x
    if shape == "ellipsoid":
        return np.sqrt(np.clip(2 * x - x * x, 0.0, None))
    if shape == "power":
        return x ** (0.5 if k is None else max(k, 1e-6))
    if shape == "parabolic":
        kk = 1.0 if k is None else k
        return (2 * x - kk * x * x) / (2 - kk)
    if shape == "haack":
        kk = 0.0 if k is None else k
        theta = np.arccos(1 - 2 * x)
        inner = theta - np.sin(2 * theta) / 2 + kk * np.sin(theta) ** 3
        return np.sqrt(np.clip(inner, 0.0, None) / math.pi)
    # ogive: the tangent ogive of the given fineness L/R (its profile is not scale-free):
    # rho = (R^2 + L^2) / (2R), r = sqrt(rho^2 - (L - x)^2) + R - rho, in units of R.
    fineness = max(float(fineness), 1e-3)
    rho = (1 + fineness**2) / 2  # ogive radius over R, for L/R = fineness
    xs = x * fineness
    return np.sqrt(np.clip(rho**2 - (fineness - xs) ** 2, 0.0, None)) + 1 - rho


def shell_volume(
    radius_fn: np.ndarray, x: np.ndarray, thickness_m: float | None
) -> tuple[float, float]:
    """(volume m^3, centroid x) of a body of revolution r(x): a shell of the given wall
    thickness (measured normal to the surface), or solid when ``thickness_m`` is None."""
    r = radius_fn
    if len(x) < 2 or x[-1] <= x[0]:
        return 0.0, float(x[0]) if len(x) else 0.0
    slope = np.gradient(r, x)
    if thickness_m is None:
        inner = np.zeros_like(r)
    else:
        inner = np.clip(r - thickness_m * np.sqrt(1 + slope * slope), 0.0, None)
    area = math.pi * (r * r - inner * inner)
    volume = float(np.trapezoid(area, x))
    if volume <= 0:
        return 0.0, float((x[0] + x[-1]) / 2)
    return volume, float(np.trapezoid(area * x, x) / volume)


def polygon_area(points: Sequence[tuple[float, float]]) -> tuple[float, float]:
    """(area, centroid x) of a closed planform (shoelace); the area is positive."""
    pts = list(points)
    if len(pts) < 3:
        return 0.0, 0.0
    a = 0.0
    cx = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
        cross = x0 * y1 - x1 * y0
        a += cross
        cx += (x0 + x1) * cross
    if abs(a) < 1e-15:
        return 0.0, 0.0
    return abs(a) / 2.0, cx / (3.0 * a)


def equivalent_trapezoid(
    area_m2: float, span_m: float, root_m: float, centroid_x_m: float
) -> tuple[float, float, float, bool]:
    """A trapezoid with the fin's area, span and root chord: (root, tip, sweep, tip_zeroed).

    tip = 2 A / s - c_r (the area of a trapezoid is (c_r + c_t) s / 2); when that is
    negative (a fin more pointed than a triangle) the tip is 0 and the root 2 A / s. The
    sweep puts the trapezoid's area centroid where the fin's is:
    x_c = (c_r^2 + c_r c_t + c_t^2 + m (c_r + 2 c_t)) / (3 (c_r + c_t)), solved for m.
    """
    if span_m <= 0 or area_m2 <= 0:
        return root_m, 0.0, 0.0, False
    tip = 2.0 * area_m2 / span_m - root_m
    zeroed = False
    if tip < 0:
        tip, root_m, zeroed = 0.0, 2.0 * area_m2 / span_m, True
    denominator = root_m + 2.0 * tip
    sweep = 0.0
    if denominator > 0:
        sweep = (3.0 * (root_m + tip) * centroid_x_m - (root_m**2 + root_m * tip + tip**2)) / (
            denominator
        )
    return root_m, tip, sweep, zeroed


def fin_planform(elem: Element) -> tuple[list[tuple[float, float]], float] | None:
    """The planform of one fin (x from the root's leading edge, y outward) and its length."""
    kind = elem.tag
    if kind == "trapezoidfinset":
        root = child_number(elem, "rootchord") or 0.0
        tip = child_number(elem, "tipchord") or 0.0
        span = child_number(elem, "height") or 0.0
        sweep = child_number(elem, "sweeplength") or 0.0
        return [(0.0, 0.0), (sweep, span), (sweep + tip, span), (root, 0.0)], root
    if kind == "ellipticalfinset":
        root = child_number(elem, "rootchord") or 0.0
        span = child_number(elem, "height") or 0.0
        t = np.linspace(0.0, math.pi, 121)
        xs = root / 2 - root / 2 * np.cos(t)
        ys = span * np.sin(t)
        return [(float(a), float(b)) for a, b in zip(xs, ys, strict=True)], root
    if kind == "freeformfinset":
        holder = elem.find("finpoints")
        if holder is None:
            return None
        pts = []
        for point in holder.findall("point"):
            px, py = number_in(point.get("x")), number_in(point.get("y"))
            if px is None or py is None or max(abs(px), abs(py)) > MAX_MAGNITUDE:
                raise OrkError(f"{name_of(elem)}: a fin point without a number x or y in range")
            pts.append((px, py))
        if len(pts) < 3:
            return None
        x0 = pts[0][0]
        pts = [(px - x0, py) for px, py in pts]
        return pts, max(p[0] for p in pts) - min(p[0] for p in pts)
    return None
