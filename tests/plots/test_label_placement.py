"""The feature labels of the zones plot and its close-up are placed clear of each other,
of the north arrow and of the wind column, at the plot sizes of a 412 px phone and a
1366 px laptop, on a site with features spread out and on a crowded one (10 houses within
300 m of the pad); a label with no room is left out, never drawn over another."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app import plots
from app.examples import example_plan
from app.plots.labels import PLOT_SIDES_PX, Box, View, apart, overlapping, place, text_px
from app.schemas.assess import AssessAnswer
from app.schemas.plan import Plan
from app.services import assess as assess_service
from app.web.unitsys import Units
from tests.plots.label_boxes import annotation_boxes, inside_plot, label_overlaps

# The zones plot area's side (px) on the results page at a 412x915 phone and a 1366x768
# laptop (measured in chromium by tests/browser/test_label_boxes_browser.py).
SIDES = {"412": 300.0, "1366": 538.0}


@pytest.fixture(scope="module")
def answer() -> AssessAnswer:
    return assess_service.run(Plan.model_validate(example_plan()))


def _house(name: str, east: float, north: float) -> plots.FeatureLocal:
    return plots.FeatureLocal(kind="dwelling", name=name, xy=np.array([[east, north]]))


def crowded() -> list[plots.FeatureLocal]:
    """Ten houses within 300 m of the pad (a spiral out from 40 m), a road and a parcel."""
    houses = [
        _house(
            f"House {k}",
            (40.0 + 26.0 * k) * math.sin(math.radians(67.0 * k)),
            (40.0 + 26.0 * k) * math.cos(math.radians(67.0 * k)),
        )
        for k in range(10)
    ]
    road = plots.FeatureLocal(
        kind="road", name="Lane", xy=np.array([[-3000.0, 180.0], [3000.0, 180.0]])
    )
    parcel = plots.FeatureLocal(
        kind="parcel",
        name="Launch field",
        xy=np.array([[-150.0, -150.0], [150.0, -150.0], [150.0, 150.0], [-150, 150], [-150, -150]]),
    )
    return [*houses, road, parcel]


def spread() -> list[plots.FeatureLocal]:
    """The browser tests' example site: seven houses 400 m apart, a road and a parcel."""
    houses = [_house(f"House {k}", -400.0 * k, 300.0 * (k % 3) - 300.0) for k in range(1, 8)]
    road = plots.FeatureLocal(
        kind="road", name="B4060", xy=np.array([[-4000.0, 1200.0], [3000.0, 1200.0]])
    )
    ring = [[-2500, -2000], [-500, -2000], [-500, -300], [-2500, -300], [-2500, -2000]]
    parcel = plots.FeatureLocal(kind="parcel", name="Top Field", xy=np.array(ring, dtype=float))
    return [*houses, road, parcel]


def _figures(answer: AssessAnswer, features: list[plots.FeatureLocal], system: str) -> Any:
    units = Units(system)  # type: ignore[arg-type]
    zones = plots.zones_figure(answer, features_local=features, units=units)
    return zones, plots.landing_close_up(zones, answer, features_local=features, units=units)


def _labels(fig: dict[str, Any]) -> list[dict[str, Any]]:
    return [a for a in fig["layout"]["annotations"] if a["name"] == "feature-label"]


@pytest.mark.parametrize("site", [spread, crowded])
@pytest.mark.parametrize("system", ["us", "metric"])
@pytest.mark.parametrize("width", sorted(SIDES))
def test_no_label_overlaps_another_or_an_arrow(
    answer: AssessAnswer, site: Any, system: str, width: str
) -> None:
    side = SIDES[width]
    assert PLOT_SIDES_PX[0] <= side <= PLOT_SIDES_PX[1]
    for fig in _figures(answer, site(), system):
        assert label_overlaps(fig, side) == []
        assert inside_plot(fig, side) == []
        # some labels found room: on the crowded site most via leader lines
        assert len(_labels(fig)) >= 3


def test_the_crowded_site_keeps_its_labels_apart_by_leader_lines(answer: AssessAnswer) -> None:
    zones, _close = _figures(answer, crowded(), "us")
    labels = _labels(zones)
    # the ten houses are within 300 m: 3 px of a 30 km wide plot; only leaders part them
    assert 3 <= len(labels) <= 6
    assert sum(bool(a.get("showarrow")) for a in labels) >= len(labels) - 1
    # each label still names the point it is joined to: the arrow's head is the point
    names = {f["name"]: f["xy"][0] for f in crowded()}
    for label in labels:
        if label["text"] in names and label["text"].startswith("House"):
            east, north = names[label["text"]] / 1609.344
            assert (label["x"], label["y"]) == pytest.approx((east, north), abs=1e-4)


def test_the_wind_column_and_the_north_arrow_are_clear_of_each_other(
    answer: AssessAnswer,
) -> None:
    zones, _close = _figures(answer, [], "us")
    for side in SIDES.values():
        boxes = annotation_boxes(zones, side)
        north = [b for n, b in boxes if n.startswith("north-arrow")]
        wind = [b for n, b in boxes if n.startswith("wind")]
        assert len(north) == 2 and len(wind) >= 4  # "N" and its arrow; the column
        assert [p for p in overlapping([*north, *wind]) if p[0] < len(north) <= p[1]] == []
        # the wind column stays in the plot area's top left, above its middle at 412 px
        assert all(w[0] >= 0 and w[3] <= side and w[2] > side / 2 - 20 for w in wind)


def test_boxes_apart_at_both_ends_of_the_range_are_apart_between() -> None:
    # a label 10 px right of a point and a marker 30 m to its right: apart at both ends
    a = Box((0.0, 0.0, 0.0, 0.0), (10.0, 50.0, -8.0, 8.0))
    b = Box((30.0, 30.0, 0.0, 0.0), (-4.0, 4.0, -4.0, 4.0))
    scales = (0.1, 0.5)
    assert apart(a, b, scales)
    for s in np.linspace(0.1, 0.5, 41):
        ea, eb = a.edges(float(s)), b.edges(float(s))
        assert ea[1] <= eb[0]
    # at 1 m/px the label (10..50 m) covers the marker (26..34 m): not apart over (0.1, 1)
    assert not apart(a, b, (0.1, 1.0))


def test_a_label_with_no_room_is_left_out() -> None:
    # a strip 125 x 24 px: a 73 px label fits beside the point on its right, and a second
    # one on the same point has nowhere to go (left of it is too short, above and below
    # too low)
    view = View((0.0, 125.0, 0.0, 24.0), (1.0, 1.0))
    size = text_px("Farmhouse", 12)
    assert 60 < size[0] < 75
    first, second = place([(40.0, 12.0), (40.0, 12.0)], [size, size], view)
    assert first is not None and not first.leader and first.dx_px > 0
    assert second is None


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    st.lists(
        st.tuples(st.floats(-3000.0, 3000.0), st.floats(-3000.0, 3000.0)),
        min_size=1,
        max_size=12,
    ),
    st.sampled_from([280.0, 300.0, 420.0, 538.0, 1000.0]),
)
def test_no_overlap_on_any_site_at_any_size_in_the_range(
    answer: AssessAnswer, where: list[tuple[float, float]], side: float
) -> None:
    houses = [_house(f"House number {k}", e, n) for k, (e, n) in enumerate(where)]
    for fig in _figures(answer, houses, "us"):
        assert label_overlaps(fig, side) == []
        assert inside_plot(fig, side) == []
