"""What the stored simulations give: burnout, the drag coefficient against Mach, the wind,
and their summary for the answer."""

from __future__ import annotations

from typing import Any

import numpy as np

from app.formats import ork as fmt
from app.schemas.ork import (
    OrkBurnout,
    OrkStoredSimulation,
)

MACH_BIN = 0.02
"""Width of the Mach bins the stored drag coefficient is averaged over for drag_curve."""

# --- flight data ---------------------------------------------------------------------------


def _at(branch: fmt.Branch, name: str, t: float) -> float | None:
    times = branch.column("Time")
    values = branch.column(name)
    if times is None or values is None:
        return None
    ok = np.isfinite(times) & np.isfinite(values)
    if ok.sum() == 0:
        return None
    return float(np.interp(t, times[ok], values[ok]))


def burnout_of(branch: fmt.Branch | None, notes: list[str]) -> OrkBurnout | None:
    if branch is None:
        return None
    t = branch.event_time("burnout", last=True)
    if t is None:
        notes.append("the stored simulation has no burnout event: burnout values not read")
        return None
    if branch.column("Time") is None:
        notes.append(
            "the stored flight data has no 'Time' column (a file saved in another language "
            "names its columns in that language): burnout values and drag curve not read"
        )
        return None
    return OrkBurnout(
        time_s=t,
        mass_kg=_at(branch, "Mass", t),
        cg_from_nose_m=_at(branch, "CG location", t),
        cp_from_nose_m=_at(branch, "CP location", t),
        stability_margin_cal=_at(branch, "Stability margin calibers", t),
        pitch_inertia_kgm2=_at(branch, "Longitudinal moment of inertia", t),
        velocity_ms=_at(branch, "Total velocity", t),
    )


def drag_curve(
    branch: fmt.Branch, body_area_m2: float | None, notes: list[str]
) -> list[list[float]] | None:
    """The stored simulation's drag coefficient against Mach, averaged in 0.02-Mach bins.

    Coast points (burnout to apogee, or to the first deployment when a device opens
    before apogee: no thrust, the base drag of a motor that is off) are used; when they
    span fewer than two bins, the whole ascent from rail exit. OpenRocket
    gives Cd on its reference area (the ``Reference area`` column: by default the largest
    cross-section); it is rescaled to the body cross-section pi D^2 / 4 the plan uses:
    Cd_body = Cd_ref A_ref / A_body.
    """
    t = branch.column("Time")
    mach = branch.column("Mach number")
    cd = branch.column("Drag coefficient")
    if t is None or mach is None or cd is None:
        notes.append("the stored flight data has no Mach number / Drag coefficient columns")
        return None
    apogee = branch.event_time("apogee")
    if apogee is None:
        alt = branch.column("Altitude")
        apogee = float(t[int(np.nanargmax(alt))]) if alt is not None and len(alt) else None
    # The first recovery device out adds its drag to the column: stop before it.
    deployed = [
        x
        for x in (
            branch.event_time("recoverydevicedeployment"),
            branch.event_time("ejectioncharge"),
        )
        if x is not None
    ]
    end = min([x for x in (apogee, *deployed) if x is not None], default=None)
    burnout = branch.event_time("burnout", last=True)
    start = branch.event_time("launchrod") or branch.event_time("liftoff") or 0.0
    ok = np.isfinite(t) & np.isfinite(mach) & np.isfinite(cd) & (mach > 0)
    if end is not None:
        ok &= t < end
    phase = "coast (burnout to apogee)"
    mask = ok & (t >= burnout) if burnout is not None else ok & False
    if len(np.unique(np.floor(mach[mask] / MACH_BIN))) < 2:
        mask = ok & (t >= start)
        phase = "ascent (rail exit to apogee)"
    if len(np.unique(np.floor(mach[mask] / MACH_BIN))) < 2:
        notes.append("the stored flight data spans too little Mach range for a drag curve")
        return None
    scale = 1.0
    ref = branch.column("Reference area")
    if ref is not None and body_area_m2:
        ref_ok = ref[np.isfinite(ref)]
        if len(ref_ok):
            scale = float(np.median(ref_ok)) / body_area_m2
            if abs(scale - 1.0) > 0.005:
                notes.append(
                    f"drag_curve: OpenRocket's Cd is on its reference area "
                    f"{float(np.median(ref_ok)):.6g} m^2; rescaled x{scale:.4g} to the body "
                    "cross-section"
                )
    bins = np.floor(mach[mask] / MACH_BIN).astype(int)
    curve: list[list[float]] = []
    for b in np.unique(bins):
        sel = bins == b
        m = round(float(np.mean(mach[mask][sel])), 4)
        c = round(float(np.mean(cd[mask][sel])) * scale, 4)
        if curve and m <= curve[-1][0]:
            continue
        curve.append([m, c])
    notes.append(
        f"drag_curve: {len(curve)} points (Mach {curve[0][0]:g} to {curve[-1][0]:g}) "
        f"averaged from the stored simulation's {phase}"
    )
    return curve


def wind_of(sim: fmt.Simulation, notes: list[str]) -> dict[str, Any] | None:
    c = sim.conditions
    used = (c.wind_model or "").lower()
    if c.wind_levels and used and used != "multilevel":
        notes.append(
            f"the file also stores a {len(c.wind_levels)}-level wind profile that simulation "
            f"{sim.name!r} did not fly (it flew its {c.wind_model} wind): not read"
        )
    if not c.wind_levels or (used and used != "multilevel"):
        if c.wind_average_ms is not None:
            direction = (
                f" from {c.wind_direction_deg_from:.0f} deg"
                if c.wind_direction_deg_from is not None
                else ""
            )
            notes.append(
                f"the simulation's wind is an average {c.wind_average_ms:g} m/s{direction}: no "
                "wind block (give the day's wind)"
            )
        return None
    base = c.altitude_m or 0.0
    levels = []
    seen: set[float] = set()
    for level in sorted(c.wind_levels, key=lambda lv: lv.altitude_m):
        altitude = level.altitude_m + (base if c.wind_levels_reference == "agl" else 0.0)
        altitude = round(altitude, 3)
        if altitude in seen:
            continue
        seen.add(altitude)
        entry: dict[str, Any] = {
            "altitude": altitude,
            "direction_deg": round(level.direction_deg_from, 3),
            "speed": round(level.speed_ms, 4),
        }
        if level.sigma_ms is not None and level.sigma_ms >= 0:
            entry["sigma_speed"] = round(level.sigma_ms, 4)
        levels.append(entry)
    notes.append(
        f"wind: the {len(levels)} level(s) of the simulation's multi-level wind (metres AMSL, "
        "m/s, direction from, OpenRocket's convention): the designer's wind, not the day's"
    )
    return {
        "altitude_unit": "m",
        "speed_unit": "ms",
        "direction": "from",
        "source": f"OpenRocket simulation {sim.name!r}"[:500],
        "levels": levels,
    }


def stored_simulation(
    sim: fmt.Simulation,
    configs: list[tuple[fmt.Configuration, str, list[fmt.Motor]]],
    selected: bool,
) -> OrkStoredSimulation:
    names = {c.config_id: name for c, name, _ in configs}
    f = sim.figures
    return OrkStoredSimulation(
        name=sim.name,
        configuration_id=sim.conditions.config_id,
        configuration_name=names.get(sim.conditions.config_id or ""),
        status=sim.status,
        selected=selected,
        max_altitude_m=f.get("maxaltitude"),
        time_to_apogee_s=f.get("timetoapogee"),
        max_velocity_ms=f.get("maxvelocity"),
        launch_rod_velocity_ms=f.get("launchrodvelocity"),
        ground_hit_velocity_ms=f.get("groundhitvelocity"),
        flight_time_s=f.get("flighttime"),
    )
