"""An OpenRocket file in, a plan fragment out (issue 14; docs/openrocket.md).

:func:`read` is the one entry point of the API route, the CLI and the form: it reads the
file (app/formats/ork/), picks the motor configuration (the one asked for, else the
file's selected one), the stored simulation flown with it, and assembles the plan
fragment in the docs/api.md format, with the notes of everything assumed or not read.

Every error is a :class:`PlanError` on ``file`` (or ``configuration``); a file that unpacks
past the cap raises :class:`OrkTooLarge` (the API answers 413).

One module per job: :mod:`~.configurations` (configurations, the selected simulation,
motors as .eng), :mod:`~.flightdata` (burnout, drag curve, wind, the stored
simulations), :mod:`~.shapes` (the nose), :mod:`~.recovery` (drogue and main) and
:mod:`~.schema_keys` (what this build's plan takes); :func:`read` assembles the fragment.
"""

from __future__ import annotations

import math
from typing import Any

from app.errors import PlanError
from app.formats import ork as fmt
from app.schemas.ork import (
    OrkConfiguration,
    OrkDocument,
    OrkMotor,
    OrkParseAnswer,
)
from app.schemas.plan import Plan
from app.services.ork.configurations import (
    container_of,
    eng_text,
    motor_configurations,
    select_configuration,
    simulation_of,
    source_of,
)
from app.services.ork.flightdata import MACH_BIN, burnout_of, drag_curve, stored_simulation, wind_of
from app.services.ork.recovery import device_entry, recovery_blocks
from app.services.ork.schema_keys import (
    finite_or_error,
    keep_what_the_plan_takes,
    paths_of,
    split_known,
)
from app.services.ork.shapes import PLAN_NOSE_CP, plan_nose_shape

__all__ = [
    "MACH_BIN",
    "OrkTooLarge",
    "PLAN_NOSE_CP",
    "drag_curve",
    "eng_text",
    "plan_nose_shape",
    "read",
    "source_of",
    "split_known",
]


OrkTooLarge = fmt.OrkTooLarge


# --- the fragment --------------------------------------------------------------------------


def _round(value: float | None, digits: int = 6) -> float | None:
    return None if value is None else float(f"{value:.{digits}g}")


def read(
    data: bytes, file_name: str | None = None, configuration: str | None = None
) -> OrkParseAnswer:
    """The plan fragment of an OpenRocket file (bytes as uploaded).

    Raises
    ------
    OrkTooLarge
        The file unpacks past the cap (a ZIP or gzip bomb): 413 in the API.
    PlanError
        On ``file`` (not an OpenRocket file, and why) or ``configuration`` (none of that
        name; the message lists the file's).
    """
    try:
        design = fmt.read_ork(data)
    except fmt.OrkTooLarge:
        raise
    except fmt.OrkError as exc:
        raise PlanError.single("file", str(exc)) from exc
    source = source_of(data, file_name)
    notes: list[str] = list(design.notes)
    configs = motor_configurations(design)
    chosen = select_configuration(configs, configuration)
    config_id = chosen[0].config_id if chosen else None
    if chosen is not None and len(configs) > 1:
        how = "asked for" if configuration else "the file's selected one"
        notes.append(
            f"motor configuration {chosen[1]!r} read ({how}); the file has {len(configs)}: "
            "choose another with configuration"
        )
    sim = simulation_of(design, config_id, notes)
    branch = sim.branches[0] if sim and sim.branches else None
    if sim is not None and len(sim.branches) > 1:
        notes.append(
            f"simulation {sim.name!r}: the {branch.name if branch else 'first'!r} branch "
            f"(the sustainer) is read; {len(sim.branches) - 1} other branches are not"
        )

    rocket: dict[str, Any] = {}
    flight: dict[str, Any] = {}
    site: dict[str, Any] = {}
    plan: dict[str, Any] = {}
    if design.rocket_name:
        rocket["name"] = design.rocket_name[:200]
    if len(design.stage_names) > 1:
        notes.append(
            f"{len(design.stage_names)} stages ({', '.join(design.stage_names)}): the "
            f"sustainer {design.stage_names[0]!r} is read (geometry, mass, recovery, motor); "
            "the boosters are not"
        )
    for pod in design.pods:
        notes.append(f"{pod}: pods and side boosters are not read (neither their mass nor fins)")
    for cluster in design.clusters:
        notes.append(
            f"motor mount {cluster}: a cluster; the thrust curve given is of one motor (the "
            "plan flies one): the flown thrust is too low"
        )
    for item in design.ignored:
        notes.append(f"{item}: a component this reader does not place, not read")
    if design.max_body_diameter_m:
        rocket["body_diameter_m"] = _round(design.max_body_diameter_m)
    else:
        notes.append("no body tube with a radius: body_diameter_m not read")
    rocket["body_length_m"] = _round(design.overall_length_m)
    body_area = math.pi * design.max_body_diameter_m**2 / 4 if design.max_body_diameter_m else None

    geometry: dict[str, Any] = {"overall_length_m": _round(design.overall_length_m)}
    if design.nose is not None:
        shape, note = plan_nose_shape(design.nose.shape, design.nose.shape_parameter)
        geometry["nose_shape"] = shape
        geometry["nose_length_m"] = _round(design.nose.length_m)
        if note:
            notes.append(note)
    else:
        notes.append("no nose cone in the sustainer: nose_shape and nose_length_m not read")
    if design.fin_sets:
        fins = max(design.fin_sets, key=lambda f: f.area_one_m2 * f.fin_count)
        geometry.update(
            fin_count=fins.fin_count,
            fin_root_chord_m=_round(fins.root_chord_m),
            fin_tip_chord_m=_round(fins.tip_chord_m),
            fin_span_m=_round(fins.span_m),
            fin_sweep_m=_round(fins.sweep_m),
            fin_from_tail_m=_round(fins.from_tail_m),
        )
        rocket["fin_area_m2"] = _round(fins.area_one_m2)
        if fins.equivalent:
            kind = "elliptical" if fins.kind == "ellipticalfinset" else "free-form"
            notes.append(
                f"fins {fins.name!r} are {kind}: given as the trapezoid of the same area "
                f"({fins.area_one_m2:.5g} m^2 a fin), span and root chord, its sweep placing "
                "the area centroid where the fin's is"
                + (
                    "; too pointed for a trapezoid: a triangle (tip chord 0)"
                    if fins.tip_set_to_zero
                    else ""
                )
            )
        others = [f for f in design.fin_sets if f is not fins]
        if others:
            notes.append(
                f"fins: the largest set {fins.name!r} is read; also in the file: "
                + ", ".join(f"{f.name!r} ({f.fin_count} fins)" for f in others)
            )
    else:
        notes.append("no fin set in the sustainer: fin fields not read")
    rocket["geometry"] = geometry

    burnout = burnout_of(branch, notes) if branch is not None else None
    motors = chosen[2] if chosen else []
    motor = motors[0] if motors else None
    if len(motors) > 1:
        notes.append(
            f"configuration {chosen[1] if chosen else ''!r} has {len(motors)} motors in the "
            f"sustainer: the first ({motor.designation if motor else ''}, mount "
            f"{motor.mount_name if motor else ''!r}) is given"
        )
    if burnout is not None and burnout.mass_kg is not None:
        rocket["dry_mass_kg"] = _round(burnout.mass_kg)
        if burnout.cg_from_nose_m is not None:
            rocket["cg_from_nose_m"] = _round(burnout.cg_from_nose_m)
        notes.append(
            f"mass and CG: from simulation {sim.name if sim else ''!r} at burnout "
            f"(t = {burnout.time_s:g} s, empty motor in)"
        )
        if burnout.pitch_inertia_kgm2 is not None and burnout.pitch_inertia_kgm2 > 0:
            rocket["pitch_inertia_kgm2"] = _round(burnout.pitch_inertia_kgm2)
        if burnout.stability_margin_cal is not None:
            rocket["stability_margin_cal"] = _round(burnout.stability_margin_cal, 4)
        if burnout.velocity_ms is not None and burnout.velocity_ms > 0:
            flight["burnout_velocity_ms"] = _round(burnout.velocity_ms, 5)
    else:
        mass = design.mass.mass_kg
        cg = design.mass.cg_from_nose_m
        casing = None
        if motor is not None and motor.thrust_curve:
            casing = motor.thrust_curve[-1][3] * motor.cluster_count
        if (
            casing is not None
            and motor is not None
            and motor.length_m
            and motor.aft_end_from_nose_m
        ):
            motor_cg = motor.aft_end_from_nose_m - motor.length_m / 2
            if cg is not None:
                cg = (mass * cg + casing * motor_cg) / (mass + casing)
            mass += casing
        if mass > 0:
            rocket["dry_mass_kg"] = _round(mass)
            if cg is not None:
                rocket["cg_from_nose_m"] = _round(cg)
            how = (
                "with the empty motor from its embedded curve"
                if casing
                else ("WITHOUT the motor's empty casing (the file does not give its mass): add it")
            )
            notes.append(
                "mass and CG: summed over the sustainer's components (material densities "
                f"times volumes, thin-shell nose and transitions, overrides honoured) {how}"
            )
        else:
            notes.append("mass: the components weigh nothing (no materials): dry_mass_kg not read")
        if design.mass.overrides:
            notes.append(
                "mass overrides honoured: " + ", ".join(repr(n) for n in design.mass.overrides)
            )
        for item in design.mass.not_weighed:
            notes.append(f"{item}: not weighed")
    if branch is not None:
        curve = drag_curve(branch, body_area, notes)
        if curve:
            rocket["drag_curve"] = curve

    drogue, main, main_altitude = recovery_blocks(design, config_id, notes)
    if drogue is not None:
        rocket["drogue"] = drogue
    if main is not None:
        rocket["main"] = main
    if not design.recovery:
        notes.append("no parachute or streamer in the sustainer")
    rocket["source"] = source.model_dump()

    if sim is not None:
        c = sim.conditions
        apogee = sim.figures.get("maxaltitude")
        if apogee is not None and apogee > 0:
            flight["apogee_m_agl"] = _round(apogee, 8)
        if sim.figures.get("timetoapogee", 0) > 0:
            flight["time_to_apogee_s"] = _round(sim.figures["timetoapogee"], 5)
        if sim.figures.get("launchrodvelocity", 0) > 0:
            flight["rail_exit_velocity_ms"] = _round(sim.figures["launchrodvelocity"], 5)
        if c.rod_length_m is not None and c.rod_length_m > 0:
            flight["rail_length_m"] = _round(c.rod_length_m)
        if c.rod_angle_deg is not None and 0 <= c.rod_angle_deg <= 90:
            flight["launch_angle_deg"] = _round(c.rod_angle_deg)
        if c.rod_direction_deg is not None:
            flight["launch_azimuth_deg"] = _round(c.rod_direction_deg % 360.0)
        if c.launch_into_wind:
            notes.append(
                "OpenRocket launched this simulation into the wind (its 'launch into wind' "
                "setting): the rail direction given is the file's stored one"
            )
        if c.latitude_deg is not None and c.longitude_deg is not None:
            site["lat"] = _round(c.latitude_deg, 8)
            site["lon"] = _round(c.longitude_deg, 8)
        if c.altitude_m is not None and -500 <= c.altitude_m <= 9000:
            site["elevation_m"] = _round(c.altitude_m)
        wind = wind_of(sim, notes)
        if wind is not None:
            plan["wind"] = wind
    if main_altitude is not None:
        apogee = flight.get("apogee_m_agl")
        if apogee is not None and main_altitude > apogee:
            notes.append(
                f"main: deploys at {main_altitude:g} m, above the stored apogee {apogee:g} m "
                "(it would open at apogee): main_deploy_m_agl set to the apogee"
            )
            main_altitude = apogee
        flight["main_deploy_m_agl"] = _round(main_altitude)

    motor_info = None
    if motor is not None and chosen is not None:
        eng = eng_text(motor)
        if eng is not None:
            plan["motor"] = {"eng": eng, "designation": "".join((motor.designation or "").split())}
            notes.append(
                f"motor {motor.designation}: its thrust curve is embedded in the file (read)"
            )
        else:
            notes.append(
                f"motor {motor.manufacturer or ''} {motor.designation or ''}: the file names it "
                "but does not embed its thrust curve; upload its .eng to fly it".replace("  ", " ")
            )
        aft = None
        if motor.aft_end_from_nose_m is not None:
            aft = _round(design.overall_length_m - motor.aft_end_from_nose_m)
        motor_info = OrkMotor(
            configuration_id=chosen[0].config_id,
            configuration_name=chosen[1],
            designation=motor.designation,
            manufacturer=motor.manufacturer,
            diameter_m=motor.diameter_m,
            length_m=motor.length_m,
            delay_s=motor.delay_s,
            plugged=motor.plugged,
            thrust_curve_embedded=bool(motor.thrust_curve),
            aft_end_from_tail_m=aft,
            mount=motor.mount_name,
            cluster_count=motor.cluster_count,
        )
        if motor.aft_end_from_nose_m is not None and motor.aft_end_from_nose_m > 0:
            plan.setdefault("motor", {})["position"] = _round(motor.aft_end_from_nose_m)
    elif chosen is None:
        notes.append("no motor in the file: the motor is not read")
    else:
        notes.append(f"configuration {chosen[1]!r} has no motor in the sustainer: not read")

    if site:
        plan["site"] = site
    plan["rocket"] = rocket
    if flight:
        plan["flight"] = flight
    known, unknown = split_known(Plan, plan)
    if unknown:
        notes.append(
            "read but not placed in the plan (this build's plan has no such field): "
            + ", ".join(sorted(unknown))
        )
    if "motor" in known and not known["motor"].get("eng"):
        # A motor block without its curve is no plan motor: its position waits for the .eng.
        for key, value in known.pop("motor").items():
            unknown[f"motor.{key}"] = value
            notes.append(
                f"motor.{key} = {value!r} kept beside the plan: a plan motor needs its .eng"
            )
    keep_what_the_plan_takes(known, unknown, notes)
    finite_or_error(plan)
    return OrkParseAnswer(
        plan=known,
        from_file=sorted(paths_of(known)),
        not_in_plan=unknown,
        source=source,
        document=OrkDocument(
            version=design.version, creator=design.creator, container=container_of(data)
        ),
        configurations=[
            OrkConfiguration(
                id=c.config_id,
                name=name,
                motors=[m.designation or "?" for m in ms],
                default=c.default,
                selected=chosen is not None and c.config_id == chosen[0].config_id,
            )
            for c, name, ms in configs
        ],
        motor=motor_info,
        recovery=[device_entry(d, configs, config_id) for d in design.recovery],
        burnout=burnout,
        stored_simulations=[stored_simulation(s, configs, s is sim) for s in design.simulations],
        notes=notes,
    )
