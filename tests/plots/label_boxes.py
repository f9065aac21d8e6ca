"""The boxes (px, y up, from the plot area's bottom left corner) a zones figure's
annotations take when plotly draws its plot area ``side`` px square: worked out from the
figure's JSON alone (anchors, shifts, arrows, the text size estimate of app.plots.labels),
so a test can check a placement without a browser. The browser tests check the same on
what chromium really draws."""

from __future__ import annotations

from typing import Any

from app.plots.labels import overlapping, text_px

Box = tuple[float, float, float, float]  # left, right, bottom, top


def _text_size(note: dict[str, Any]) -> tuple[float, float]:
    font = float(note.get("font", {}).get("size", 14))
    lines = str(note.get("text", "")).split("<br>")
    widths = [text_px(line, font)[0] for line in lines]
    height = text_px("x", font)[1] + (len(lines) - 1) * 1.3 * font
    return max(widths), height


def _anchored(cx: float, cy: float, w: float, h: float, note: dict[str, Any]) -> Box:
    """The text box of an annotation with no arrow, from its anchor point (px)."""
    xa, ya = note.get("xanchor", "center"), note.get("yanchor", "middle")
    left = cx - w / 2 if xa in ("center", "auto") else cx if xa == "left" else cx - w
    bottom = cy - h / 2 if ya in ("middle", "auto") else cy - h if ya == "top" else cy
    return left, left + w, bottom, bottom + h


def annotation_boxes(fig: dict[str, Any], side: float) -> list[tuple[str, Box]]:
    """(name, box) of every annotation's text box, and of every arrow's line (name
    ``<name> arrow``), feature labels' leader lines left out (they touch their own point)."""
    layout = fig["layout"]
    x0, x1 = layout["xaxis"]["range"]
    y0, y1 = layout["yaxis"]["range"]
    span = max(x1 - x0, y1 - y0)
    out: list[tuple[str, Box]] = []
    for note in layout.get("annotations", []):
        if note["xref"] == "paper":
            hx = float(note["x"]) * side
        else:
            hx = (float(note["x"]) - x0) / span * side
        if note["yref"] == "paper":
            hy = float(note["y"]) * side
        else:
            hy = (float(note["y"]) - y0) / span * side
        hx += float(note.get("xshift", 0))
        hy += float(note.get("yshift", 0))
        w, h = _text_size(note)
        name = note["name"]
        if note.get("showarrow"):
            tx, ty = hx + float(note["ax"]), hy - float(note["ay"])
            if note.get("text"):
                out.append((name, (tx - w / 2, tx + w / 2, ty - h / 2, ty + h / 2)))
            if name != "feature-label":
                pad = 4.0  # the arrow's head and width
                out.append(
                    (
                        f"{name} arrow",
                        (
                            min(hx, tx) - pad,
                            max(hx, tx) + pad,
                            min(hy, ty) - pad,
                            max(hy, ty) + pad,
                        ),
                    )
                )
        else:
            out.append((name, _anchored(hx, hy, w, h, note)))
    return out


def label_overlaps(fig: dict[str, Any], side: float) -> list[tuple[str, str]]:
    """The pairs of boxes that overlap where one is a feature label, by their names."""
    boxes = annotation_boxes(fig, side)
    pairs = overlapping([b for _, b in boxes])
    return [
        (boxes[i][0], boxes[j][0])
        for i, j in pairs
        if "feature-label" in (boxes[i][0], boxes[j][0])
    ]


def inside_plot(fig: dict[str, Any], side: float) -> list[Box]:
    """The feature labels' boxes that reach out of the plot area."""
    return [
        b
        for name, b in annotation_boxes(fig, side)
        if name == "feature-label" and (b[0] < 0 or b[1] > side or b[2] < 0 or b[3] > side)
    ]
