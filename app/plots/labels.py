"""Where the feature labels go: a small deterministic placement in data space.

A label is a box of text whose size is fixed in pixels, written on a plot whose data units
per pixel (``s``) the server does not know: the same figure is drawn 300 px wide on a phone
and 550 px on a laptop. Every box here is therefore *linear in s*: each edge is a data
position plus a pixel offset times ``s`` (:class:`Box`). Two such boxes that are apart along
the same axis at the smallest and at the largest ``s`` of a range are apart along that axis
at every ``s`` between (a linear function positive at both ends of an interval is positive
inside it), so a placement checked at the two ends of :data:`PLOT_SIDES_PX` holds at every
plot size between.

Labels are placed nearest feature first: each tries the eight places touching its point
(no line), then places further out joined to the point by a leader line, and takes the
first whose box stays inside the view and clear of every box already placed, of the
obstacles (the north and wind arrows at the plot's corners, the launch site and other
markers) and of the leader lines already drawn. A label with no room is left out: its
feature still names itself on hover.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

# The plot area's side in px over which a placement must hold: a 412 px phone draws the
# zones plot about 300 px square, a 1366x768 laptop about 540 px (results.js keeps the plot
# area square, at most 70 % of the window's height); 1,000 px covers a large screen.
PLOT_SIDES_PX = (280.0, 1000.0)
# Text size estimate: the widths of the pages' sans-serif (DejaVu Sans, Roboto, Segoe UI)
# in em, by kind of character, a little wide so the estimate errs on the safe side.
NARROW = set("il.,:;'|!I()[]j ft")
WIDE = set("MWmw@%")
LINE_HEIGHT_EM = 1.3
# Leader lines: the distances (px, from the point to the nearest edge of the box) and the
# directions (degrees anticlockwise from east) tried, nearest and up-right first.
LEADER_PX = (18.0, 30.0, 46.0, 66.0, 92.0, 124.0)
LEADER_ANGLES = (
    *(45.0, 135.0, 315.0, 225.0, 90.0, 270.0, 0.0, 180.0),
    *(22.5, 67.5, 112.5, 157.5, 202.5, 247.5, 292.5, 337.5),
)


@dataclass(frozen=True)
class Box:
    """A rectangle whose edges move with ``s`` (data units per pixel): edge = at + px * s,
    edges in the order (left, right, bottom, top) in data units, y up."""

    at: tuple[float, float, float, float]
    px: tuple[float, float, float, float]

    def edges(self, s: float) -> tuple[float, float, float, float]:
        a, p = self.at, self.px
        return (a[0] + p[0] * s, a[1] + p[1] * s, a[2] + p[2] * s, a[3] + p[3] * s)


def point_box(x: float, y: float, half_px: float) -> Box:
    """A marker: a square of ``2 * half_px`` pixels around a data point."""
    return Box((x, x, y, y), (-half_px, half_px, -half_px, half_px))


def corner_box(
    x: float, y: float, left_px: float, right_px: float, bottom_px: float, top_px: float
) -> Box:
    """Something drawn at a fixed pixel offset from a corner of the view (an arrow)."""
    return Box((x, x, y, y), (left_px, right_px, bottom_px, top_px))


def text_px(text: str, font_px: float, pad_px: float = 2.0) -> tuple[float, float]:
    """(width, height) in px of a one-line text box: an estimate from the kinds of its
    characters (narrow, wide, capitals and digits, the rest) and the font size, plus the
    box's padding each side."""
    em = 0.0
    for ch in text:
        if ch in NARROW:
            em += 0.34
        elif ch in WIDE:
            em += 0.86
        elif ch.isupper() or ch.isdigit():
            em += 0.68
        else:
            em += 0.6
    return em * font_px + 2 * pad_px, LINE_HEIGHT_EM * font_px + 2 * pad_px


@dataclass(frozen=True)
class View:
    """What the labels are placed in: the data extent drawn (left, right, bottom, top), the
    data units per pixel at the plot's largest and smallest size, and what they must not
    cover."""

    extent: tuple[float, float, float, float]
    scales: tuple[float, float]
    obstacles: tuple[Box, ...] = ()

    @classmethod
    def square(
        cls,
        extent: tuple[float, float, float, float],
        obstacles: Sequence[Box] = (),
        sides_px: tuple[float, float] = PLOT_SIDES_PX,
    ) -> View:
        """A view of equal axes drawn in a square plot area of ``sides_px``."""
        span = max(extent[1] - extent[0], extent[3] - extent[2])
        return cls(extent, (span / sides_px[1], span / sides_px[0]), tuple(obstacles))


@dataclass(frozen=True)
class Placed:
    """A label's place: its point (data), its box's centre from the point (px, y up), its
    size (px) and whether a leader line joins them."""

    x: float
    y: float
    dx_px: float
    dy_px: float
    width_px: float
    height_px: float
    leader: bool

    def box(self) -> Box:
        w, h = self.width_px / 2, self.height_px / 2
        return Box(
            (self.x, self.x, self.y, self.y),
            (self.dx_px - w, self.dx_px + w, self.dy_px - h, self.dy_px + h),
        )


def apart(a: Box, b: Box, scales: Sequence[float]) -> bool:
    """Whether two boxes are apart at every ``s`` of the range ``scales`` spans (apart
    along one axis at both ends: see the module's note)."""
    ea, eb = [a.edges(s) for s in scales], [b.edges(s) for s in scales]
    pairs = list(zip(ea, eb, strict=True))
    return (
        all(p[1] <= q[0] for p, q in pairs)
        or all(q[1] <= p[0] for p, q in pairs)
        or all(p[3] <= q[2] for p, q in pairs)
        or all(q[3] <= p[2] for p, q in pairs)
    )


def inside(box: Box, extent: tuple[float, float, float, float], scales: Sequence[float]) -> bool:
    for s in scales:
        left, right, bottom, top = box.edges(s)
        if left < extent[0] or right > extent[1] or bottom < extent[2] or top > extent[3]:
            return False
    return True


def _segment(placed: Placed, s: float) -> tuple[float, float, float, float]:
    """A leader line at ``s``: from the point to the box's centre (data units)."""
    return placed.x, placed.y, placed.x + placed.dx_px * s, placed.y + placed.dy_px * s


def _crosses_box(seg: tuple[float, float, float, float], e: Sequence[float]) -> bool:
    """Whether a segment passes through a box (Liang-Barsky clipping)."""
    x0, y0, x1, y1 = seg
    dx, dy = x1 - x0, y1 - y0
    lo, hi = 0.0, 1.0
    for p, q in ((-dx, x0 - e[0]), (dx, e[1] - x0), (-dy, y0 - e[2]), (dy, e[3] - y0)):
        if p == 0:
            if q < 0:
                return False
            continue
        t = q / p
        if p < 0:
            lo = max(lo, t)
        else:
            hi = min(hi, t)
        if lo > hi:
            return False
    return True


def _segments_cross(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    def side(px: float, py: float, qx: float, qy: float, rx: float, ry: float) -> float:
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)

    d1 = side(b[0], b[1], b[2], b[3], a[0], a[1])
    d2 = side(b[0], b[1], b[2], b[3], a[2], a[3])
    d3 = side(a[0], a[1], a[2], a[3], b[0], b[1])
    d4 = side(a[0], a[1], a[2], a[3], b[2], b[3])
    return (d1 * d2 < 0) and (d3 * d4 < 0)


def candidates(
    x: float, y: float, width_px: float, height_px: float, gap_px: float
) -> list[Placed]:
    """The places tried for one label, in order: touching the point (up right first), then
    along leader lines further out."""
    w, h, g = width_px / 2, height_px / 2, gap_px
    touching = [
        (g + w, g + h),
        (-g - w, g + h),
        (g + w, -g - h),
        (-g - w, -g - h),
        (g + w, 0.0),
        (-g - w, 0.0),
        (0.0, g + h),
        (0.0, -g - h),
    ]
    out = [Placed(x, y, dx, dy, width_px, height_px, False) for dx, dy in touching]
    for distance in LEADER_PX:
        for angle in LEADER_ANGLES:
            c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
            # The box's centre so that its nearest edge is ``distance`` from the point.
            reach = min(
                (w / abs(c)) if abs(c) > 1e-9 else math.inf,
                (h / abs(s)) if abs(s) > 1e-9 else math.inf,
            )
            r = distance + reach
            out.append(Placed(x, y, round(r * c, 1), round(r * s, 1), width_px, height_px, True))
    return out


def place(
    points: Sequence[tuple[float, float]],
    sizes_px: Sequence[tuple[float, float]],
    view: View,
    *,
    gap_px: float = 7.0,
    tries: int = 4,
) -> list[Placed | None]:
    """A place for each label, or None where there is no room; ``points`` in data units,
    ``sizes_px`` each label's (width, height). The labels are placed one by one in the
    order given (most important first); when some find no room, again with those first
    (``tries`` orders at most), and the order that places the most is kept."""
    order = list(range(len(points)))
    best: list[Placed | None] = [None] * len(points)
    for _ in range(max(tries, 1)):
        found = _place_in_order(
            [points[i] for i in order], [sizes_px[i] for i in order], view, gap_px
        )
        result: list[Placed | None] = [None] * len(points)
        for i, spot in zip(order, found, strict=True):
            result[i] = spot
        if sum(r is not None for r in result) > sum(b is not None for b in best):
            best = result
        dropped = [i for i, spot in zip(order, found, strict=True) if spot is None]
        if not dropped:
            break
        order = dropped + [i for i in order if i not in dropped]
    return best


def _place_in_order(
    points: Sequence[tuple[float, float]],
    sizes_px: Sequence[tuple[float, float]],
    view: View,
    gap_px: float,
) -> list[Placed | None]:
    scales = view.scales
    placed: list[Placed] = []
    out: list[Placed | None] = []
    for (x, y), (width, height) in zip(points, sizes_px, strict=True):
        chosen = None
        for option in candidates(x, y, width, height, gap_px):
            box = option.box()
            if not inside(box, view.extent, scales):
                continue
            if not all(apart(box, other, scales) for other in view.obstacles):
                continue
            if not all(apart(box, other.box(), scales) for other in placed):
                continue
            if not _leader_clear(option, placed, scales):
                continue
            chosen = option
            break
        out.append(chosen)
        if chosen is not None:
            placed.append(chosen)
    return out


def _leader_clear(option: Placed, placed: Sequence[Placed], scales: Sequence[float]) -> bool:
    """A new label's leader line crosses no box or leader already placed, nor does any
    leader already drawn cross the new box."""
    for s in scales:
        box = option.box().edges(s)
        mine = _segment(option, s) if option.leader else None
        for other in placed:
            theirs = _segment(other, s) if other.leader else None
            if mine is not None and _crosses_box(mine, other.box().edges(s)):
                return False
            if theirs is not None and _crosses_box(theirs, box):
                return False
            if mine is not None and theirs is not None and _segments_cross(mine, theirs):
                return False
    return True


def overlapping(boxes: Sequence[tuple[float, float, float, float]]) -> list[tuple[int, int]]:
    """The pairs of boxes (left, right, bottom, top) that overlap (by more than touching)."""
    pairs = []
    for i, a in enumerate(boxes):
        for j in range(i + 1, len(boxes)):
            b = boxes[j]
            if a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]:
                pairs.append((i, j))
    return pairs
