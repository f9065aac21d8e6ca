"""Numbers on the pages read the same way in both systems (issue 15): one thousands
grouping for a service's metres as for its feet, and a visibility in statute miles on a US
page (as a METAR gives it), never in feet."""

from __future__ import annotations

import pytest

from app.quantities import Units

US, METRIC = Units("us"), Units("metric")


@pytest.mark.parametrize(
    ("sentence", "us", "metric"),
    [
        # A ballistic finding writes its metres ungrouped; the ft of the US page were grouped.
        ("fail: apogee 3000 m, needs 3658 m", "needs 12,000 ft", "needs 3,658 m"),
        # The page's own system keeps its decimals, grouped.
        ("a drop of 1234.5 m", "4,050.2 ft", "1,234.5 m"),
        ("climbs 12000 ft", "12,000 ft", "3,658 m"),
        # A pair keeps the chosen system's half, grouped.
        ("needs 3658 m (12000 ft)", "needs 12,000 ft", "needs 3,658 m"),
        # Small numbers are as written.
        ("east 12 m", "east 40 ft", "east 12 m"),
    ],
)
def test_one_grouping_rule_for_both_systems(sentence: str, us: str, metric: str) -> None:
    assert us in US.text(sentence)
    assert metric in METRIC.text(sentence)


@pytest.mark.parametrize(
    ("sentence", "us"),
    [
        ("visibility more than 10,000 m (P prefix)", "visibility more than 6.2 mi"),
        ("sky: cover 2/10, visibility 8,047 m, gust 5.0 m/s", "visibility 5 mi"),
        ("Visibility 10,000 m (6.2 statute miles), at least 5.", "Visibility 6.2 statute miles"),
    ],
)
def test_a_visibility_is_in_statute_miles_on_a_us_page(sentence: str, us: str) -> None:
    said = US.text(sentence)
    assert us in said and " ft" not in said
    # The metric page keeps metres; a height beside it is still in ft on the US page.
    assert "m" in METRIC.text(sentence) and "mi" not in METRIC.text(sentence).replace("miles", "")
    assert US.text("base 1,200 m AGL, visibility 9,000 m") == "base 3,937 ft AGL, visibility 5.6 mi"
