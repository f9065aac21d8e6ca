"""What every figure shares: the figure type, colours, fonts, rounding, axes and geometry.

A figure is Plotly's JSON (``{"data", "layout", "config"}``), built as plain dicts and lists
for the page to hand to plotly.js; :data:`Json` names that output type. The inputs of the
figure builders are the typed answers of :mod:`app.schemas` (no key guessing).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, TypedDict

import numpy as np
from numpy.typing import NDArray

from app.units import FT, KT, STATUTE_MILE
from app.web.unitsys import Units

# Plotly's figure JSON: heterogeneous by nature (traces, layout, config), written once here.
Json = dict[str, Any]
Figure = Json
FloatArray = NDArray[np.float64]

ZONE_COLOURS = {
    "red": "#c81e1e",
    "amber": "#e08a00",
    "blue": "#1f5fbf",
    "green": "#168a3a",
}
ZONE_FILLS = {
    "red": "rgba(200,30,30,0.05)",
    "amber": "rgba(224,138,0,0.07)",
    "blue": "rgba(31,95,191,0.07)",
    "green": "rgba(22,138,58,0.18)",
}
# The recovery failure modes' footprints (whole flight), apart from the zones' colours.
FOOTPRINT_COLOURS = {"main_fails": "#9b30ff", "drogue_fails": "#e0309a", "no_recovery": "#8b4513"}
FOOTPRINT_WORDS = {
    "main_fails": "Main fails",
    "drogue_fails": "Drogue fails",
    "no_recovery": "No recovery",
}
FEATURE_STYLE = {
    "dwelling": {"colour": "#7a1f5c", "symbol": "square", "name": "Dwelling"},
    "populated_area": {"colour": "#7a1f5c", "symbol": "square", "name": "Populated area"},
    "road": {"colour": "#333333", "symbol": "line-ew", "name": "Road"},
    "parcel": {"colour": "#8c6d1f", "symbol": "diamond", "name": "Land parcel"},
    "inaccessible": {"colour": "#2b7a78", "symbol": "x", "name": "Inaccessible"},
}
FONT = {"family": "system-ui, -apple-system, Segoe UI, Roboto, DejaVu Sans, Arial", "size": 14}
# The toolbar an RSO uses: download png, zoom, pan, reset (and the map's zoom in/out, it has
# no zoom box). Not "Share chart" (sendChartToCloud would upload the site to Plotly's
# cloud; showSendToCloud is on by default in plotly.js 4), and none of the rest, so a page
# of plots is not a long run of toolbar buttons (results.js also keeps them out of the
# keyboard's tab order).
TOOLBAR_REMOVED = (
    "sendChartToCloud",
    "select2d",
    "lasso2d",
    "zoomIn2d",
    "zoomOut2d",
    "autoScale2d",
    "toggleSpikelines",
    "hoverClosestCartesian",
    "hoverCompareCartesian",
    "toggleHover",
)
CONFIG: Json = {
    "displaylogo": False,
    "responsive": True,
    "showSendToCloud": False,
    "modeBarButtonsToRemove": list(TOOLBAR_REMOVED),
}
WAIVER_COLOUR = "#1f1f7a"
# A legend under the plot area, in the figure's (container) coordinates: the zones plots'
# and the map's (results.js and map.js make the bottom margin as tall as it).
LEGEND_BELOW = {
    "orientation": "h",
    "x": 0,
    "y": 0,
    "yref": "container",
    "yanchor": "bottom",
    "font": {"size": 12},
}


class FeatureLocal(TypedDict):
    """A site feature in local metres (``app.web.results.features_local``): ``xy`` is an
    (n, 2) array of east/north metres, NaN rows between the parts of a line or polygon (a
    point is one row)."""

    kind: str
    name: str
    xy: FloatArray


def json_rounded(values: FloatArray, digits: int) -> list[float | None]:
    """Rounded values as a JSON-ready list; NaN (a gap in a line) becomes None."""
    rounded = np.round(np.asarray(values, dtype=np.float64), digits)
    gaps = np.isnan(rounded)
    if gaps.any():
        as_objects = rounded.astype(object)
        as_objects[gaps] = None
        with_gaps: list[float | None] = as_objects.tolist()
        return with_gaps
    out: list[float | None] = rounded.tolist()
    return out


def figure_layout(title: str, **extra: object) -> Json:
    """Every figure's layout: the title at the left, the fonts, margins and a legend under
    the plot; ``extra`` keys (axes, annotations, ...) are set over it."""
    layout: Json = {
        "title": {"text": title, "x": 0.01, "xanchor": "left", "font": {"size": 17}},
        "font": FONT,
        "margin": {"l": 75, "r": 20, "t": 50, "b": 100},
        "legend": {"orientation": "h", "y": -0.3, "x": 0, "yanchor": "top"},
        "plot_bgcolor": "#ffffff",
        "paper_bgcolor": "#ffffff",
        "hovermode": "closest",
    }
    layout.update(extra)
    return layout


def figure_axis(title: str, **extra: object) -> Json:
    """An axis with its title, a light grid and outside ticks; ``extra`` keys set over it."""
    axis: Json = {
        "title": {"text": title},
        "gridcolor": "#dddddd",
        "zerolinecolor": "#999999",
        "linecolor": "#444444",
        "showline": True,
        "ticks": "outside",
    }
    axis.update(extra)
    return axis


def circle_xy(
    radius_m: float, center: tuple[float, float] = (0.0, 0.0), points: int = 241
) -> tuple[FloatArray, FloatArray]:
    """East and north metres of a circle (closed)."""
    theta = np.linspace(0.0, 2.0 * np.pi, points)
    return center[0] + radius_m * np.sin(theta), center[1] + radius_m * np.cos(theta)


def ellipse_xy(
    center_east_m: float,
    center_north_m: float,
    semi_major_m: float,
    semi_minor_m: float,
    major_axis_bearing_deg: float,
    points: int = 241,
) -> tuple[FloatArray, FloatArray]:
    """East and north metres of an ellipse whose major axis points to a bearing (closed).

    The major axis' unit vector is (sin b, cos b) in (east, north); the minor axis'
    (cos b, -sin b).
    """
    t = np.linspace(0.0, 2.0 * np.pi, points)
    b = np.radians(major_axis_bearing_deg)
    u, v = semi_major_m * np.cos(t), semi_minor_m * np.sin(t)
    east = center_east_m + u * np.sin(b) + v * np.cos(b)
    north = center_north_m + u * np.cos(b) - v * np.sin(b)
    return east, north


def exterior(geometry: Mapping[str, object] | None) -> tuple[FloatArray, FloatArray] | None:
    """The outer ring(s) of a GeoJSON Polygon or MultiPolygon, NaN between polygons."""
    if not geometry:
        return None
    kind, coords = geometry.get("type"), geometry.get("coordinates")
    if not isinstance(coords, list) or not coords:
        return None
    polygons = [coords] if kind == "Polygon" else coords if kind == "MultiPolygon" else []
    if not polygons:
        return None
    gap = np.full((1, 2), np.nan)
    blocks = [b for poly in polygons for b in (np.asarray(poly[0], dtype=np.float64), gap)]
    ring = np.concatenate(blocks[:-1])
    return ring[:, 0], ring[:, 1]


@dataclass(frozen=True)
class Scale:
    """SI -> the page's unit system for whole arrays (:mod:`app.web.unitsys` formats single
    numbers as text; a figure needs the factor and the unit word). Each ``*_si`` is the SI
    value of one display unit."""

    system: str
    far: str  # long distances: km | mi
    far_si: float
    height: str  # altitudes: m | ft
    height_si: float
    wind: str  # wind speeds: m/s | kt
    wind_si: float
    speed: str  # descent speeds: m/s | ft/s
    speed_si: float


METRIC = Scale("metric", "km", 1000.0, "m", 1.0, "m/s", 1.0, "m/s", 1.0)
US = Scale("us", "mi", STATUTE_MILE, "ft", FT, "kt", KT, "ft/s", FT)
# Distances in metres (the season's landing plot draws metres east and north).
METRES = Scale("metric", "m", 1.0, "m", 1.0, "m/s", 1.0, "m/s", 1.0)


def scale_for(units: Units | None) -> Scale:
    """The figure scale of a page's :class:`~app.web.unitsys.Units` (metric without one)."""
    if units is None:
        return METRIC
    scale = US if units.us else METRIC
    # The unit words are unitsys' own, so a page's tables and its plots say the same.
    return replace(
        scale,
        far=units.far_unit,
        height=units.height_unit,
        wind=units.wind_unit,
        speed=units.speed_unit,
    )
