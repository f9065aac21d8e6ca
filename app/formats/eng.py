"""RASP .eng thrust curves: one or more motors in one text.

The format (RASP, as thrustcurve.org and the simulators ship it)::

    ; comment lines start with a semicolon (text after one on any line is a comment)
    K400-GR 54 404 14-13-12-11-10 0.969 1.5513 CTI
       0.014 359.164
       ...
       4.017 0.0

A header line holds seven fields: name, diameter (mm), length (mm), delays (``-``
separated seconds, ``0`` or ``P`` for plugged), propellant mass (kg), total motor mass
(kg) and manufacturer. The data lines that follow are ``time_s thrust_n`` pairs with
times increasing; the curve starts from (0, 0) implied and ends at the first point with
zero thrust after time 0, or at the next header, or at the end of the text.

A text that is not such a file raises :class:`EngError`, naming the line (1-based) and
the reason, so the user can fix the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

HEADER_FIELDS = ("name", "diameter_mm", "length_mm", "delays", "propellant_kg", "total_kg")


class EngError(ValueError):
    """The text is not a valid RASP .eng file; ``line`` is 1-based (0: the whole text)."""

    def __init__(self, line: int, reason: str) -> None:
        self.line = line
        self.reason = reason
        super().__init__(f"line {line}: {reason}" if line else reason)


@dataclass(frozen=True)
class EngMotor:
    """One motor of a .eng file, in the file's units (mm, kg, s, N)."""

    designation: str
    diameter_mm: float
    length_mm: float
    delays: str
    propellant_kg: float
    total_kg: float
    manufacturer: str
    time_s: tuple[float, ...]
    thrust_n: tuple[float, ...]
    text: str  # the motor's own lines (header to last point), a valid .eng text itself
    line: int  # the header's line number in the source text

    @property
    def total_impulse_ns(self) -> float:
        """Trapezoid rule over the curve, from the implied (0, 0)."""
        times, thrusts = self.points_from_zero()
        return sum(
            0.5 * (f0 + f1) * (t1 - t0)
            for t0, t1, f0, f1 in zip(times, times[1:], thrusts, thrusts[1:], strict=False)
        )

    @property
    def burn_time_s(self) -> float:
        return self.time_s[-1]

    @property
    def average_thrust_n(self) -> float:
        return self.total_impulse_ns / self.burn_time_s

    @property
    def max_thrust_n(self) -> float:
        return max(self.thrust_n)

    @property
    def impulse_class(self) -> str:
        """The NAR letter: A is 1.26-2.5 N s, each letter doubles (1/2A and below as such)."""
        impulse = self.total_impulse_ns
        if impulse <= 0.625:
            return "1/4A" if impulse > 0.3125 else "1/8A"
        if impulse <= 1.25:
            return "1/2A"
        index = math.ceil(math.log2(impulse / 1.25) - 1e-12)
        return chr(ord("A") + index - 1) if index <= 26 else "beyond Z"

    def points_from_zero(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The curve with the implied (0, 0) first point added when the file leaves it out."""
        if self.time_s[0] == 0.0:
            return self.time_s, self.thrust_n
        return (0.0, *self.time_s), (0.0, *self.thrust_n)


def _strip_comment(line: str) -> str:
    return line.split(";", 1)[0].strip()


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _number(token: str, what: str, line: int) -> float:
    try:
        value = float(token)
    except ValueError:
        raise EngError(line, f"{what}: expected a number, got {token!r}") from None
    if not math.isfinite(value):
        raise EngError(line, f"{what}: expected a finite number, got {token!r}")
    return value


@dataclass
class _Draft:
    header: list[str]
    line: int
    times: list[float]
    thrusts: list[float]
    last_line: int
    ended: bool = False


def _parse_header(tokens: list[str], line: int) -> _Draft:
    if len(tokens) < 7:
        raise EngError(
            line,
            f"a motor header needs 7 fields (name diameter_mm length_mm delays propellant_kg "
            f"total_kg manufacturer), got {len(tokens)}",
        )
    for token, name in zip(tokens[1:3], HEADER_FIELDS[1:3], strict=True):
        if _number(token, name, line) <= 0:
            raise EngError(line, f"{name}: must be > 0, got {token}")
    propellant = _number(tokens[4], "propellant_kg", line)
    total = _number(tokens[5], "total_kg", line)
    if propellant < 0:
        raise EngError(line, f"propellant_kg: must be >= 0, got {tokens[4]}")
    if total <= 0:
        raise EngError(line, f"total_kg: must be > 0, got {tokens[5]}")
    if propellant > total:
        raise EngError(
            line,
            f"propellant_kg {propellant:g} is heavier than the whole motor (total_kg {total:g})",
        )
    return _Draft(tokens, line, [], [], line)


def _add_point(draft: _Draft, tokens: list[str], line: int) -> None:
    if len(tokens) != 2:
        raise EngError(line, f"a data line needs 2 numbers (time_s thrust_n), got {len(tokens)}")
    time_s = _number(tokens[0], "time_s", line)
    thrust_n = _number(tokens[1], "thrust_n", line)
    if time_s < 0:
        raise EngError(line, f"time_s: must be >= 0, got {tokens[0]}")
    if thrust_n < 0:
        raise EngError(line, f"thrust_n: negative thrust {tokens[1]}")
    if draft.times and time_s <= draft.times[-1]:
        raise EngError(
            line, f"time_s: times must increase ({time_s:g} s after {draft.times[-1]:g} s)"
        )
    draft.times.append(time_s)
    draft.thrusts.append(thrust_n)
    draft.last_line = line
    if thrust_n == 0.0 and time_s > 0.0:
        draft.ended = True


def _finish(draft: _Draft, lines: list[str]) -> EngMotor:
    if not draft.times:
        raise EngError(draft.line, f"motor {draft.header[0]!r} has an empty thrust curve")
    if draft.times[-1] <= 0:
        raise EngError(draft.last_line, "the thrust curve must reach a time after 0 s")
    if max(draft.thrusts) <= 0:
        raise EngError(draft.line, f"motor {draft.header[0]!r} has no thrust on its curve")
    h = draft.header
    text = "\n".join(lines[draft.line - 1 : draft.last_line]) + "\n"
    return EngMotor(
        designation=h[0],
        diameter_mm=float(h[1]),
        length_mm=float(h[2]),
        delays=h[3],
        propellant_kg=float(h[4]),
        total_kg=float(h[5]),
        manufacturer=" ".join(h[6:]),
        time_s=tuple(draft.times),
        thrust_n=tuple(draft.thrusts),
        text=text,
        line=draft.line,
    )


def parse_eng(text: str) -> list[EngMotor]:
    """All motors in a RASP .eng text, in file order.

    Raises
    ------
    EngError
        With the 1-based line and the reason: a data line before any header, a header
        with missing fields, text where a number goes, negative thrust or time, times not
        increasing, propellant heavier than the motor, a motor with an empty curve, data
        after a curve's closing zero, or a text with no motor at all.
    """
    lines = text.splitlines()
    motors: list[EngMotor] = []
    draft: _Draft | None = None
    for number, raw in enumerate(lines, start=1):
        content = _strip_comment(raw)
        if not content:
            continue
        tokens = content.split()
        is_data = _is_number(tokens[0])
        if not is_data:
            header = _parse_header(tokens, number)
            if draft is not None:
                motors.append(_finish(draft, lines))
            draft = header
            continue
        if draft is None:
            raise EngError(
                number,
                "missing header: a data line comes before any motor header "
                "(name diameter_mm length_mm delays propellant_kg total_kg manufacturer)",
            )
        if draft.ended:
            raise EngError(
                number,
                f"data after the end of motor {draft.header[0]!r}'s curve (its zero-thrust "
                f"point at line {draft.last_line}) without a new header",
            )
        _add_point(draft, tokens, number)
    if draft is not None:
        motors.append(_finish(draft, lines))
    if not motors:
        raise EngError(0, "no motor found: the text has no header and no data (only comments?)")
    return motors


def pick_motor(motors: list[EngMotor], designation: str | None) -> EngMotor:
    """The motor named ``designation`` (case-insensitive), or the only one.

    Raises
    ------
    LookupError
        When the designation names none of them, or when it is missing and there are several.
    """
    names = ", ".join(m.designation for m in motors)
    if designation is None:
        if len(motors) == 1:
            return motors[0]
        raise LookupError(f"the file holds {len(motors)} motors ({names}); give the designation")
    for motor in motors:
        if motor.designation.lower() == designation.lower():
            return motor
    raise LookupError(f"no motor {designation!r} in the file (it holds {names})")
