"""The recovery devices as the plan's drogue and main, and their summary for the answer."""

from __future__ import annotations

from typing import Any

from app.formats import ork as fmt
from app.schemas.ork import (
    OrkDeployment,
    OrkRecoveryDevice,
)

# --- recovery ------------------------------------------------------------------------------


def _chute_block(device: fmt.RecoveryDevice) -> dict[str, Any]:
    if device.kind == "parachute":
        return {"diameter_m": device.diameter_m, "cd": round(device.resolved_cd, 6)}
    return {"cd_area_m2": round(device.resolved_cd * device.area_m2, 8)}


def recovery_blocks(
    design: fmt.OrkDesign, config_id: str | None, notes: list[str]
) -> tuple[dict[str, Any] | None, dict[str, Any] | None, float | None]:
    drogues: list[fmt.RecoveryDevice] = []
    mains: list[tuple[fmt.RecoveryDevice, float]] = []
    for device in design.recovery:
        if device.kind == "parachute" and not device.diameter_m:
            notes.append(f"{device.kind} {device.name!r} has no diameter: not read")
            continue
        if device.kind == "streamer" and device.area_m2 <= 0:
            notes.append(f"streamer {device.name!r} has no strip size: not read")
            continue
        dep = device.deployment_for(config_id)
        if device.cd is None:
            if device.kind == "parachute":
                notes.append(
                    f"parachute {device.name!r}: Cd 'auto' read as {fmt.PARACHUTE_AUTO_CD:g}, "
                    "the Cd OpenRocket uses for a round canopy (on pi d^2 / 4)"
                )
            else:
                notes.append(
                    f"streamer {device.name!r}: Cd 'auto' read as {device.resolved_cd:.3g} "
                    "(OpenRocket's 0.034 (rho_s + 0.025) / 0.105 (L + 1) / L, at most 0.4, "
                    "on the strip area)"
                )
        delay = f" + {dep.delay_s:g} s delay" if dep.delay_s else ""
        if dep.event in {"apogee", "ejection"}:
            drogues.append(device)
            if dep.event == "ejection":
                notes.append(
                    f"{device.kind} {device.name!r} deploys at the motor's ejection charge"
                    f"{delay}: taken as at apogee (the drogue)"
                )
            elif dep.delay_s:
                notes.append(
                    f"{device.kind} {device.name!r} deploys at apogee{delay}: taken as at apogee"
                )
        elif dep.event == "altitude":
            if dep.altitude_m is None:
                notes.append(
                    f"{device.kind} {device.name!r}: deploy at altitude, but no altitude "
                    "given: not read"
                )
                continue
            mains.append((device, dep.altitude_m))
            if dep.delay_s:
                notes.append(
                    f"{device.kind} {device.name!r}: its {dep.delay_s:g} s deploy delay "
                    "is not modelled"
                )
        else:
            notes.append(
                f"{device.kind} {device.name!r} deploys at '{dep.event}': not used as "
                "drogue or main"
            )
    drogue = main = None
    main_altitude = None
    if drogues:
        drogue = _combined(drogues, "drogue", notes)
    if mains:
        main = _combined([d for d, _ in mains], "main", notes)
        main_altitude = max(a for _, a in mains)
        if len({a for _, a in mains}) > 1:
            notes.append(
                "main: the devices deploy at different altitudes; the highest, "
                f"{main_altitude:g} m, is used"
            )
    return drogue, main, main_altitude


def _combined(devices: list[fmt.RecoveryDevice], role: str, notes: list[str]) -> dict[str, Any]:
    if len(devices) == 1:
        return _chute_block(devices[0])
    total = sum(d.resolved_cd * d.area_m2 for d in devices)
    names = ", ".join(repr(d.name) for d in devices)
    notes.append(f"{role}: {names} open together: their drag areas are summed ({total:.4g} m^2)")
    return {"cd_area_m2": round(total, 8)}


def device_entry(
    device: fmt.RecoveryDevice,
    configs: list[tuple[fmt.Configuration, str, list[fmt.Motor]]],
    selected: str | None,
) -> OrkRecoveryDevice:
    event = device.deployment_for(selected).event
    role = {"apogee": "drogue", "ejection": "drogue", "altitude": "main"}.get(event, "unused")
    return OrkRecoveryDevice(
        name=device.name,
        kind=device.kind,
        diameter_m=device.diameter_m,
        strip_length_m=device.strip_length_m,
        strip_width_m=device.strip_width_m,
        cd=device.resolved_cd,
        cd_auto=device.cd is None,
        cd_area_m2=device.resolved_cd * device.area_m2,
        role=role,
        deployments=[
            OrkDeployment(
                configuration_id=c.config_id,
                configuration_name=name,
                event=device.deployment_for(c.config_id).event,
                altitude_m=device.deployment_for(c.config_id).altitude_m,
                delay_s=device.deployment_for(c.config_id).delay_s,
            )
            for c, name, _ in configs
        ],
    )
