"""Typed answers -> Plotly figure dicts (``{"data", "layout", "config"}``), never files.

The figures take the answers as the API's typed models (:mod:`app.schemas`): the page then
draws exactly what the API answers, with no guessing of an answer's type from its keys.
Arrays are built with numpy and handed over as lists (no loop over points); plotly.js renders
them in the browser from JSON embedded in the page.

The package, by job: :mod:`~app.plots.base` (figure type, colours, axes, geometry),
:mod:`~app.plots.zones` (the zones plot and its close-up), :mod:`~app.plots.mapview` (the
tile map), :mod:`~app.plots.profiles` (wind, descent, range) and
:mod:`~app.plots.calibration` (landings over flights).
"""

from __future__ import annotations

# The names the pages, the CLI and the tests use as ``plots.<name>``; everything else is
# imported from its module (app.plots.base, .zones, .marks, ...).
from app.plots.base import (
    CONFIG,
    LEGEND_BELOW,
    METRES,
    METRIC,
    FeatureLocal,
    Figure,
    Scale,
    circle_xy,
    ellipse_xy,
    figure_layout,
    scale_for,
)
from app.plots.calibration import landings_site_figure, misses_figure, reliability_figure
from app.plots.closeup import landing_close_up
from app.plots.mapview import map_figure
from app.plots.marks import site_marks
from app.plots.profiles import (
    add_member_profiles,
    break_wraps,
    descent_figures,
    range_figure,
    wind_figures,
)
from app.plots.zones import feature_traces_local, zones_figure

__all__ = [
    "CONFIG",
    "LEGEND_BELOW",
    "METRES",
    "METRIC",
    "FeatureLocal",
    "Figure",
    "Scale",
    "add_member_profiles",
    "break_wraps",
    "circle_xy",
    "descent_figures",
    "ellipse_xy",
    "feature_traces_local",
    "figure_layout",
    "landing_close_up",
    "landings_site_figure",
    "map_figure",
    "misses_figure",
    "range_figure",
    "reliability_figure",
    "scale_for",
    "site_marks",
    "wind_figures",
    "zones_figure",
]
