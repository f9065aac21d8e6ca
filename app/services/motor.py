"""The plan's motor: :data:`MotorLookup` (an uploaded motor's .eng text by id) and
:func:`load_motor` (the plan's RASP .eng motor, from its text or its id).

Below both the ballistic service and the whole flight, which each need the motor and
import this module (the whole flight used to reach into the ballistic package for it).
"""

from __future__ import annotations

from collections.abc import Callable

from app.errors import PlanError
from app.formats.eng import EngError, EngMotor, parse_eng, pick_motor
from app.schemas.plan import Plan

MotorLookup = Callable[[str], str | None]


def load_motor(plan: Plan, motors: MotorLookup | None) -> EngMotor:
    """The plan's motor from its .eng text or an uploaded motor's id."""
    block = plan.motor
    if block is None:
        raise PlanError.single("motor", "the numeric method needs a motor block (RASP .eng)")
    if block.eng is not None:
        text, field = block.eng, "motor.eng"
    else:
        if motors is None:
            raise PlanError.single(
                "motor.motor_id", "no motor store here: give the motor as motor.eng text"
            )
        found = motors(block.motor_id or "")
        if found is None:
            raise PlanError.single("motor.motor_id", f"no uploaded motor {block.motor_id!r}")
        text, field = found, "motor.motor_id"
    try:
        parsed = parse_eng(text)
    except EngError as exc:
        raise PlanError.single(field, str(exc)) from exc
    try:
        return pick_motor(parsed, block.designation)
    except LookupError as exc:
        raise PlanError.single("motor.designation", str(exc)) from exc
