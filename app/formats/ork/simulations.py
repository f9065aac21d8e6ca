"""The stored simulations: their conditions and flight data, and the file's version."""

from __future__ import annotations

import math
import re
from xml.etree.ElementTree import Element

import numpy as np

from app.formats.ork.model import (
    SUPPORTED_MINOR_VERSIONS,
    Branch,
    Conditions,
    OrkError,
    Simulation,
    WindLevel,
)
from app.formats.ork.values import child_number, child_text, flag_in, number_in

# --- simulations ---------------------------------------------------------------------------


def _conditions(elem: Element | None) -> Conditions:
    levels: list[WindLevel] = []
    reference: str | None = None
    if elem is not None:
        for wind in elem.findall("wind"):
            if (wind.get("model") or "").lower() != "multilevel":
                continue
            reference = (wind.get("altituderef") or "msl").lower()
            for level in wind.findall("windlevel"):
                altitude = number_in(level.get("altitude"))
                speed = number_in(level.get("speed"))
                direction = number_in(level.get("direction"))
                if altitude is None or speed is None or direction is None:
                    raise OrkError("a wind level without a number altitude, speed or direction")
                levels.append(
                    WindLevel(
                        altitude_m=altitude,
                        speed_ms=speed,
                        direction_deg_from=math.degrees(direction) % 360.0,
                        sigma_ms=number_in(level.get("standarddeviation")),
                    )
                )
    direction = child_number(elem, "winddirection")
    return Conditions(
        config_id=child_text(elem, "configid"),
        rod_length_m=child_number(elem, "launchrodlength"),
        rod_angle_deg=child_number(elem, "launchrodangle"),
        rod_direction_deg=child_number(elem, "launchroddirection"),
        launch_into_wind=flag_in(child_text(elem, "launchintowind")),
        wind_average_ms=child_number(elem, "windaverage"),
        wind_turbulence=child_number(elem, "windturbulence"),
        wind_direction_deg_from=None if direction is None else math.degrees(direction) % 360.0,
        wind_model=child_text(elem, "windmodeltype"),
        wind_levels=tuple(levels),
        wind_levels_reference=reference,
        altitude_m=child_number(elem, "launchaltitude"),
        latitude_deg=child_number(elem, "launchlatitude"),
        longitude_deg=child_number(elem, "launchlongitude"),
    )


def _branch(elem: Element) -> Branch:
    types = tuple(t.strip() for t in (elem.get("types") or "").split(","))
    rows = []
    for point in elem.iter("datapoint"):
        text = point.text or ""
        try:
            row = [float(v) for v in text.split(",")]
        except ValueError as exc:
            raise OrkError(
                f"databranch '{elem.get('name')}': a datapoint that is not numbers ({exc})"
            ) from exc
        if len(row) != len(types):
            raise OrkError(
                f"databranch '{elem.get('name')}': a datapoint of {len(row)} values for "
                f"{len(types)} types"
            )
        rows.append(row)
    data = np.array(rows, dtype=float) if rows else np.zeros((0, len(types)))
    data[~np.isfinite(data)] = np.nan
    events = []
    for event in elem.findall("event"):
        t = number_in(event.get("time"))
        if t is not None:
            events.append(((event.get("type") or "").lower(), t))
    return Branch(name=elem.get("name") or "", types=types, data=data, events=tuple(events))


def read_simulations(root: Element) -> list[Simulation]:
    holder = root.find("simulations")
    if holder is None:
        return []
    out = []
    for sim in holder.findall("simulation"):
        data = sim.find("flightdata")
        figures: dict[str, float] = {}
        branches: list[Branch] = []
        if data is not None:
            for key, value in data.attrib.items():
                number = number_in(value)
                if number is not None:
                    figures[key.lower()] = number
            branches = [_branch(b) for b in data.findall("databranch")]
        out.append(
            Simulation(
                name=child_text(sim, "name") or "",
                status=sim.get("status"),
                conditions=_conditions(sim.find("conditions")),
                figures=figures,
                branches=tuple(branches),
            )
        )
    return out


# --- the whole file ------------------------------------------------------------------------


def read_version(root: Element) -> tuple[str, int, list[str]]:
    version = (root.get("version") or "").strip()
    match = re.fullmatch(r"(\d+)\.(\d+)", version)
    if not match:
        raise OrkError(f"<openrocket version={version!r}>: not a file version of the form 1.x")
    major, minor = int(match.group(1)), int(match.group(2))
    if major != 1:
        raise OrkError(f"file version {version}: this reader knows versions 1.0 to 1.11")
    notes = []
    if minor not in SUPPORTED_MINOR_VERSIONS:
        notes.append(
            f"file version {version} is newer than the 1.11 this reader knows: read as 1.11 "
            "(check the values)"
        )
    return version, minor, notes
