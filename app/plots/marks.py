"""What names and orients a map-like figure: the site features' nearest points and labels,
the north arrow and the wind arrows aloft (the interactive twins of the data pack's
picture, app/services/datapack.py).

Labels and arrows are Plotly annotations, each with a ``name`` (``feature-label``,
``north-arrow``, ``wind-arrow``, ``wind-label``) that a test or a script can find them by.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from app.plots.base import FEATURE_STYLE, METRIC, FeatureLocal, FloatArray, Json, Scale
from app.plots.labels import Box, View, corner_box, place, point_box, text_px
from app.schemas.drift import WindLevelSI

# How many features get their name written beside them (as the data pack's picture).
LABELLED_FEATURES = 6
# How many wind levels get an arrow (spread over the profile, bottom and top kept).
WIND_ARROWS = 5
WIND_COLOUR = "#1f3b73"
LABEL_FONT_PX = 12


@dataclass(frozen=True)
class Nearest:
    """A feature's point nearest to a reference point, and how far it is (metres)."""

    feature: FeatureLocal
    distance_m: float
    east_m: float
    north_m: float


def _parts(xy: FloatArray) -> list[FloatArray]:
    """The parts of a feature's rows (NaN rows between them), each with finite rows only."""
    gaps = ~np.isfinite(xy).all(axis=1)
    chunks = np.split(xy, np.flatnonzero(gaps))
    return [c[np.isfinite(c).all(axis=1)] for c in chunks if np.isfinite(c).all(axis=1).any()]


def _inside(ring: FloatArray, east: float, north: float) -> bool:
    """Whether a point lies inside a closed ring (even-odd rule)."""
    x0, y0 = ring[:-1, 0], ring[:-1, 1]
    x1, y1 = ring[1:, 0], ring[1:, 1]
    crosses = (y0 > north) != (y1 > north)
    with np.errstate(divide="ignore", invalid="ignore"):
        at = x0 + (north - y0) * (x1 - x0) / (y1 - y0)
    return bool(np.count_nonzero(crosses & (east < at)) % 2)


def nearest_point(xy: FloatArray, east_m: float, north_m: float) -> tuple[float, float, float]:
    """(distance, east, north) of the nearest point of a feature to (east_m, north_m), on
    its segments for lines and rings; the distance is 0 inside a closed ring (the point
    returned is then the ring's nearest edge point, where a label does not hide the
    reference); inf and NaN for a feature with no finite point."""
    best = (math.inf, math.nan, math.nan)
    inside = False
    for part in _parts(np.asarray(xy, dtype=np.float64).reshape(-1, 2)):
        closed = len(part) >= 4 and np.allclose(part[0], part[-1])
        inside = inside or (closed and _inside(part, east_m, north_m))
        if len(part) == 1:
            candidates = part
        else:
            a, b = part[:-1], part[1:]
            d = b - a
            length2 = np.einsum("ij,ij->i", d, d)
            p = np.array([east_m, north_m])
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(length2 > 0, np.einsum("ij,ij->i", p - a, d) / length2, 0.0)
            candidates = a + np.clip(t, 0.0, 1.0)[:, None] * d
        dist = np.hypot(candidates[:, 0] - east_m, candidates[:, 1] - north_m)
        i = int(np.argmin(dist))
        if dist[i] < best[0]:
            best = (float(dist[i]), float(candidates[i, 0]), float(candidates[i, 1]))
    return (0.0, best[1], best[2]) if inside else best


def nearest_features(
    features: Sequence[FeatureLocal], east_m: float = 0.0, north_m: float = 0.0
) -> list[Nearest]:
    """Every feature with a finite point, nearest first to (east_m, north_m)."""
    found = []
    for feature in features:
        distance, e, n = nearest_point(feature["xy"], east_m, north_m)
        if math.isfinite(distance):
            found.append(Nearest(feature, distance, e, n))
    return sorted(found, key=lambda f: f.distance_m)


def kind_word(kind: str) -> str:
    return FEATURE_STYLE.get(kind, {"name": kind.replace("_", " ")})["name"]


def hover_line(feature: FeatureLocal, distance_m: float, scale: Scale) -> str:
    """A feature's hover text: its name, its kind and its distance from the launch site."""
    name = feature["name"] or kind_word(feature["kind"])
    digits = 0 if scale.far_si < 100 else 2  # metres whole, km and mi to 10 m
    far = f"{distance_m / scale.far_si:,.{digits}f} {scale.far}"
    return f"{name}<br>{kind_word(feature['kind'])}, {far} from the launch site"


def _label_text(feature: FeatureLocal) -> str:
    return feature["name"] or kind_word(feature["kind"])


def _label_note(text: str, colour: str, x: float, y: float) -> Json:
    return {
        "name": "feature-label",
        "x": round(x, 4),
        "y": round(y, 4),
        "xref": "x",
        "yref": "y",
        "text": text,
        "showarrow": False,
        "font": {"size": LABEL_FONT_PX, "color": colour},
        "bgcolor": "rgba(255,255,255,0.85)",
        "borderpad": 1,
    }


def feature_labels(
    features: Sequence[FeatureLocal],
    scale: Scale,
    *,
    around_m: tuple[float, float] = (0.0, 0.0),
    count: int = LABELLED_FEATURES,
    view: View | None = None,
) -> list[Json]:
    """Text labels for the ``count`` features nearest to ``around_m`` (the launch site on
    the zones plot) in the figure's units. With the ``view`` (the figure's extent, its
    sizes and what not to cover) each is placed clear of the others and of the arrows
    (:mod:`app.plots.labels`: beside its nearest point, else joined to it by a leader line,
    else left out, its name still on hover); without one, each is written up and right of
    its nearest point (the window's and season's plots, whose extent plotly chooses)."""
    nearest = nearest_features(features, *around_m)[:count]
    points = [(near.east_m / scale.far_si, near.north_m / scale.far_si) for near in nearest]
    texts = [_label_text(near.feature) for near in nearest]
    colours = [
        FEATURE_STYLE.get(near.feature["kind"], {"colour": "#555555"})["colour"] for near in nearest
    ]
    if view is None:
        return [
            {
                **_label_note(text, colour, x, y),
                "xanchor": "left",
                "yanchor": "bottom",
                "xshift": 3,
                "yshift": 3,
            }
            for (x, y), text, colour in zip(points, texts, colours, strict=True)
        ]
    sizes = [text_px(text, LABEL_FONT_PX) for text in texts]
    labels = []
    for (x, y), text, colour, spot in zip(
        points, texts, colours, place(points, sizes, view), strict=True
    ):
        if spot is None:
            continue
        note = {**_label_note(text, colour, x, y), "xanchor": "center", "yanchor": "middle"}
        if spot.leader:
            # The text box centred on the line's tail (ax, ay in px; ay grows downwards).
            note.update(
                showarrow=True,
                ax=spot.dx_px,
                ay=-spot.dy_px,
                arrowhead=0,
                arrowwidth=1,
                arrowcolor=colour,
                standoff=3,
            )
        else:
            note.update(xshift=spot.dx_px, yshift=spot.dy_px)
        labels.append(note)
    return labels


def marker_obstacles(points: Sequence[tuple[float, float]], half_px: float = 8.0) -> list[Box]:
    """Markers (the launch site, the mean landing, the labelled houses) a label must not
    cover, in the figure's units."""
    return [point_box(x, y, half_px) for x, y in points]


def point_features(
    features: Sequence[FeatureLocal],
    scale: Scale,
    around_m: tuple[float, float] = (0.0, 0.0),
    count: int = LABELLED_FEATURES,
) -> list[tuple[float, float]]:
    """The points (figure units) of the point features among the ``count`` nearest."""
    return [
        (near.east_m / scale.far_si, near.north_m / scale.far_si)
        for near in nearest_features(features, *around_m)[:count]
        if len(np.asarray(near.feature["xy"]).reshape(-1, 2)) == 1
    ]


def north_arrow() -> Json:
    """An arrow pointing up at the top right of the plot area, "N" at its tail (the axes
    are equal, so up is true north); :data:`NORTH_BOX_PX` is the room it takes."""
    return {
        "name": "north-arrow",
        "x": 1.0,
        "y": 1.0,
        "xref": "paper",
        "yref": "paper",
        "xshift": -14,
        "yshift": -4,
        "xanchor": "center",
        "yanchor": "top",
        "text": "N",
        "showarrow": True,
        "arrowhead": 2,
        "arrowsize": 1.2,
        "arrowwidth": 2,
        "arrowcolor": "#000000",
        "ax": 0,
        "ay": 34,
        "font": {"size": 14, "color": "#000000"},
        "bgcolor": "rgba(255,255,255,0.85)",
    }


# The north arrow's room from the plot area's top right corner (px: left, right, bottom,
# top): the head 4 px below the corner, "N" 34 px under it, a margin around.
NORTH_BOX_PX = (-30.0, 0.0, -56.0, 0.0)


def north_obstacle(extent: tuple[float, float, float, float]) -> Box:
    return corner_box(extent[1], extent[3], *NORTH_BOX_PX)


def site_annotations(
    features: Sequence[FeatureLocal],
    scale: Scale,
    extent: tuple[float, float, float, float],
    marked: Sequence[tuple[float, float]],
    *,
    around_m: tuple[float, float] = (0.0, 0.0),
    levels: Sequence[WindLevelSI] = (),
) -> list[Json]:
    """A site plot's annotations over ``extent`` (figure units): the labels of the features
    nearest ``around_m``, placed clear of each other, of the north arrow, of the wind
    column (with ``levels``), of the ``marked`` points (the launch site, the mean landing)
    and of the labelled houses' markers; then the north arrow and the wind column."""
    obstacles = [north_obstacle(extent), *marker_obstacles(marked, 9.0)]
    obstacles += marker_obstacles(point_features(features, scale, around_m), 7.0)
    wind = wind_obstacle(levels, scale, extent)
    if wind is not None:
        obstacles.append(wind)
    view = View.square(extent, obstacles)
    return [
        *feature_labels(features, scale, around_m=around_m, view=view),
        north_arrow(),
        *wind_arrows(levels, scale),
    ]


def site_marks(features: Sequence[FeatureLocal], scale: Scale = METRIC) -> list[Json]:
    """The labels of the features nearest the launch site and the north arrow, for a plot
    of the site with equal axes (the window's and the season's zone plots)."""
    return [*feature_labels(features, scale), north_arrow()]


def pick_levels(levels: Sequence[WindLevelSI], count: int = WIND_ARROWS) -> list[WindLevelSI]:
    """At most ``count`` non-variable levels, spread over the profile (lowest and highest
    kept), highest first."""
    steady = sorted((lv for lv in levels if not lv.variable), key=lambda lv: lv.altitude_m_amsl)
    if not steady:
        return []
    index = np.unique(np.linspace(0, len(steady) - 1, min(count, len(steady))).round())
    return [steady[int(i)] for i in index[::-1]]


def arrow_note(dx: float, dy: float, length_px: float, **where: object) -> Json:
    """An arrow of ``length_px`` pointing along (dx, dy) (east, north: screen right, up)
    and centred on its place: the head half a length downwind, the tail half upwind.
    ``where`` places it (x, y, their refs and any further shift, ``xshift``/``yshift``
    added to the centring)."""
    xshift = float(where.pop("xshift", 0.0))  # type: ignore[arg-type]
    yshift = float(where.pop("yshift", 0.0))  # type: ignore[arg-type]
    return {
        "name": "wind-arrow",
        **where,
        "xshift": round(xshift + dx * length_px / 2, 2),
        "yshift": round(yshift + dy * length_px / 2, 2),
        "ax": round(-dx * length_px, 2),
        "ay": round(dy * length_px, 2),
        "text": "",
        "showarrow": True,
        "arrowhead": 2,
        "arrowwidth": 2,
        "arrowcolor": WIND_COLOUR,
    }


# The wind column, in px from the plot area's top left corner: the title's top, the first
# row's centre, the rows' spacing, the arrows' length and where the rows' texts start.
WIND_TOP_PX = 3.0
WIND_FIRST_ROW_PX = 44.0
WIND_ROW_PX = 19.0
WIND_ARROW_PX = 18.0
WIND_TEXT_PX = 28.0
WIND_FONT_PX = 11


def _wind_texts(levels: Sequence[WindLevelSI], scale: Scale) -> tuple[str, list[str]]:
    title = f"wind aloft (to),<br>{scale.height} AMSL"
    rows = [
        f"{lv.altitude_m_amsl / scale.height_si:,.0f} {scale.height}"
        f" · {lv.speed_ms / scale.wind_si:.0f} {scale.wind}"
        for lv in levels
    ]
    return title, rows


def wind_arrows(levels: Sequence[WindLevelSI], scale: Scale) -> list[Json]:
    """The wind aloft as a column of arrows at the top left of the plot area, each pointing
    where that level's wind blows to and labelled with its altitude and speed; placed in
    px from the corner, so it takes the same room at every plot size
    (:func:`wind_obstacle`)."""
    picked = pick_levels(levels)
    if not picked:
        return []
    title, rows = _wind_texts(picked, scale)
    corner = {"x": 0.0, "y": 1.0, "xref": "paper", "yref": "paper"}
    marks: list[Json] = [
        {
            "name": "wind-title",
            **corner,
            "xshift": 4,
            "yshift": -WIND_TOP_PX,
            "xanchor": "left",
            "yanchor": "top",
            "text": title,
            "align": "left",
            "showarrow": False,
            "font": {"size": WIND_FONT_PX, "color": WIND_COLOUR},
            "bgcolor": "rgba(255,255,255,0.85)",
        }
    ]
    for k, (level, row) in enumerate(zip(picked, rows, strict=True)):
        to = math.radians(level.direction_deg + 180.0)
        dx, dy = math.sin(to), math.cos(to)  # east, north (screen right, up: equal axes)
        y_px = -(WIND_FIRST_ROW_PX + k * WIND_ROW_PX)
        marks.append(arrow_note(dx, dy, WIND_ARROW_PX, **corner, xshift=15, yshift=y_px))
        marks.append(
            {
                "name": "wind-label",
                **corner,
                "xshift": WIND_TEXT_PX,
                "yshift": y_px,
                "xanchor": "left",
                "yanchor": "middle",
                "text": row,
                "hovertext": f"from {level.direction_deg:03.0f}° true",
                "showarrow": False,
                "font": {"size": WIND_FONT_PX, "color": WIND_COLOUR},
                "bgcolor": "rgba(255,255,255,0.85)",
            }
        )
    return marks


def wind_obstacle(
    levels: Sequence[WindLevelSI], scale: Scale, extent: tuple[float, float, float, float]
) -> Box | None:
    """The room the wind column takes at the top left corner of ``extent`` (None without
    levels), from the estimated sizes of its texts."""
    picked = pick_levels(levels)
    if not picked:
        return None
    title, rows = _wind_texts(picked, scale)
    width = max(
        4 + max(text_px(line, WIND_FONT_PX)[0] for line in title.split("<br>")),
        WIND_TEXT_PX + max(text_px(row, WIND_FONT_PX)[0] for row in rows),
    )
    bottom = WIND_FIRST_ROW_PX + (len(rows) - 1) * WIND_ROW_PX + WIND_ROW_PX / 2
    return corner_box(extent[0], extent[3], 0.0, width + 4, -(bottom + 4), 0.0)
