"""The zones, scatter and site features on web-map tiles (Plotly ``scattermap``, lon/lat)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from app.plots.base import (
    CONFIG,
    FOOTPRINT_COLOURS,
    LEGEND_BELOW,
    WAIVER_COLOUR,
    ZONE_COLOURS,
    ZONE_FILLS,
    FeatureLocal,
    Figure,
    FloatArray,
    Json,
    exterior,
    figure_layout,
    json_rounded,
    scale_for,
)
from app.plots.marks import LABELLED_FEATURES, kind_word, nearest_features, north_arrow
from app.plots.zones import (
    feature_traces_local,
    footprint_name,
    landing_points,
    sub_apogee,
    waiver_name,
    zone_label,
    zone_outlines,
    zones_by_name,
)
from app.schemas.assess import AssessAnswer
from app.web.unitsys import Units

ToLonLat = Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]]


def map_figure(
    answer: AssessAnswer,
    lat_deg: float,
    lon_deg: float,
    to_lonlat: ToLonLat,
    *,
    apogee_offset_m: tuple[float, float] = (0.0, 0.0),
    features_local: Sequence[FeatureLocal] = (),
    units: Units | None = None,
) -> Figure:
    """The same zones, scatter and site features on OpenStreetMap tiles (``scattermap``).

    ``to_lonlat(east_m, north_m) -> (lon, lat)`` is the site's projection (vectorised).
    Only the green zone is filled (translucent, over the tiles); the circles are outlines,
    so no two fills mix into another colour.
    """
    scale = scale_for(units)
    drift, zones = answer.drift, answer.zones
    by_name = zones_by_name(zones)
    traces: list[Json] = []
    for name, (east, north) in zone_outlines(zones).items():
        lonlat = exterior(by_name[name].geometry)
        lon, lat = lonlat if lonlat is not None else to_lonlat(east, north)
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(lon, 6),
                "lat": json_rounded(lat, 6),
                "mode": "lines",
                "name": zone_label(name, by_name[name], scale),
                "line": {"color": ZONE_COLOURS[name], "width": 3},
                "fill": "toself" if name == "green" else "none",
                "fillcolor": ZONE_FILLS[name],
                "hoverinfo": "name",
                "meta": {"role": "zone", "zone": name},
            }
        )
    sky = answer.sky
    circle = exterior(sky.waiver.geometry) if sky is not None and sky.waiver is not None else None
    if circle is not None and sky is not None:
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(circle[0], 6),
                "lat": json_rounded(circle[1], 6),
                "mode": "lines",
                "name": waiver_name(sky),
                "line": {"color": WAIVER_COLOUR, "width": 2},
                "hoverinfo": "name",
                "meta": {"role": "waiver"},
            }
        )
    for fp in zones.footprints or []:
        ring = exterior(fp.geometry)
        if ring is None:
            local = exterior(fp.geometry_local)
            if local is None:
                continue
            ring = to_lonlat(local[0], local[1])
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(np.asarray(ring[0], dtype=np.float64), 6),
                "lat": json_rounded(np.asarray(ring[1], dtype=np.float64), 6),
                "mode": "lines",
                "name": footprint_name(fp.mode, fp.probability),
                "line": {"color": FOOTPRINT_COLOURS.get(fp.mode, "#555555"), "width": 2},
                "hoverinfo": "name",
                "meta": {"role": "footprint", "mode": fp.mode},
            }
        )
    points = landing_points(drift)
    if len(points):
        lon, lat = to_lonlat(points[:, 0], points[:, 1])
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(lon, 6),
                "lat": json_rounded(lat, 6),
                "mode": "markers",
                "name": f"Landing points ({len(points)})",
                "marker": {"color": "#111111", "size": 5, "opacity": 0.5},
                "hoverinfo": "skip",
                "meta": {"role": "landing"},
            }
        )
    sub_e, sub_n = sub_apogee(drift, apogee_offset_m)
    specials: list[tuple[float, float, str, str, int]] = [
        (sub_e, sub_n, "Sub-apogee point", "#6a1b9a", 16)
    ]
    if drift is not None:
        mean = drift.mean_landing
        specials.append((mean.east_m, mean.north_m, "Mean landing point", "#d100d1", 14))
    specials.append((0.0, 0.0, "Launch site", "#000000", 10))
    for east_m, north_m, name, colour, size in specials:
        lon, lat = to_lonlat(np.array([east_m]), np.array([north_m]))
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(lon, 6),
                "lat": json_rounded(lat, 6),
                "mode": "markers",
                "name": name,
                "marker": {"color": colour, "size": size},
                "meta": {"role": name.lower().replace(" ", "_")},
            }
        )
    for trace in feature_traces_local(features_local, scale):
        east = np.array(trace["x"], dtype=np.float64) * scale.far_si  # None (a gap) -> NaN
        north = np.array(trace["y"], dtype=np.float64) * scale.far_si
        lon, lat = to_lonlat(east, north)
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(lon, 6),
                "lat": json_rounded(lat, 6),
                "mode": "markers" if trace["mode"] == "markers" else "lines",
                "name": trace["name"],
                "text": trace["text"],
                "marker": {"color": trace["marker"]["color"], "size": 10},
                "line": {"color": trace["line"]["color"], "width": 3},
                "hoverinfo": "text",
                "meta": trace["meta"],
            }
        )
    nearest = nearest_features(features_local)[:LABELLED_FEATURES]
    if nearest:
        lon, lat = to_lonlat(
            np.array([n.east_m for n in nearest]), np.array([n.north_m for n in nearest])
        )
        traces.append(
            {
                "type": "scattermap",
                "lon": json_rounded(lon, 6),
                "lat": json_rounded(lat, 6),
                # With markers (invisible): plotly.js works the text's offset out from the
                # marker's size, which a "text" trace has not (NaN: the map library refused
                # the layer and the page fell back to the local plot).
                "mode": "markers+text",
                "marker": {"size": 10, "opacity": 0},
                "text": [n.feature["name"] or kind_word(n.feature["kind"]) for n in nearest],
                "textposition": "top right",
                "textfont": {"size": 12, "color": "#222222"},
                "name": f"Names of the nearest {len(nearest)} features",
                "showlegend": False,
                "hoverinfo": "skip",
                "meta": {"role": "feature_labels"},
            }
        )
    fit = fit_bounds(traces)
    layout = figure_layout(
        "Zones on the map",
        map={
            "style": "open-street-map",
            "center": {"lat": (fit[1] + fit[3]) / 2, "lon": (fit[0] + fit[2]) / 2},
            "zoom": zoom_to_fit(fit, 380.0, 380.0),
        },
        margin={"l": 10, "r": 10, "t": 50, "b": 10},
        # Under the map (map.js sets the bottom margin to its height): over the map it hid
        # a third of a phone's view.
        legend=dict(LEGEND_BELOW),
        # The map is drawn north up (no bearing is set), so the arrow points up.
        annotations=[north_arrow()],
        # The first view: map.js fits these bounds (west, south, east, north) to the map's
        # size on the screen, with a margin (``FIT_MARGIN``).
        meta={"fit": [round(v, 6) for v in fit], "fit_margin": FIT_MARGIN},
    )
    return {"data": traces, "layout": layout, "config": CONFIG}


# The share of the map's width and height left around the fitted area on each side.
FIT_MARGIN = 0.06
# What the first view shows whole: the zones, the failure footprints and the waiver circle.
FIT_ROLES = ("zone", "footprint", "waiver")


def fit_bounds(traces: Sequence[Json]) -> tuple[float, float, float, float]:
    """(west, south, east, north) of the traces the first view must show whole
    (:data:`FIT_ROLES`), else of every trace."""
    chosen = [t for t in traces if t["meta"]["role"] in FIT_ROLES] or list(traces)
    lon = np.concatenate([np.array(t["lon"], dtype=np.float64) for t in chosen])
    lat = np.concatenate([np.array(t["lat"], dtype=np.float64) for t in chosen])
    return (
        float(np.nanmin(lon)),
        float(np.nanmin(lat)),
        float(np.nanmax(lon)),
        float(np.nanmax(lat)),
    )


def _mercator_y(lat_deg: float) -> float:
    """Web Mercator y of a latitude, 0 at the top of the world and 1 at its bottom."""
    phi = math.radians(max(min(lat_deg, 85.0511), -85.0511))
    return (1.0 - math.log(math.tan(math.pi / 4 + phi / 2)) / math.pi) / 2.0


def zoom_to_fit(
    bounds: tuple[float, float, float, float],
    width_px: float,
    height_px: float,
    margin: float = FIT_MARGIN,
) -> float:
    """The web-map zoom (512 px world at zoom 0, as the map library counts) at which the
    bounds fill the map of ``width_px`` x ``height_px`` but a ``margin`` share each side;
    static/map.js does the same on the map's real size."""
    west, south, east, north = bounds
    dx = max((east - west) / 360.0, 1e-9)
    dy = max(_mercator_y(south) - _mercator_y(north), 1e-9)
    room = 1.0 - 2.0 * margin
    zoom = math.log2(min(width_px * room / (512.0 * dx), height_px * room / (512.0 * dy)))
    return float(min(max(zoom, 0.0), 18.0))
