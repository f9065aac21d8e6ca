"""app.units is the one place a unit is defined: its values, and nobody else's."""

from __future__ import annotations

import re
from pathlib import Path

from app import units

ROOT = Path(__file__).resolve().parent.parent
# The defining numbers of the units, as they would be written again by hand.
LITERALS = re.compile(r"(?<![\d.])(0\.3048|0\.0254|0\.45359237|0\.44704|1852(?:\.0)?\s*/\s*3600)")


def test_the_units_are_the_exact_definitions() -> None:
    assert units.FT == 0.3048 and units.INCH == 0.0254
    assert abs(units.FT - 12 * units.INCH) < 1e-15
    assert abs(units.MPH - 5280 * units.FT / 3600) < 1e-15
    assert abs(units.KT - 1852 / 3600) < 1e-15 and abs(units.KMH * 3.6 - 1) < 1e-15
    assert units.LB == 0.45359237 and abs(units.SQ_INCH - 6.4516e-4) < 1e-18
    assert units.SPEED_TO_MS["ms"] == 1.0 and units.ALTITUDE_TO_M["ft"] == units.FT
    assert units.MASS_TO_KG == {"kg": 1.0, "lb": units.LB}


def test_no_module_template_or_benchmark_defines_a_unit_again() -> None:
    sources = [
        *sorted((ROOT / "app").glob("**/*.py")),
        *sorted((ROOT / "templates").glob("*")),
        *sorted((ROOT / "benchmarks").glob("**/*.py")),
    ]
    assert any(path.parent.name == "benchmarks" for path in sources)
    found = [
        f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
        for path in sources
        if path.name != "units.py"
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if LITERALS.search(line) and not line.lstrip().startswith("#")
    ]
    assert not found, "import it from app.units:\n" + "\n".join(found)
