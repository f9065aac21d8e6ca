"""The data pack drawn: the PDF made by the server and the zones picture (PNG).

Page 1 (A4 portrait): the model's decision and its reasons, the zones picture (zones, the
landing scatter, the site's named dwellings, roads and parcels, a north arrow and the wind
arrows aloft), the wind table, the key numbers and the sign-off block. Page 2: a close-up
of the landing area, every finding and warning, the zones (full sizes), the inputs. Page 3:
the wind profile. Every number is in the unit system asked for (US: ft, mi, kt, ft/s;
metric: m, km, m/s); the inputs stay as stored (SI). The content comes from
app/services/datapack.py.

Drawn with matplotlib's object API (``Figure``, never pyplot: no global state, so two
requests can draw at once, and no display; its PDF backend embeds the DejaVu fonts it ships
with), so the image needs no system library. The creation date is left out of the metadata:
the same assessment in the same units gives the same bytes.
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.patches import FancyBboxPatch

from app.quantities import MILE, Units, utc_minutes
from app.services.datapack import (
    US,
    Feature,
    Labels,
    close_up_limits_m,
    findings_text,
    inputs_text,
    key_numbers,
    site_features,
    warnings_text,
    wind_levels_si,
    wind_table,
    zone_outline_m,
    zone_size_short,
    zone_size_words,
)
from app.services.datapack_flight import page_flight
from app.store import AssessmentRow
from app.units import FT, KT

A4_IN = (8.27, 11.69)
ZONE_COLOURS = {"red": "#c81e1e", "amber": "#e08a00", "blue": "#1f5fbf", "green": "#168a3a"}
ZONE_ALPHA = {"red": 0.05, "amber": 0.08, "blue": 0.08, "green": 0.2}
FEATURE_STYLE = {
    "dwelling": ("#7a1f5c", "s", "Dwelling"),
    "populated_area": ("#7a1f5c", "s", "Populated area"),
    "road": ("#333333", "_", "Road"),
    "parcel": ("#8c6d1f", "D", "Land parcel"),
    "inaccessible": ("#2b7a78", "x", "Inaccessible"),
}
STATUS_TEXT = {
    "go": ("GO", "The rules allow this flight.", "#1d7a34"),
    "no_go": ("NO GO", "Do not launch: a rule forbids this flight.", "#b3261e"),
    "judgement": ("RSO JUDGEMENT", "The rules leave this flight to the RSO.", "#9a6700"),
}
# How many features get their name written beside them (the nearest to the launch site).
LABELLED_FEATURES = 6


def _scale(u: Units) -> float:
    """Metres in one unit of the picture's axes: mi (US) or km (metric)."""
    return MILE if u.us else 1000.0


# -- the picture -----------------------------------------------------------------------


def _draw_north_arrow(ax: Any) -> None:
    ax.annotate(
        "N",
        xy=(0.94, 0.95),
        xytext=(0.94, 0.82),
        xycoords="axes fraction",
        ha="center",
        va="center",
        fontsize=10,
        fontweight="bold",
        arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 1.5},
    )


def _draw_wind_arrows(ax: Any, row: AssessmentRow, u: Units) -> None:
    """Arrows of the wind aloft (where it blows to), one per level, in a column at the left
    edge of the picture, labelled with the level's altitude and speed in ``u``."""
    levels = wind_levels_si(row)
    if not levels:
        return
    # Keep at most 8 levels, spread over the profile.
    pick = np.unique(np.linspace(0, len(levels) - 1, min(8, len(levels))).round().astype(int))
    blows_from = (row.wind or {}).get("direction", "from") == "from"
    n = len(pick)
    for k, i in enumerate(pick[::-1]):
        altitude_m, speed_ms, direction_deg = levels[int(i)]
        to_deg = direction_deg + (180.0 if blows_from else 0.0)
        dx, dy = math.sin(math.radians(to_deg)), math.cos(math.radians(to_deg))
        y = 0.93 - k * (0.55 / max(n - 1, 1))
        x = 0.07
        ax.annotate(
            "",
            xy=(x + 0.035 * dx, y + 0.035 * dy),
            xytext=(x - 0.035 * dx, y - 0.035 * dy),
            xycoords="axes fraction",
            arrowprops={"arrowstyle": "-|>", "color": "#1f3b73", "lw": 1.2},
        )
        ax.text(
            x + 0.05,
            y,
            f"{u.height(altitude_m)}: {u.wind(speed_ms, 0)}",
            transform=ax.transAxes,
            fontsize=5.5,
            va="center",
            color="#1f3b73",
            bbox={"facecolor": "white", "alpha": 0.7, "edgecolor": "none", "pad": 0.5},
        )
    ax.text(0.02, 0.985, "wind aloft (to)", transform=ax.transAxes, fontsize=5.5, va="top")


def draw_zones(ax: Any, row: AssessmentRow, *, features: Sequence[Feature], u: Units = US) -> None:
    """The zones picture in mi (US) or km (metric) east/north of the launch site, equal axes."""
    scale = _scale(u)
    answer = row.answer
    zones = answer.get("zones") or {}
    for name in ("red", "amber", "blue", "green"):
        zone = zones.get(name)
        if not isinstance(zone, dict):
            continue
        ring = zone_outline_m(zone)
        if ring is None:
            continue
        colour = ZONE_COLOURS[name]
        xy = ring / scale
        ax.fill(xy[:, 0], xy[:, 1], color=colour, alpha=ZONE_ALPHA[name], lw=0)
        ax.plot(xy[:, 0], xy[:, 1], color=colour, lw=1.6, label=f"{name} zone")
    drift = answer.get("drift") or {}
    points = np.asarray(drift.get("landing_points") or [], dtype=np.float64).reshape(-1, 2)
    if len(points):
        ax.scatter(
            points[:, 0] / scale,
            points[:, 1] / scale,
            s=1.5,
            color="#222222",
            alpha=0.35,
            lw=0,
            label=f"landing points ({len(points):,})",
            rasterized=True,
        )
    mean = drift.get("mean_landing") or {}
    if "east_m" in mean:
        ax.plot(
            mean["east_m"] / scale,
            mean["north_m"] / scale,
            "x",
            color="#d100d1",
            ms=8,
            mew=2,
            label="mean landing",
        )
    ax.plot(0, 0, "*", color="black", ms=11, label="launch site")
    seen: set[str] = set()
    distances = []
    for f in features:
        colour, marker, kind_name = FEATURE_STYLE.get(f.kind, ("#555555", "o", f.kind))
        label = None if f.kind in seen else kind_name
        seen.add(f.kind)
        xy = f.xy_m / scale
        if len(f.xy_m) == 1:
            ax.plot(xy[:, 0], xy[:, 1], marker, color=colour, ms=6, mec="white", label=label)
        else:
            ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, lw=1.4, label=label)
        finite = f.xy_m[np.isfinite(f.xy_m).all(axis=1)]
        if len(finite):
            d = np.hypot(finite[:, 0], finite[:, 1])
            distances.append((float(d.min()), f, finite[int(np.argmin(d))]))
    for _d, f, at in sorted(distances, key=lambda item: item[0])[:LABELLED_FEATURES]:
        ax.annotate(
            f.name,
            xy=(at[0] / scale, at[1] / scale),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=6.5,
            color=FEATURE_STYLE.get(f.kind, ("#555555",))[0],
            bbox={"facecolor": "white", "alpha": 0.75, "edgecolor": "none", "pad": 0.6},
        )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{u.far_unit} east of the launch site", fontsize=7)
    ax.set_ylabel(f"{u.far_unit} north of the launch site", fontsize=7)
    ax.tick_params(labelsize=6.5)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title("Zones, landing scatter and site features", fontsize=8.5)
    ax.legend(fontsize=5.8, loc="lower right", framealpha=0.85)
    _draw_north_arrow(ax)
    _draw_wind_arrows(ax, row, u)


# -- the pages -------------------------------------------------------------------------


def _table(ax: Any, head: list[str], body: list[list[str]], title: str, size: float = 6.5) -> None:
    ax.axis("off")
    ax.set_title(title, fontsize=8.5, loc="left")
    if not body:
        ax.text(0, 0.9, "none", fontsize=size, transform=ax.transAxes)
        return
    table = ax.table(cellText=body, colLabels=head, loc="upper left", cellLoc="left")
    table.auto_set_font_size(False)
    table.set_fontsize(size)
    table.scale(1, 1.05)


def _wrapped(lines: Sequence[str], width: int) -> str:
    return "\n".join(textwrap.fill(line, width) for line in lines)


def page_one(
    row: AssessmentRow,
    plan_name: str,
    features: Sequence[Feature],
    u: Units = US,
    labels: Labels = None,
) -> Figure:
    fig = Figure(figsize=A4_IN)
    answer = row.answer
    status = (answer.get("decision") or {}).get("status") or ""
    words, meaning, colour = STATUS_TEXT.get(status, ("NO DECISION", "", "#555555"))
    fig.text(0.05, 0.975, f"Data pack: {plan_name}", fontsize=13, fontweight="bold", va="top")
    fig.text(
        0.05,
        0.952,
        f"Assessment {row.id} of {utc_minutes(row.created_at)} · seed {row.seed} · "
        f"wind: {row.wind_source or 'source not given'}",
        fontsize=6.5,
        va="top",
    )
    # The decision and its reasons; the box grows with them, the picture fits below.
    reasons = findings_text(answer, u, labels) or ["No rule was triggered."]
    lines = [meaning, *reasons]
    text = _wrapped(lines, 150).split("\n")
    if len(text) > 9:
        more = "(every finding is on page 2)"
        text = [*text[:8], more]
    line_h = 0.0098
    box_h = 0.04 + len(text) * line_h
    box_bottom = 0.94 - box_h
    fig.patches.append(
        FancyBboxPatch(
            (0.05, box_bottom),
            0.9,
            box_h,
            boxstyle="round,pad=0.005",
            transform=fig.transFigure,
            facecolor=colour,
            alpha=0.12,
            edgecolor=colour,
            lw=1.5,
        )
    )
    fig.text(
        0.07,
        0.93,
        f"Model decision: {words}",
        fontsize=14,
        fontweight="bold",
        color=colour,
        va="top",
    )
    fig.text(0.07, 0.905, "\n".join(text), fontsize=6.3, va="top", linespacing=1.25)
    # The unit system of every number on the page (right of the decision's title).
    units_words = "US units (ft, mi, kt, mph)" if u.us else "metric units (m, km, m/s)"
    fig.text(0.93, 0.93, units_words, fontsize=7, ha="right", va="top", color="#333333")

    top = box_bottom - 0.03
    features_ax = fig.add_axes((0.07, 0.36, 0.55, top - 0.36))
    draw_zones(features_ax, row, features=features, u=u)

    head, body = wind_table(row, u)
    wind_ax = fig.add_axes((0.66, 0.36, 0.3, top - 0.36))
    _table(wind_ax, head, body[:22], "The day's wind", size=6)

    numbers_ax = fig.add_axes((0.05, 0.15, 0.46, 0.18))
    # The launch time as the pages write it (the stored ISO text is for the JSON twin).
    rows = [[k, utc_minutes(v) if k == "Launch time" else v] for k, v in key_numbers(row, u)]
    _table(numbers_ax, ["", ""], rows, "Key numbers", size=6.5)

    zones = answer.get("zones") or {}
    zone_rows = [
        [name, zone_size_short(zones[name], u)]
        for name in ("green", "blue", "amber", "red")
        if isinstance(zones.get(name), dict)
    ]
    zones_ax = fig.add_axes((0.54, 0.15, 0.42, 0.18))
    _table(zones_ax, ["zone", "full size"], zone_rows, "Zones (length x width)", size=6)

    # The sign-off block: filled by hand, on paper.
    fig.text(0.05, 0.115, "Sign-off", fontsize=9, fontweight="bold")
    fig.text(
        0.05,
        0.095,
        "Decision:  [  ] GO     [  ] NO GO          Time (UTC): ______________\n\n"
        "RSO name: ______________________________   Role: ________________\n\n"
        "Signature: ______________________________   Note: ________________",
        fontsize=8,
        va="top",
        family="DejaVu Sans Mono",
    )
    fig.text(
        0.05,
        0.018,
        "Page 1. The record keeps this PDF's SHA-256 with the signed "
        "decision. RSO Planner " + (row.model_version.split()[0] if row.model_version else ""),
        fontsize=5.5,
        color="#555555",
    )
    return fig


def page_details(
    row: AssessmentRow, features: Sequence[Feature] = (), u: Units = US, labels: Labels = None
) -> Figure:
    fig = Figure(figsize=A4_IN)
    answer = row.answer
    fig.text(0.05, 0.975, "Details", fontsize=12, fontweight="bold", va="top")
    limits = close_up_limits_m(row)
    if limits is not None:
        scale = _scale(u)
        ax = fig.add_axes((0.1, 0.56, 0.8, 0.38))
        draw_zones(ax, row, features=features, u=u)
        ax.set_title("Close-up of the landing area", fontsize=8.5)
        ax.set_xlim(limits[0] / scale, limits[1] / scale)
        ax.set_ylim(limits[2] / scale, limits[3] / scale)
        ax.set_aspect("equal", adjustable="box")
    lines = ["Findings:", *(findings_text(answer, u, labels) or ["none"]), ""]
    lines += ["Warnings:", *(warnings_text(answer, u, labels) or ["none"]), ""]
    zones = answer.get("zones") or {}
    lines += ["Zones:"]
    for name in ("green", "blue", "amber", "red"):
        zone = zones.get(name)
        if isinstance(zone, dict):
            inside = zone.get("fraction_of_landings_inside")
            share = (
                f", {inside * 100:.1f} % of landings inside"
                if isinstance(inside, int | float)
                else ""
            )
            meaning = u.text(str(zone.get("meaning") or ""))
            lines.append(f"{name}: {zone_size_words(zone, u)}{share}. {meaning}")
    lines += ["", "Inputs (as stored, SI):", *inputs_text(row.input)]
    lines += ["", f"Model: {row.model_version}"]
    y = 0.52 if limits is not None else 0.94
    fig.text(0.05, y, _wrapped(lines, 140), fontsize=6, va="top", family="DejaVu Sans")
    fig.text(0.05, 0.018, "Page 2", fontsize=5.5, color="#555555")
    return fig


def page_wind(row: AssessmentRow, u: Units = US) -> Figure | None:
    drift = row.answer.get("drift") or {}
    used = drift.get("wind_profile") or []
    if not used:
        return None
    alt = np.array([r["altitude_m_amsl"] for r in used], dtype=np.float64) / (FT if u.us else 1)
    speed = np.array([r["speed_ms"] for r in used], dtype=np.float64) / (KT if u.us else 1)
    heading = np.array([r["direction_deg"] for r in used], dtype=np.float64)
    fig = Figure(figsize=A4_IN)
    a1, a2 = fig.subplots(1, 2, sharey=True)
    fig.subplots_adjust(top=0.6, bottom=0.1)
    a1.plot(speed, alt, color="#1f3b73")
    a1.set_xlabel(f"wind speed ({u.wind_unit})")
    a1.set_ylabel(f"altitude ({u.height_unit} AMSL)")
    a1.set_title("Wind speed by altitude", fontsize=9)
    a2.plot(heading, alt, ".", color="#1f3b73", ms=3)
    a2.set_xlabel("wind direction (deg true, as the profile gives it)")
    a2.set_xlim(0, 360)
    a2.set_title("Wind direction by altitude", fontsize=9)
    for a in (a1, a2):
        a.grid(True, lw=0.3)
    fig.text(
        0.05, 0.975, "The wind profile the drift used", fontsize=12, fontweight="bold", va="top"
    )
    fig.text(0.05, 0.018, "Page 3", fontsize=5.5, color="#555555")
    return fig


def render_pdf(row: AssessmentRow, plan_name: str, u: Units = US, labels: Labels = None) -> bytes:
    """The data pack of a stored assessment as PDF bytes in ``u``, plan paths named by
    ``labels`` (the same bytes for the same assessment, units and program)."""
    features = site_features(row.input)
    buffer = io.BytesIO()
    metadata = {
        "Title": f"Data pack: {plan_name}",
        "Creator": "RSO Planner",
        "CreationDate": None,
        "Producer": None,
    }
    with PdfPages(buffer, metadata=metadata) as pdf:
        pages = 0
        makers: list[Callable[[int], Figure | None]] = [
            lambda _n: page_one(row, plan_name, features, u, labels),
            lambda _n: page_details(row, features, u, labels),
            lambda _n: page_wind(row, u),
            # the whole flight's tables (app/services/datapack_flight.py), when flown
            lambda n: page_flight(row.answer, u, n),
        ]
        for make in makers:
            fig = make(pages + 1)
            if fig is None:
                continue
            pdf.savefig(fig)
            pages += 1
    return buffer.getvalue()


def zones_png(row: AssessmentRow, *, dpi: int = 110, units: Units = US) -> bytes:
    """The zones picture of page 1 alone, as PNG (the HTML data pack shows it)."""
    fig = Figure(figsize=(6.0, 6.0))
    ax = fig.add_axes((0.12, 0.1, 0.84, 0.84))
    draw_zones(ax, row, features=site_features(row.input), u=units)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, metadata={"Software": None})
    return buffer.getvalue()
