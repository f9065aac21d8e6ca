"""The zones around the launch site in local km (equal axes) and its landing close-up.

Built from the typed assess answer (:class:`~app.schemas.assess.AssessAnswer`): the zones,
the drift's scatter and mean landing, the whole flight's footprints and ascent, the wind
members' means, the waiver circle and the site's features.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from app.plots.base import (
    CONFIG,
    FEATURE_STYLE,
    FOOTPRINT_COLOURS,
    FOOTPRINT_WORDS,
    LEGEND_BELOW,
    METRIC,
    WAIVER_COLOUR,
    ZONE_COLOURS,
    FeatureLocal,
    Figure,
    FloatArray,
    Json,
    Scale,
    circle_xy,
    ellipse_xy,
    exterior,
    figure_axis,
    figure_layout,
    json_rounded,
    scale_for,
)
from app.plots.marks import hover_line, nearest_point, site_annotations
from app.schemas.assess import AssessAnswer, ZoneOut, ZonesOut
from app.schemas.drift import DriftAnswer
from app.schemas.sky import SkyOut
from app.web.unitsys import Units

ZONE_ORDER = ("red", "amber", "blue", "green")
# The zones plot's margin around what it draws, a share of its side each way.
EXTENT_PAD = 0.04
# Opaque tints of the zone colours (the colour over white at 8-20 %): drawn largest zone
# first, each zone's own tint shows in its ring and no two mix (no alpha over alpha).
ZONE_TINTS = {"red": "#fae8e8", "amber": "#fcf0dc", "blue": "#e4ecf7", "green": "#d0e8d6"}


def zones_by_name(zones: ZonesOut | None) -> dict[str, ZoneOut]:
    if zones is None:
        return {}
    found = {"red": zones.red, "amber": zones.amber, "blue": zones.blue, "green": zones.green}
    return {name: zone for name, zone in found.items() if zone is not None}


def zone_outline(zone: ZoneOut) -> tuple[FloatArray, FloatArray] | None:
    """A zone's outline in local metres: its polygon as the decision used it (the ellipse
    grown by its margin), else its ellipse, else its circle."""
    drawn = exterior(zone.geometry_local)
    if drawn is not None:
        return drawn
    if zone.ellipse is not None:
        e = zone.ellipse
        return ellipse_xy(
            e.center_east_m,
            e.center_north_m,
            e.semi_major_m,
            e.semi_minor_m,
            e.major_axis_bearing_deg,
        )
    if zone.radius_m is not None:
        return circle_xy(zone.radius_m, (zone.center_east_m, zone.center_north_m))
    return None


def zone_outlines(zones: ZonesOut | None) -> dict[str, tuple[FloatArray, FloatArray]]:
    """Each zone's outline in local metres (red first)."""
    outlines: dict[str, tuple[FloatArray, FloatArray]] = {}
    for name, zone in zones_by_name(zones).items():
        ring = zone_outline(zone)
        if ring is not None:
            outlines[name] = ring
    return outlines


def zone_label(name: str, zone: ZoneOut, scale: Scale = METRIC) -> str:
    if zone.radius_m is not None:
        return f"{name.capitalize()} zone (r {zone.radius_m / scale.far_si:.2f} {scale.far})"
    if zone.ellipse is not None:
        return f"Green zone ({zone.ellipse.probability * 100:g} % ellipse)"
    return f"{name.capitalize()} zone"


def feature_traces_local(features: Sequence[FeatureLocal], scale: Scale = METRIC) -> list[Json]:
    """Site features in local km (or mi), one trace per kind; each point's hover names its
    feature, the feature's kind and its distance from the launch site."""
    by_kind: dict[str, list[FeatureLocal]] = {}
    for feature in features:
        by_kind.setdefault(feature["kind"] or "feature", []).append(feature)
    traces = []
    for kind, members in by_kind.items():
        style = FEATURE_STYLE.get(kind, {"colour": "#555555", "symbol": "circle", "name": kind})
        gap = np.full((1, 2), np.nan)
        blocks = [b for f in members for b in (np.asarray(f["xy"], dtype=np.float64), gap)]
        xy = np.concatenate(blocks)
        hovers = [hover_line(f, nearest_point(f["xy"], 0.0, 0.0)[0], scale) for f in members]
        text = np.repeat(hovers, [len(f["xy"]) + 1 for f in members]).tolist()
        only_points = all(len(f["xy"]) == 1 for f in members)
        traces.append(
            {
                "type": "scatter",
                "x": json_rounded(xy[:, 0] / scale.far_si, 4),
                "y": json_rounded(xy[:, 1] / scale.far_si, 4),
                "text": text,
                "name": style["name"],
                "mode": "markers" if only_points else "lines",
                "marker": {
                    "color": style["colour"],
                    "symbol": style["symbol"],
                    "size": 12,
                    "line": {"color": "#ffffff", "width": 1.5},
                },
                "line": {"color": style["colour"], "width": 2},
                "hovertemplate": "%{text}<extra></extra>",
                "meta": {"role": "feature", "kind": kind},
            }
        )
    return traces


def waiver_outline(sky: SkyOut | None) -> tuple[FloatArray, FloatArray] | None:
    """The waiver circle (issue 19) in local metres."""
    if sky is None or sky.waiver is None:
        return None
    return exterior(sky.waiver.geometry_local)


def waiver_name(sky: SkyOut) -> str:
    waiver = sky.waiver
    if waiver is None:
        return "Waiver circle"
    reference = f" {waiver.reference}" if waiver.reference else ""
    size = f", {waiver.radius_m / 1852:.2f} NM" if waiver.radius_m is not None else ""
    return f"Waiver circle{reference}{size}"


def waiver_trace_local(sky: SkyOut | None, scale: Scale = METRIC) -> list[Json]:
    """The waiver circle as a dashed outline on the zones plot (no fill: it is a limit)."""
    outline = waiver_outline(sky)
    if outline is None or sky is None:
        return []
    east, north = outline
    return [
        {
            "type": "scatter",
            "x": json_rounded(east / scale.far_si, 4),
            "y": json_rounded(north / scale.far_si, 4),
            "mode": "lines",
            "name": waiver_name(sky),
            "line": {"color": WAIVER_COLOUR, "width": 2, "dash": "dash"},
            "hoverinfo": "name",
            "meta": {"role": "waiver"},
        }
    ]


def footprint_name(mode: str, probability: float) -> str:
    return f"{FOOTPRINT_WORDS.get(mode, mode)} footprint (p {probability * 100:.2g} %)"


def _whole_flight_traces(
    drift: DriftAnswer | None, zones: ZonesOut | None, scale: Scale = METRIC
) -> list[Json]:
    """The failure footprints (legend: mode and probability), the nominal ascent track and
    the apogee cloud, when the answer has the whole flight (none otherwise)."""
    traces: list[Json] = []
    for fp in (zones.footprints if zones is not None else None) or []:
        ring = exterior(fp.geometry_local)
        if ring is None:
            continue
        traces.append(
            {
                "type": "scatter",
                "x": json_rounded(ring[0] / scale.far_si, 4),
                "y": json_rounded(ring[1] / scale.far_si, 4),
                "mode": "lines",
                "name": footprint_name(fp.mode, fp.probability),
                "line": {
                    "color": FOOTPRINT_COLOURS.get(fp.mode, "#555555"),
                    "width": 2,
                    "dash": "dash",
                },
                "hoverinfo": "name",
                "meta": {"role": "footprint", "mode": fp.mode},
            }
        )
    flight = drift.flight if drift is not None else None
    if flight is None:
        return traces
    if flight.track.east_m:
        traces.append(
            {
                "type": "scatter",
                "x": json_rounded(np.asarray(flight.track.east_m) / scale.far_si, 4),
                "y": json_rounded(np.asarray(flight.track.north_m) / scale.far_si, 4),
                "mode": "lines",
                "name": "Ascent track (nominal flight)",
                "line": {"color": "#ff6f00", "width": 2.5},
                "hovertemplate": _where(scale, "ascent"),
                "meta": {"role": "ascent"},
            }
        )
    apogees = np.asarray(flight.apogee_points, dtype=np.float64).reshape(-1, 2)
    if len(apogees):
        traces.append(
            cloud_trace(
                apogees, "Apogee points", "rgba(255,111,0,0.35)", 3, scale, "apogee", "apogee_cloud"
            )
        )
    return traces


def cloud_trace(
    points: FloatArray, name: str, colour: str, size: int, scale: Scale, what: str, role: str
) -> Json:
    """A cloud of points (landings, apogees; (n, 2) metres), WebGL above 5,000 points; the
    hover says where each is and ``what`` it is."""
    return {
        "type": "scattergl" if len(points) > 5000 else "scatter",
        "x": json_rounded(points[:, 0] / scale.far_si, 3),
        "y": json_rounded(points[:, 1] / scale.far_si, 3),
        "mode": "markers",
        "name": f"{name} ({len(points)})",
        "marker": {"color": colour, "size": size},
        "hovertemplate": _where(scale, what),
        "meta": {"role": role},
    }


def _where(scale: Scale, what: str) -> str:
    """A hover template of a point's position in the figure's units."""
    return f"%{{x:.2f}} {scale.far} E, %{{y:.2f}} {scale.far} N<extra>{what}</extra>"


def member_means_traces(drift: DriftAnswer | None, scale: Scale = METRIC) -> list[Json]:
    """The members' mean landing points (a run with wind members; docs/ensembles.md), one
    trace, each point named by its member; those outside the small-scale green ellipse
    drawn hollow; none without members."""
    members = [m for m in (drift.members if drift is not None else None) or [] if m.mean_landing]
    if not members:
        return []
    means = [m.mean_landing for m in members if m.mean_landing is not None]
    return [
        {
            "type": "scatter",
            "mode": "markers",
            "name": f"Member mean landings ({len(members)})",
            "x": [round(p.east_m / scale.far_si, 4) for p in means],
            "y": [round(p.north_m / scale.far_si, 4) for p in means],
            "text": [f"{m.label} ({100 * m.share:.1f}% of samples)" for m in members],
            "marker": {
                "color": "#0d47a1",
                "size": 8,
                "symbol": ["diamond-open" if m.outside_green else "diamond" for m in members],
            },
            "hovertemplate": "%{text}: " + _where(scale, ""),
            "meta": {"role": "members"},
        }
    ]


def marker(
    east_m: float,
    north_m: float,
    name: str,
    colour: str,
    symbol: str,
    size: int,
    role: str,
    scale: Scale = METRIC,
) -> Json:
    return {
        "type": "scatter",
        "x": [round(east_m / scale.far_si, 4)],
        "y": [round(north_m / scale.far_si, 4)],
        "mode": "markers",
        "name": name,
        "marker": {
            "color": colour,
            "symbol": symbol,
            "size": size,
            "line": {"color": "#ffffff", "width": 1},
        },
        "hovertemplate": name + ": " + _where(scale, ""),
        "meta": {"role": role},
    }


def landing_points(drift: DriftAnswer | None) -> FloatArray:
    """The drift's landing points, (n, 2) east/north metres (empty without a drift)."""
    points = drift.landing_points if drift is not None else []
    return np.asarray(points, dtype=np.float64).reshape(-1, 2)


def sub_apogee(drift: DriftAnswer | None, offset: tuple[float, float]) -> tuple[float, float]:
    """Where the descent started: the drift's sub-apogee point, else the plan's offset."""
    if drift is None:
        return offset
    return drift.sub_apogee.east_m, drift.sub_apogee.north_m


def square_extent(
    traces: Sequence[Json], pad: float = EXTENT_PAD
) -> tuple[float, float, float, float]:
    """The square (left, right, bottom, top) around every trace's points with a margin of
    ``pad`` of its side each way: the zones plot's axes ranges, so the labels are placed in
    the extent drawn."""
    xs = np.concatenate([np.array(t["x"], dtype=np.float64) for t in traces] + [np.zeros(1)])
    ys = np.concatenate([np.array(t["y"], dtype=np.float64) for t in traces] + [np.zeros(1)])
    x0, x1, y0, y1 = (
        float(f(a)) for a, f in ((xs, np.nanmin), (xs, np.nanmax), (ys, np.nanmin), (ys, np.nanmax))
    )
    span = max(x1 - x0, y1 - y0, 1e-3) * (1 + 2 * pad)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return cx - span / 2, cx + span / 2, cy - span / 2, cy + span / 2


def marked(
    drift: DriftAnswer | None, sub: tuple[float, float], scale: Scale
) -> list[tuple[float, float]]:
    """The markers labels keep clear of (figure units): the launch site, the sub-apogee
    point and the mean landing point."""
    points = [(0.0, 0.0), sub]
    if drift is not None:
        points.append((drift.mean_landing.east_m, drift.mean_landing.north_m))
    return [(e / scale.far_si, n / scale.far_si) for e, n in points]


def legend_entries(traces: Sequence[Json]) -> int:
    return sum(1 for t in traces if t.get("showlegend", True))


def zones_layout(
    title: str,
    scale: Scale,
    entries: int,
    annotations: list[Json],
    extent: tuple[float, float, float, float],
) -> Json:
    """Equal axes (``scaleanchor``) ranged to the ``extent`` the labels were placed in,
    short axis titles in the figure's units, the legend under the plot area in container
    coordinates (results.js fits the margin to it)."""
    rows = math.ceil(entries / 2)
    x_range = [round(extent[0], 4), round(extent[1], 4)]
    y_range = [round(extent[2], 4), round(extent[3], 4)]
    return figure_layout(
        title,
        xaxis=figure_axis(
            f"east ({scale.far})", constrain="domain", automargin=True, range=x_range
        ),
        yaxis=figure_axis(
            f"north ({scale.far})",
            scaleanchor="x",
            scaleratio=1,
            automargin=True,
            range=y_range,
            # Both axes give up domain, never range, to keep the scales equal: a range
            # widened on a narrow screen would stay widened when the window grows again.
            constrain="domain",
        ),
        legend=dict(LEGEND_BELOW),
        margin={"l": 60, "r": 10, "t": 50, "b": 60 + 21 * rows},
        annotations=annotations,
        meta={"legend_below": True, "units": scale.system},
        autosize=True,
    )


def zones_figure(
    answer: AssessAnswer,
    *,
    apogee_offset_m: tuple[float, float] = (0.0, 0.0),
    features_local: Sequence[FeatureLocal] = (),
    units: Units | None = None,
) -> Figure:
    """The zones around the launch site in km (mi in US units), equal scaling on both axes,
    with the north arrow, the wind arrows aloft and the nearest features' names."""
    scale = scale_for(units)
    drift, zones = answer.drift, answer.zones
    by_name = zones_by_name(zones)
    traces: list[Json] = []
    outlines = zone_outlines(zones)
    # Largest first, opaque tints: a smaller zone covers the larger one's tint inside it.
    for name in sorted(outlines, key=lambda n: -by_name[n].area_m2):
        east, north = outlines[name]
        traces.append(
            {
                "type": "scatter",
                "x": json_rounded(east / scale.far_si, 4),
                "y": json_rounded(north / scale.far_si, 4),
                "mode": "lines",
                "name": zone_label(name, by_name[name], scale),
                "line": {"color": ZONE_COLOURS[name], "width": 3 if name == "green" else 2.5},
                "fill": "toself",
                "fillcolor": ZONE_TINTS[name],
                "hoverinfo": "name",
                "meta": {"role": "zone", "zone": name},
            }
        )
    traces += _whole_flight_traces(drift, zones, scale)
    points = landing_points(drift)
    if len(points):
        traces.append(
            cloud_trace(
                points, "Landing points", "rgba(20,20,20,0.45)", 4, scale, "landing", "landing"
            )
        )
    if drift is not None:
        mean = drift.mean_landing
        traces.append(
            marker(
                mean.east_m,
                mean.north_m,
                "Mean landing point",
                "#d100d1",
                "x",
                15,
                "mean_landing",
                scale,
            )
        )
    traces += member_means_traces(drift, scale)
    sub_e, sub_n = sub_apogee(drift, apogee_offset_m)
    traces.append(
        marker(sub_e, sub_n, "Sub-apogee point", "#6a1b9a", "triangle-up", 16, "apogee", scale)
    )
    traces.append(marker(0.0, 0.0, "Launch site", "#000000", "star", 14, "site", scale))
    traces += waiver_trace_local(answer.sky, scale)
    # Site features last, on top: a house under the mean landing point must stay visible.
    traces += feature_traces_local(features_local, scale)
    extent = square_extent(traces)
    annotations = site_annotations(
        features_local,
        scale,
        extent,
        marked(drift, (sub_e, sub_n), scale),
        levels=drift.inputs.wind_levels if drift is not None else (),
    )
    layout = zones_layout("Zones around the launch site", scale, len(traces), annotations, extent)
    return {"data": traces, "layout": layout, "config": CONFIG}
