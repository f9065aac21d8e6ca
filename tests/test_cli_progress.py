"""The one progress bar of the long commands (``rsoplan season``, ``rsoplan tiles prepare``):
app/cli/common.progress_bar draws what each command drew before on stderr."""

from __future__ import annotations

import pytest

from app.cli.common import progress_bar


def test_the_season_bar_counts_hours(capsys: pytest.CaptureFixture[str]) -> None:
    draw = progress_bar("hours")
    draw(4380, 8760, 61.4)
    draw(8760, 8760, None)
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err == (
        "\r[" + "#" * 15 + "." * 15 + "] 4380/8760 hours, 61 s left"
        "\r[" + "#" * 30 + "] 8760/8760 hours"
    )


def test_the_tiles_bar_groups_thousands(capsys: pytest.CaptureFixture[str]) -> None:
    progress_bar("tiles", ",")(1234, 5678, 0.0)
    assert capsys.readouterr().err == "\r[" + "#" * 6 + "." * 24 + "] 1,234/5,678 tiles, 0 s left"


def test_nothing_to_do_is_a_full_bar(capsys: pytest.CaptureFixture[str]) -> None:
    progress_bar("tiles", ",")(0, 0, None)
    assert capsys.readouterr().err == "\r[" + "#" * 30 + "] 0/0 tiles"
