"""The offline-map page's margin typed in the page's unit (issue 15): 3,281 ft on a US
page is the same area as 1,000 m, a bad margin is named in the unit typed."""

from __future__ import annotations

import re
from collections.abc import Callable

from fastapi.testclient import TestClient

from app.config import Settings
from app.main import create_app
from tests.conftest import with_csrf
from tests.launchday.test_tiles_prepare import _saved_assessment
from tests.launchday.tile_server import tile_server

COUNT = re.compile(r'<strong id="tiles-count">([\d,]+) tiles</strong>')


def test_the_margin_is_read_in_the_page_unit(make_settings: Callable[..., Settings]) -> None:
    with tile_server() as server:
        settings = make_settings(tile_url=server.url, tile_rate=50.0)
        with TestClient(create_app(settings)) as raw:
            client = with_csrf(raw)
            plan_id, _ = _saved_assessment(client)
            page = client.get(f"/tiles/prepare?plan={plan_id}&maxzoom=12").text
            # A US page (the default): the margin's field in ft, the default 1,000 m in ft.
            assert 'name="length_unit" value="ft"' in page
            assert "Margin around the zones (ft)" in page
            assert 'name="margin" value="3281"' in page

            def count(query: str) -> str:
                found = COUNT.search(client.get(f"/tiles/prepare?plan={plan_id}&{query}").text)
                assert found, query
                return found.group(1)

            # 25,000 ft is 7,620 m exactly: the same area, the same tiles.
            in_ft = count("maxzoom=12&margin=25,000&length_unit=ft")
            assert in_ft == count("maxzoom=12&margin_m=7620")
            assert in_ft != count("maxzoom=12&margin=25000&length_unit=m")

            r = client.post(
                "/tiles/prepare",
                data={"plan": plan_id, "maxzoom": "9", "margin": "-5", "length_unit": "ft"},
            )
            assert r.status_code == 422
            assert 'data-field="margin"' in r.text and "between 0 and 328,084 ft" in r.text
            field = r.text.split('id="tiles-margin"', 1)[1].split(">", 1)[0]
            assert 'aria-invalid="true"' in field and 'value="-5"' in field
