"""Figures by altitude and by angle: the wind profile, the mean descent, the ballistic range."""

from __future__ import annotations

import math

import numpy as np

from app.plots.base import (
    CONFIG,
    Figure,
    FloatArray,
    Json,
    figure_axis,
    figure_layout,
    json_rounded,
    scale_for,
)
from app.plots.marks import WIND_COLOUR, arrow_note
from app.schemas.ballistic import BallisticAnswer
from app.schemas.drift import DriftAnswer
from app.units import FT
from app.web.unitsys import Units


def break_wraps(direction_deg: FloatArray) -> FloatArray:
    """NaN where the heading wraps through north, so the line does not cross the plot."""
    jumps = np.abs(np.diff(direction_deg)) > 180.0
    out = direction_deg.astype(np.float64).copy()
    out[1:][jumps] = np.nan
    return out


def wind_figures(
    altitude_m_amsl: FloatArray,
    speed_ms: FloatArray,
    direction_from_deg: FloatArray,
    level_altitude_m_amsl: FloatArray,
    level_speed_ms: FloatArray,
    level_direction_from_deg: FloatArray,
    *,
    site_elevation_m: float,
    apogee_m_amsl: float,
    units: Units | None = None,
) -> tuple[Figure, Figure]:
    """Speed and heading by altitude: the model's interpolated profile and the given levels,
    each given level's speed marked with an arrow to where its wind blows (up = north)."""
    scale = scale_for(units)
    alt = np.asarray(altitude_m_amsl) / scale.height_si
    levels_alt = np.asarray(level_altitude_m_amsl) / scale.height_si
    # From 500 ft under the site to 3 % over apogee.
    bottom = (site_elevation_m - 500.0 * FT) / scale.height_si
    y_range = [float(bottom), float(apogee_m_amsl / scale.height_si) * 1.03]
    common = {
        "type": "scatter",
        "hovertemplate": f"%{{x:.0f}} at %{{y:.0f}} {scale.height}<extra></extra>",
    }
    speed = {
        "data": [
            {
                **common,
                "x": json_rounded(speed_ms / scale.wind_si, 2),
                "y": json_rounded(alt, 0),
                "mode": "lines",
                "name": "model (interpolated)",
                "line": {"color": "#1f5fbf", "width": 2.5},
            },
            {
                **common,
                "x": json_rounded(level_speed_ms / scale.wind_si, 2),
                "y": json_rounded(levels_alt, 0),
                "mode": "markers",
                "name": "given levels",
                "marker": {"color": "#000", "size": 8},
            },
            *([dict(ARROWS_TRACE)] if len(levels_alt) else []),
        ],
        "layout": figure_layout(
            "Wind speed by altitude",
            xaxis=figure_axis(f"speed ({scale.wind})", rangemode="tozero"),
            yaxis=figure_axis(f"altitude ({scale.height} AMSL)", range=y_range, automargin=True),
            annotations=_level_arrows(levels_alt, level_direction_from_deg),
            margin={"l": 75, "r": 50, "t": 50, "b": 100},
        ),
        "config": CONFIG,
    }
    heading = {
        "data": [
            {
                **common,
                "x": json_rounded(break_wraps(direction_from_deg), 1),
                "y": json_rounded(alt, 0),
                "mode": "lines",
                "name": "model (interpolated)",
                "line": {"color": "#1f5fbf", "width": 2.5},
            },
            {
                **common,
                "x": json_rounded(level_direction_from_deg, 1),
                "y": json_rounded(levels_alt, 0),
                "mode": "markers",
                "name": "given levels",
                "marker": {"color": "#000", "size": 8},
            },
        ],
        "layout": figure_layout(
            "Wind heading (from) by altitude",
            xaxis=figure_axis("from (deg true)", range=[0, 360], dtick=90),
            yaxis=figure_axis(f"altitude ({scale.height} AMSL)", range=y_range, automargin=True),
        ),
        "config": CONFIG,
    }
    return speed, heading


def _level_arrows(y: FloatArray, from_deg: FloatArray) -> list[Json]:
    """A column of arrows in the right margin of the plot area, one at each given level's
    altitude, pointing where its wind blows to in compass directions on the screen (up =
    north); the legend names them (:data:`ARROWS_TRACE`)."""
    length = 22.0  # px
    arrows: list[Json] = []
    for yi, d in zip(y.tolist(), from_deg.tolist(), strict=True):
        to = math.radians(d + 180.0)
        arrows.append(
            arrow_note(
                math.sin(to),
                math.cos(to),
                length,
                x=1.0,
                y=round(yi, 0),
                xref="paper",
                yref="y",
                xshift=24,  # in the right margin
            )
        )
    return arrows


# The arrows' legend entry (a line of their colour with no points).
ARROWS_TRACE: Json = {
    "type": "scatter",
    "mode": "lines",
    "x": [None],
    "y": [None],
    "name": "arrows: the wind blows to (up = N)",
    "line": {"color": WIND_COLOUR, "width": 2},
    "hoverinfo": "skip",
}


def add_member_profiles(
    speed_fig: Figure,
    heading_fig: Figure,
    altitude_m_amsl: FloatArray,
    speed_ms: FloatArray,
    direction_from_deg: FloatArray,
    units: Units | None = None,
) -> None:
    """The wind members' interpolated profiles ((members, nodes) arrays at the nodes
    ``altitude_m_amsl``) as one thin trace per figure under the model line, members
    separated by gaps (docs/ensembles.md)."""
    if speed_ms.size == 0:
        return
    scale = scale_for(units)
    alt = np.asarray(altitude_m_amsl) / scale.height_si
    count = speed_ms.shape[0]

    def joined(rows: FloatArray, digits: int) -> list[float | None]:
        out: list[float | None] = []
        for row in rows:
            out += [*json_rounded(row, digits), None]
        return out

    heights = joined(np.tile(alt, (count, 1)), 0)
    style = {
        "type": "scatter",
        "mode": "lines",
        "name": f"wind members ({count})",
        "line": {"color": "rgba(90, 90, 90, 0.45)", "width": 1},
        "hovertemplate": f"%{{x:.0f}} at %{{y:.0f}} {scale.height}<extra>member</extra>",
        "connectgaps": False,
    }
    breaks = np.vstack([break_wraps(row) for row in direction_from_deg])
    member_speed = {**style, "x": joined(speed_ms / scale.wind_si, 2), "y": heights}
    member_heading = {**style, "x": joined(breaks, 1), "y": heights}
    speed_fig["data"].insert(0, member_speed)
    heading_fig["data"].insert(0, member_heading)


def descent_figures(
    drift: DriftAnswer | None, units: Units | None = None
) -> tuple[Figure, Figure] | None:
    """Time and speed by altitude along the mean descent (``drift.descent.profile``)."""
    profile = drift.descent.profile if drift is not None else []
    if not profile:
        return None
    scale = scale_for(units)
    alt = np.array([p.altitude_m_amsl for p in profile], dtype=np.float64) / scale.height_si
    time_s = np.array([p.time_s for p in profile], dtype=np.float64)
    speed = np.array([p.speed_ms for p in profile], dtype=np.float64) / scale.speed_si

    def by_altitude(x: FloatArray, x_title: str, title: str, hover: str) -> Figure:
        return {
            "data": [
                {
                    "type": "scatter",
                    "mode": "lines",
                    "line": {"color": "#1f5fbf", "width": 2.5},
                    "x": json_rounded(x, 1),
                    "y": json_rounded(alt, 0),
                    "name": "descent",
                    "hovertemplate": hover + "<extra></extra>",
                }
            ],
            "layout": figure_layout(
                title,
                xaxis=figure_axis(x_title, rangemode="tozero"),
                yaxis=figure_axis(f"altitude ({scale.height} AMSL)", automargin=True),
                showlegend=False,
                margin={"l": 75, "r": 20, "t": 50, "b": 60},
            ),
            "config": CONFIG,
        }

    return (
        by_altitude(
            time_s,
            "time from apogee (s)",
            "Descent: time by altitude",
            f"%{{x:.0f}} s at %{{y:.0f}} {scale.height}",
        ),
        by_altitude(
            speed,
            f"descent speed ({scale.speed})",
            "Descent: speed by altitude",
            f"%{{x:.1f}} {scale.speed} at %{{y:.0f}} {scale.height}",
        ),
    )


def range_figure(
    ballistic: BallisticAnswer,
    *,
    launch_angle_deg: float,
    dwelling_m: float | None,
    units: Units | None = None,
) -> Figure | None:
    """Ballistic range against launch angle, with the distance to the nearest dwelling."""
    curve = ballistic.range_vs_angle
    if not curve:
        return None
    scale = scale_for(units)
    far = scale.far
    angles = np.array([c.angle_deg for c in curve], dtype=np.float64)
    ranges = np.array([c.range_m for c in curve], dtype=np.float64) / scale.far_si
    traces: list[Json] = [
        {
            "type": "scatter",
            "mode": "lines",
            "x": json_rounded(angles, 2),
            "y": json_rounded(ranges, 3),
            "name": f"ballistic range ({ballistic.method})",
            "line": {"color": "#c81e1e", "width": 2.5},
            "hovertemplate": f"%{{x:.1f}} deg: %{{y:.2f}} {far}<extra></extra>",
        }
    ]
    at_angle = float(np.interp(launch_angle_deg, angles, ranges))
    traces.append(
        {
            "type": "scatter",
            "mode": "markers",
            "x": [launch_angle_deg],
            "y": [round(at_angle, 3)],
            "name": f"this flight ({launch_angle_deg:g} deg)",
            "marker": {"color": "#1f5fbf", "size": 12, "symbol": "diamond"},
        }
    )
    shapes: list[Json] = []
    if dwelling_m:
        d = round(dwelling_m / scale.far_si, 4)
        traces.append(
            {
                "type": "scatter",
                "mode": "lines",
                "x": [float(angles.min()), float(angles.max())],
                "y": [d, d],
                "name": f"nearest dwelling ({d:.2f} {far})",
                "line": {"color": "#7a1f5c", "width": 2, "dash": "dash"},
            }
        )
    max_angle = ballistic.max_launch_angle_deg
    if max_angle is not None:
        shapes.append(
            {
                "type": "line",
                "x0": max_angle,
                "x1": max_angle,
                "yref": "paper",
                "y0": 0,
                "y1": 1,
                "line": {"color": "#7a1f5c", "width": 1.5, "dash": "dot"},
            }
        )
        traces.append(
            {
                "type": "scatter",
                "mode": "lines",
                "x": [max_angle, max_angle],
                "y": [None, None],
                "name": f"max launch angle ({max_angle:.1f} deg)",
                "line": {"color": "#7a1f5c", "width": 1.5, "dash": "dot"},
            }
        )
    return {
        "data": traces,
        "layout": figure_layout(
            "Ballistic range by launch angle",
            xaxis=figure_axis("launch angle from vertical (deg)"),
            yaxis=figure_axis(f"range ({far})", rangemode="tozero", automargin=True),
            shapes=shapes,
        ),
        "config": CONFIG,
    }
