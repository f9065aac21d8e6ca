"""KML for Google Earth: parsed back by an XML parser; colours, folders, rings, escaping."""

from __future__ import annotations

from xml.etree import ElementTree as ET

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

from app.formats.geojson import MapShape
from app.formats.kml import kml_colour, zones_kml

NS = {"k": "http://www.opengis.net/kml/2.2"}


def _doc(title: str = "Site") -> ET.Element:
    square = shapely.Polygon([(0, 0), (0, 0.01), (0.01, 0.01), (0.01, 0)])  # clockwise
    zones = [MapShape(n, square.buffer(i * 0.001)) for i, n in enumerate(("green", "blue"))]
    points = [MapShape("Launch site <A&B>", Point(0.001, 0.002), {"description": "x < y"})]
    text = zones_kml(
        title=title, zones=zones, points=points, landing_points=np.array([[0.0, 0.0], [1, 1]])
    )
    return ET.fromstring(text.encode("utf-8"))


def test_aabbggrr() -> None:
    assert kml_colour("ffbf00", "ff") == "ff00bfff"  # amber: red ff, green bf, blue 00
    assert kml_colour("0050ff", "40") == "40ff5000"


@pytest.mark.parametrize("zone, dominant", [("green", "g"), ("blue", "b"), ("red", "r")])
def test_zone_colours_match_their_names(zone: str, dominant: str) -> None:
    root = _doc()
    colour = root.find(f".//k:Style[@id='zone-{zone}']/k:PolyStyle/k:color", NS)
    assert colour is not None and colour.text is not None
    a, b, g, r = (int(colour.text[i : i + 2], 16) for i in range(0, 8, 2))
    channels = {"r": r, "g": g, "b": b}
    assert channels[dominant] == max(channels.values()) and channels[dominant] >= 0xA0
    assert 0 < a < 255  # the fill lets the map show through


def test_amber_is_red_and_green_without_blue() -> None:
    colour = _doc().find(".//k:Style[@id='zone-amber']/k:LineStyle/k:color", NS)
    assert colour is not None and colour.text is not None
    _a, b, g, r = (int(colour.text[i : i + 2], 16) for i in range(0, 8, 2))
    assert r == 0xFF and 0x80 < g < 0xFF and b < 0x40


def test_one_folder_per_zone_with_ccw_closed_rings() -> None:
    root = _doc()
    folders = root.findall("k:Document/k:Folder", NS)
    names = [f.findtext("k:name", namespaces=NS) for f in folders]
    assert names[:2] == ["green zone", "blue zone"]
    for folder in folders[:2]:
        text = folder.findtext(".//k:outerBoundaryIs/k:LinearRing/k:coordinates", namespaces=NS)
        assert text is not None
        coords = [tuple(map(float, c.split(","))) for c in text.split()]
        assert coords[0] == coords[-1]
        assert shapely.LinearRing(coords).is_ccw
        style = folder.findtext(".//k:styleUrl", namespaces=NS)
        assert style == f"#zone-{folder.findtext('k:name', namespaces=NS).split()[0]}"  # type: ignore[union-attr]


def test_names_are_escaped_and_come_back_intact() -> None:
    title = "<script>alert(1)</script>"
    square = shapely.Polygon([(0, 0), (0, 0.01), (0.01, 0.01)])
    text = zones_kml(title=title, zones=[MapShape("red", square)], points=[])
    assert "<script>" not in text and "&lt;script&gt;" in text
    root = ET.fromstring(text.encode())
    assert root.findtext("k:Document/k:name", namespaces=NS) == title
    mark = _doc().find(".//k:Folder[k:name='Launch site and mean landing point']/k:Placemark", NS)
    assert mark is not None
    assert mark.findtext("k:name", namespaces=NS) == "Launch site <A&B>"
    assert mark.findtext("k:description", namespaces=NS) == "x < y"
    assert mark.findtext("k:Point/k:coordinates", namespaces=NS) == "0.0010000,0.0020000"


def test_landing_scatter_folder() -> None:
    folder = _doc().findall("k:Document/k:Folder", NS)[-1]
    assert folder.findtext("k:name", namespaces=NS) == "Landing points (2 samples)"
    assert len(folder.findall(".//k:Point", NS)) == 2
