"""Calibration over flights (issue 13): the reliability diagram, the misses, the site plot.

Built from the typed calibration answer (:class:`~app.schemas.landings.CalibrationOut`),
in the page's unit system (:class:`~app.web.unitsys.Units`; metric without one): the misses
in ft or m, the site plot in mi or km.
"""

from __future__ import annotations

from app.plots.base import CONFIG, Figure, Json, figure_axis, figure_layout, scale_for
from app.schemas.landings import CalibrationOut
from app.web.unitsys import Units


def reliability_figure(calibration: CalibrationOut) -> Figure:
    """Observed share inside each probability ellipse against the expected share, with the
    binomial (Wilson) interval of each; a calibrated model sits on the diagonal."""
    cover = calibration.coverage
    data: list[Json] = [
        {
            "type": "scatter",
            "mode": "lines",
            "x": [0, 1],
            "y": [0, 1],
            "name": "calibrated (observed = expected)",
            "line": {"color": "#888888", "dash": "dash"},
        },
        {
            "type": "scatter",
            "mode": "markers",
            "x": [c.expected for c in cover],
            "y": [c.observed for c in cover],
            "name": f"observed over {calibration.flights} flights (95 % interval)",
            "marker": {"size": 10, "color": "#1f5fa8"},
            "error_y": {
                "type": "data",
                "symmetric": False,
                "array": [c.interval[1] - c.observed for c in cover],
                "arrayminus": [c.observed - c.interval[0] for c in cover],
            },
        },
    ]
    layout = figure_layout(
        "Reliability of the probability ellipses",
        xaxis=figure_axis("expected share inside (ellipse level)", range=[0, 1.02]),
        yaxis=figure_axis("observed share of landings inside", range=[0, 1.02]),
    )
    return {"data": data, "layout": layout, "config": CONFIG}


def _marker(name: str, symbol: str) -> Json:
    """One black marker at the origin: the predicted mean, or the launch site."""
    return {
        "type": "scatter",
        "mode": "markers",
        "x": [0],
        "y": [0],
        "name": name,
        "marker": {"size": 12, "symbol": symbol, "color": "#222222"},
    }


def _plane_layout(title: str, east: str, north: str) -> Json:
    """A layout with equal east and north axes."""
    return figure_layout(
        title, xaxis=figure_axis(east), yaxis=figure_axis(north, scaleanchor="x", scaleratio=1)
    )


def misses_figure(calibration: CalibrationOut, units: Units | None = None) -> Figure:
    """Each flight's miss (landing minus predicted mean), east and north, in ``units``'
    short distance (ft or m; m without one)."""
    scale = scale_for(units)
    per, word = scale.height_si, scale.height
    flights = calibration.flight_scores
    text = [
        f"{f.plan_name} · {f.site}<br>miss {f.score.miss_m / per:,.0f} {word}, "
        f"d = {f.score.mahalanobis:.2f}"
        for f in flights
    ]
    data: list[Json] = [
        {
            "type": "scatter",
            "mode": "markers",
            "x": [round((f.east_m - f.predicted_east_m) / per, 2) for f in flights],
            "y": [round((f.north_m - f.predicted_north_m) / per, 2) for f in flights],
            "text": text,
            "hoverinfo": "text",
            "name": "landing - predicted mean",
            "marker": {"size": 8, "color": "#b3412e"},
        },
        _marker("predicted mean", "cross"),
    ]
    layout = _plane_layout(
        "Each flight's miss from its predicted mean landing", f"east ({word})", f"north ({word})"
    )
    return {"data": data, "layout": layout, "config": CONFIG}


def landings_site_figure(calibration: CalibrationOut, units: Units | None = None) -> Figure:
    """Each flight on the site plot: the predicted mean landing, where it landed, and the
    miss between them, east and north of the pad (every site's pad at 0, 0) in ``units``'
    long distance (mi or km; km without one), as the other site plots."""
    scale = scale_for(units)
    per, word = scale.far_si, scale.far
    flights = calibration.flight_scores
    xs: list[float | None] = []
    ys: list[float | None] = []
    for f in flights:
        xs += [round(f.predicted_east_m / per, 4), round(f.east_m / per, 4), None]
        ys += [round(f.predicted_north_m / per, 4), round(f.north_m / per, 4), None]
    where = f"%{{x:.2f}} {word} E, %{{y:.2f}} {word} N"
    data: list[Json] = [
        {
            "type": "scatter",
            "mode": "lines",
            "x": xs,
            "y": ys,
            "name": "miss",
            "line": {"color": "#999999", "width": 1},
            "hoverinfo": "skip",
        },
        {
            "type": "scatter",
            "mode": "markers",
            "x": xs[0::3],
            "y": ys[0::3],
            "name": "predicted mean landing",
            "hovertemplate": f"predicted: {where}<extra></extra>",
            "marker": {"size": 8, "symbol": "circle-open", "color": "#1f5fa8"},
        },
        {
            "type": "scatter",
            "mode": "markers",
            "x": xs[1::3],
            "y": ys[1::3],
            "text": [f"{f.plan_name} · {f.site}" for f in flights],
            "hovertemplate": f"%{{text}}: {where}<extra>landed</extra>",
            "name": "where it landed",
            "marker": {"size": 8, "symbol": "x", "color": "#b3412e"},
        },
        _marker("launch site", "triangle-up"),
    ]
    layout = _plane_layout(
        "The flights on the site plot", f"east of the pad ({word})", f"north of the pad ({word})"
    )
    return {"data": data, "layout": layout, "config": CONFIG}
