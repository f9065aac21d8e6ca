"""The landing close-up: the zones figure zoomed to where the rocket comes down."""

from __future__ import annotations

import copy
from collections.abc import Sequence

import numpy as np

from app.plots.base import CONFIG, FeatureLocal, Figure, scale_for
from app.plots.marks import site_annotations
from app.plots.zones import legend_entries, marked, sub_apogee, zones_layout
from app.schemas.assess import AssessAnswer
from app.web.unitsys import Units

CLOSE_UP_EXTENT = ("landing", "mean_landing", "members", "apogee", "site")
CLOSE_UP_ROLES = (*CLOSE_UP_EXTENT, "feature")


def landing_close_up(
    zones_fig: Figure,
    answer: AssessAnswer | None = None,
    *,
    features_local: Sequence[FeatureLocal] = (),
    units: Units | None = None,
    pad: float = 0.15,
) -> Figure:
    """The zones figure zoomed to where the rocket comes down (scatter, green zone, site).

    Copies of the same traces (so the same colours), axes ranged to the landing area with a
    margin, scaling still equal; its own legend names only what the close-up is about (the
    scatter, the green zone, the points and the features), and the features nearest the
    mean landing point are labelled (``answer`` and ``features_local`` given).
    """
    scale = scale_for(units)
    data = copy.deepcopy(zones_fig["data"])
    # The extent: the scatter, the points and the green zone (not the features, which may
    # reach far out); the legend: those and the features.
    keep = [
        t for t in data if t["meta"]["role"] in CLOSE_UP_EXTENT or t["meta"].get("zone") == "green"
    ]
    kept = {id(t) for t in keep}
    for trace in data:
        if id(trace) not in kept and trace["meta"]["role"] not in CLOSE_UP_ROLES:
            trace["showlegend"] = False
    # None (a gap) becomes NaN in a float array; the extent ignores it.
    xs = np.concatenate([np.array(t["x"], dtype=np.float64) for t in keep])
    ys = np.concatenate([np.array(t["y"], dtype=np.float64) for t in keep])
    x0, x1, y0, y1 = np.nanmin(xs), np.nanmax(xs), np.nanmin(ys), np.nanmax(ys)
    span = max(float(x1 - x0), float(y1 - y0), 200.0 / scale.far_si) * (1 + 2 * pad)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    around = (0.0, 0.0)
    points = [(0.0, 0.0)]
    if answer is not None and answer.drift is not None:
        around = (answer.drift.mean_landing.east_m, answer.drift.mean_landing.north_m)
        points = marked(answer.drift, sub_apogee(answer.drift, (0.0, 0.0)), scale)
    extent = (cx - span / 2, cx + span / 2, cy - span / 2, cy + span / 2)
    annotations = site_annotations(features_local, scale, extent, points, around_m=around)
    entries = legend_entries(data)
    layout = zones_layout("Landing area (close-up)", scale, entries, annotations, extent)
    return {"data": data, "layout": layout, "config": CONFIG}
