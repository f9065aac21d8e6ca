"""The file's motor configurations: their names, the one selected, the stored simulation
flown with it, and each motor's thrust curve as RASP .eng text."""

from __future__ import annotations

import hashlib
import math

from app.errors import PlanError
from app.formats import ork as fmt
from app.formats.eng import EngError, parse_eng
from app.schemas.plan import RocketSource


def container_of(data: bytes) -> str:
    if data[:2] == b"PK":
        return "zip"
    if data[:2] == b"\x1f\x8b":
        return "gzip"
    return "xml"


def source_of(data: bytes, file_name: str | None) -> RocketSource:
    name = (file_name or "").replace("\\", "/").rsplit("/", 1)[-1].strip() or "upload.ork"
    return RocketSource(file_name=name[:255], sha256=hashlib.sha256(data).hexdigest())


# --- configurations ------------------------------------------------------------------------


def _auto_name(motors: list[fmt.Motor]) -> str:
    """OpenRocket's name of an unnamed configuration: its motors, designation-delay."""
    parts = []
    for m in motors:
        label = m.designation or "?"
        if m.plugged:
            label += "-P"
        elif m.delay_s is not None:
            label += f"-{m.delay_s:g}"
        parts.append(label)
    return "; ".join(parts) or "no motors"


def motor_configurations(
    design: fmt.OrkDesign,
) -> list[tuple[fmt.Configuration, str, list[fmt.Motor]]]:
    configs = list(design.configurations)
    known = {c.config_id for c in configs}
    for m in design.motors:  # a file whose rocket lists no configurations (old files)
        if m.config_id and m.config_id not in known:
            configs.append(fmt.Configuration(m.config_id, None, False))
            known.add(m.config_id)
    out = []
    for c in configs:
        motors = [m for m in design.motors if m.config_id == c.config_id]
        out.append((c, c.name or _auto_name(motors), motors))
    return out


def select_configuration(
    configs: list[tuple[fmt.Configuration, str, list[fmt.Motor]]], wanted: str | None
) -> tuple[fmt.Configuration, str, list[fmt.Motor]] | None:
    if not configs:
        if wanted:
            raise PlanError.single("configuration", "the file has no motor configurations")
        return None
    if wanted:
        key = wanted.strip().lower()
        hits = [c for c in configs if key in {c[0].config_id.lower(), c[1].lower()}]
        if len(hits) == 1:
            return hits[0]
        listed = "; ".join(f"{name!r} (id {c.config_id})" for c, name, _ in configs)
        if len(hits) > 1:
            raise PlanError.single(
                "configuration",
                f"{wanted!r} names {len(hits)} configurations; give the id: {listed}",
            )
        raise PlanError.single(
            "configuration", f"no configuration {wanted!r}; the file has {listed}"
        )
    for c in configs:
        if c[0].default:
            return c
    return configs[0]


def simulation_of(
    design: fmt.OrkDesign, config_id: str | None, notes: list[str]
) -> fmt.Simulation | None:
    if config_id is None:
        return None
    mine = [s for s in design.simulations if s.conditions.config_id == config_id]
    if not mine:
        if design.simulations:
            notes.append(
                "no stored simulation flies the selected configuration: apogee, burnout mass "
                "and CG, drag curve and launch conditions are not read (run one in OpenRocket "
                "and save, or type them)"
            )
        else:
            notes.append(
                "the file has no stored simulation: apogee, burnout mass and CG, drag curve "
                "and launch conditions are not read; mass and CG come from the components"
            )
        return None
    with_data = [s for s in mine if s.figures]
    pick = next(
        (s for s in with_data if (s.status or "").lower() in {"uptodate", "loaded"}),
        with_data[0] if with_data else mine[0],
    )
    if len(mine) > 1:
        others = ", ".join(repr(s.name) for s in mine if s is not pick)
        notes.append(f"simulation {pick.name!r} read; the configuration also has {others}")
    if (pick.status or "").lower() == "outdated":
        notes.append(
            f"simulation {pick.name!r} is outdated in the file (the design changed after it "
            "ran): its figures may not match the design"
        )
    if not pick.figures:
        notes.append(f"simulation {pick.name!r} has no flight data stored (not run, or not saved)")
    return pick


# --- motor ---------------------------------------------------------------------------------


def eng_text(motor: fmt.Motor) -> str | None:
    """A RASP .eng text of a thrust curve embedded in the file, or None without one."""
    curve = [p for p in motor.thrust_curve if math.isfinite(p[0]) and math.isfinite(p[1])]
    if len(curve) < 2 or not motor.designation:
        return None
    total = curve[0][3]
    empty = curve[-1][3]
    designation = "".join(motor.designation.split()) or "motor"
    manufacturer = "".join((motor.manufacturer or "unknown").split())
    delay = "P" if motor.plugged else (f"{motor.delay_s:g}" if motor.delay_s is not None else "0")
    lines = [
        "; thrust curve embedded in an OpenRocket file (rsoplan ork)",
        f"{designation} {1000 * (motor.diameter_m or 0):.1f} {1000 * (motor.length_m or 0):.1f} "
        f"{delay} {max(total - empty, 0.0):.5f} {total:.5f} {manufacturer}",
    ]
    points = [(t, f) for t, f, _, _ in curve if not (t == 0.0 and f == 0.0)]
    if points and points[-1][1] != 0.0:
        points.append((points[-1][0] + 1e-3, 0.0))
    lines += [f"   {t:.4f} {f:.4f}" for t, f in points]
    text = "\n".join(lines) + "\n"
    try:
        parse_eng(text)
    except EngError:
        return None
    return text
