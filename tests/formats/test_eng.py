"""RASP .eng parsing: the project's own fixtures (tests/fixtures/motors) and broken files."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.formats.eng import EngError, parse_eng, pick_motor

MOTORS = Path(__file__).resolve().parents[1] / "fixtures" / "motors"

# K450-TS by hand: trapezoids from the implied (0, 0) through the nine points.
K450_IMPULSE_NS = (
    0.5 * 380 * 0.02
    + 0.5 * (380 + 520) * 0.08
    + 0.5 * (520 + 500) * 0.4
    + 0.5 * (500 + 480) * 0.5
    + 0.5 * (480 + 450) * 1.0
    + 0.5 * (450 + 420) * 1.0
    + 0.5 * (420 + 300) * 0.3
    + 0.5 * (300 + 100) * 0.2
    + 0.5 * 100 * 0.1
)


def test_single_motor_file() -> None:
    [motor] = parse_eng((MOTORS / "k450.eng").read_text())
    assert motor.designation == "K450-TS"
    assert (motor.diameter_mm, motor.length_mm) == (54.0, 404.0)
    assert motor.delays == "14-10-6"
    assert (motor.propellant_kg, motor.total_kg) == (0.95, 1.55)
    assert motor.manufacturer == "RSOTest"
    assert len(motor.time_s) == 9
    assert motor.time_s[0] == 0.02 and motor.thrust_n[-1] == 0.0
    assert motor.total_impulse_ns == pytest.approx(K450_IMPULSE_NS, rel=1e-12)
    assert motor.total_impulse_ns == pytest.approx(1541.8, abs=0.05)
    assert motor.burn_time_s == 3.6
    assert motor.average_thrust_n == pytest.approx(K450_IMPULSE_NS / 3.6)
    assert motor.max_thrust_n == 520.0
    assert motor.impulse_class == "K"  # 1,280-2,560 N s
    assert motor.line == 3


def test_several_motors_comments_tabs_and_explicit_origin() -> None:
    motors = parse_eng((MOTORS / "two_motors.eng").read_text())
    assert [m.designation for m in motors] == ["H180-TS", "J300-TS"]
    h, j = motors
    # The H gives (0, 0) itself: it is kept once, not doubled, and does not end the curve.
    assert h.time_s[:2] == (0.0, 0.05) and len(h.time_s) == 6
    assert h.thrust_n[1] == 210.0  # the inline comment is not part of the number
    assert h.impulse_class == "H"
    assert j.delays == "P" and j.line == 13
    assert j.thrust_n == (320.0, 310.0, 290.0, 150.0, 0.0)
    assert j.impulse_class == "J"


def test_each_motor_text_is_an_eng_file_of_its_own() -> None:
    for motor in parse_eng((MOTORS / "two_motors.eng").read_text()):
        [again] = parse_eng(motor.text)
        assert (again.designation, again.time_s, again.thrust_n) == (
            motor.designation,
            motor.time_s,
            motor.thrust_n,
        )


def test_windows_line_ends() -> None:
    text = (MOTORS / "k450.eng").read_text().replace("\n", "\r\n")
    [motor] = parse_eng(text)
    assert motor.total_impulse_ns == pytest.approx(K450_IMPULSE_NS)


def test_curve_ends_at_the_next_header_without_a_zero() -> None:
    text = "A1-X 18 70 3 0.003 0.01 T\n0.1 5\n0.5 2\nB2-X 18 70 3 0.006 0.02 T\n0.2 8\n0.9 1\n"
    a, b = parse_eng(text)
    assert a.time_s == (0.1, 0.5) and b.time_s == (0.2, 0.9)


def test_pick_motor_by_designation() -> None:
    motors = parse_eng((MOTORS / "two_motors.eng").read_text())
    assert pick_motor(motors, "j300-ts").designation == "J300-TS"
    with pytest.raises(LookupError, match="holds 2 motors"):
        pick_motor(motors, None)
    with pytest.raises(LookupError, match="no motor 'K1'"):
        pick_motor(motors, "K1")
    assert pick_motor(motors[:1], None).designation == "H180-TS"


HEADER = "K450-TS 54 404 14 0.95 1.55 RSOTest"


@pytest.mark.parametrize(
    ("text", "line", "reason"),
    [
        ("; only a comment\n0.1 100\n0.2 0\n", 2, "missing header"),
        (f"{HEADER}\n0.1 100\n0.2 lots\n0.3 0\n", 3, "thrust_n: expected a number, got 'lots'"),
        (f"{HEADER}\nabc 100\n", 2, "header needs 7 fields"),
        (f"{HEADER}\n0.1 100\n0.2 -5\n0.3 0\n", 3, "negative thrust"),
        ("K1 54 404 14 2.0 1.5 X\n0.1 100\n0.2 0\n", 1, "heavier than the whole motor"),
        (f"{HEADER}\n", 1, "empty thrust curve"),
        (f"; c\n{HEADER}\n\n{HEADER}\n0.1 1\n0.2 0\n", 2, "empty thrust curve"),
        (f"{HEADER}\n0.1 100\n0.3 90\n0.2 50\n0.4 0\n", 4, "times must increase"),
        (f"{HEADER}\n0.1 100\n0.1 90\n0.4 0\n", 3, "times must increase"),
        (f"{HEADER}\n0.1 100\n0.2 0\n0.3 50\n", 4, "data after the end"),
        ("K1 54 404 14 0.5 1.5\n0.1 100\n", 1, "needs 7 fields"),
        ("K1 wide 404 14 0.5 1.5 X\n0.1 100\n", 1, "diameter_mm: expected a number"),
        ("K1 54 404 14 0.5 heavy X\n0.1 100\n", 1, "total_kg: expected a number"),
        (f"{HEADER}\n0.1 100 7\n", 2, "needs 2 numbers"),
        (f"{HEADER}\n-0.1 100\n", 2, "time_s: must be >= 0"),
        (f"{HEADER}\n0.1 nan\n", 2, "finite"),
        (f"{HEADER}\n0.1 0\n0.2 0\n", 3, "data after the end"),
    ],
)
def test_broken_files_name_the_line_and_why(text: str, line: int, reason: str) -> None:
    with pytest.raises(EngError) as info:
        parse_eng(text)
    assert info.value.line == line
    assert reason in info.value.reason
    assert str(info.value).startswith(f"line {line}: ")


def test_a_text_without_motors() -> None:
    with pytest.raises(EngError, match="no motor found"):
        parse_eng("; nothing here\n\n;\n")


TOKENS = st.sampled_from(
    ["K1", "54", "404", "0", "P", "0.5", "1.5", "X", "-1", "0.1", "100", "nan", "1e400", ";"]
)
LINES = st.lists(st.lists(TOKENS, min_size=0, max_size=8).map(" ".join), max_size=12)


@given(lines=LINES)
def test_any_text_parses_or_says_which_line(lines: list[str]) -> None:
    text = "\n".join(lines)
    try:
        motors = parse_eng(text)
    except EngError as exc:
        assert 0 <= exc.line <= len(lines) and exc.reason
        return
    for motor in motors:
        assert motor.total_impulse_ns > 0 and motor.burn_time_s > 0
        assert all(b > a for a, b in zip(motor.time_s, motor.time_s[1:], strict=False))
        assert motor.propellant_kg <= motor.total_kg
