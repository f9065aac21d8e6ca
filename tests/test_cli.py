"""The command line: rsoplan drift (JSON and --summary), example, and bad plans (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from app.cli import main
from app.examples import example_plan
from app.schemas.plan import Plan
from app.services import drift


def _write(tmp_path: Path, data: Any) -> str:
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return str(path)


def test_example_prints_a_valid_plan(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["example"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data == example_plan()
    Plan.model_validate(data)


def test_drift_prints_the_same_answer_as_the_service(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["drift", _write(tmp_path, example_plan())]) == 0
    printed = json.loads(capsys.readouterr().out)
    expected = drift.run(Plan.model_validate(example_plan())).model_dump(mode="json")
    assert printed == expected


def test_drift_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["drift", "example", "--summary"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Drift: 200 samples, seed 1")
    assert "Mean landing (Monte Carlo)" in out and "Warning: site + apogee" in out


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda p: p["rocket"].update(dry_mass_kg=0), "rocket.dry_mass_kg"),
        (lambda p: p["wind"]["levels"][0].update(direction_deg=400), "wind.levels.0.direction_deg"),
        (lambda p: p["simulation"].update(layer_m=1.0), "simulation.layer_m"),
        (lambda p: p["wind"].update(speed_unit="furlongs"), "wind.speed_unit"),
        (lambda p: p.pop("wind"), "wind"),
    ],
)
def test_bad_plan_exits_2_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], edit: Any, field: str
) -> None:
    plan = example_plan()
    edit(plan)
    assert main(["drift", _write(tmp_path, plan)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert f"error: {field}: " in captured.err


def test_nan_in_a_plan_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = json.dumps(example_plan()).replace('"dry_mass_kg": 8.0', '"dry_mass_kg": NaN')
    assert main(["drift", _write(tmp_path, text)]) == 2
    assert "error: rocket.dry_mass_kg: " in capsys.readouterr().err


def test_the_cli_allows_more_samples_than_the_api(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = example_plan()
    plan["simulation"].update(samples=250_000, layer_m=304.8)
    assert main(["drift", _write(tmp_path, plan), "--summary"]) == 0
    assert "250000 samples" in capsys.readouterr().out


def test_installed_entry_point_runs(tmp_path: Path) -> None:
    """``python -m app.cli`` in a fresh process: the same exit codes a shell sees."""
    ok = subprocess.run(
        [sys.executable, "-m", "app.cli", "drift", "example", "--summary"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0, ok.stderr
    assert "Mean landing" in ok.stdout
    plan = example_plan()
    plan["rocket"]["main"] = {}
    bad = subprocess.run(
        [sys.executable, "-m", "app.cli", "drift", _write(tmp_path, plan)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 2
    assert "error: rocket.main: " in bad.stderr
