"""What :func:`app.formats.ork.read_ork` gives: frozen dataclasses in SI, the reader's errors
and limits."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

MAX_UNPACKED_BYTES = 64_000_000
"""The largest XML document read (bytes, unpacked). OpenRocket's own example with five
stored simulations is 1 MB; a design with many long simulations stays well under this."""

SUPPORTED_MINOR_VERSIONS = range(0, 12)  # 1.0 .. 1.11, as OpenRocket 24.12 / 25.x read

PARACHUTE_AUTO_CD = 0.8
"""OpenRocket's ``Parachute.DEFAULT_CD``: the Cd it uses for a canopy whose Cd is "auto"
(the drag is then this Cd on the canopy's flat area pi d^2 / 4)."""

STREAMER_MAX_AUTO_CD = 0.4
"""OpenRocket's ``Streamer.MAX_COMPUTED_CD``: the cap of its automatic streamer Cd."""

BODY_TAGS = {"nosecone", "transition", "bodytube"}
FIN_TAGS = {"trapezoidfinset", "ellipticalfinset", "freeformfinset"}
RECOVERY_TAGS = {"parachute", "streamer"}
INTERNAL_TAGS = {
    "innertube",
    "centeringring",
    "bulkhead",
    "engineblock",
    "tubecoupler",
    "launchlug",
    "masscomponent",
    "shockcord",
}
POD_TAGS = {"podset", "parallelstage", "boosterset"}
NOT_WEIGHED_TAGS = {"railbutton", "tubefinset"}


class OrkError(ValueError):
    """The file is not an OpenRocket design this reader can read; the message says why."""


class OrkTooLarge(OrkError):
    """The file unpacks past :data:`MAX_UNPACKED_BYTES` (a ZIP or gzip bomb, or huge)."""


# --- the result ----------------------------------------------------------------------------


@dataclass(frozen=True)
class NoseCone:
    shape: str  # OpenRocket's: conical, ogive, ellipsoid, power, parabolic, haack
    shape_parameter: float | None
    length_m: float
    aft_radius_m: float | None


@dataclass(frozen=True)
class FinSet:
    """One fin set; a non-trapezoid one also carries its equivalent trapezoid."""

    name: str
    kind: str  # trapezoidfinset | ellipticalfinset | freeformfinset
    fin_count: int
    root_chord_m: float  # of the equivalent trapezoid for elliptical / free-form
    tip_chord_m: float
    span_m: float
    sweep_m: float  # leading-edge sweep length
    area_one_m2: float  # of one fin (the true planform, shoelace for free-form)
    from_tail_m: float  # stage tail to the root's trailing edge
    top_from_nose_m: float
    equivalent: bool  # the trapezoid is an equivalent by area and span
    tip_set_to_zero: bool = False  # free-form too pointed: the trapezoid is a triangle


@dataclass(frozen=True)
class Deployment:
    event: str  # launch | ejection | apogee | altitude | never | ...stageseparation
    altitude_m: float | None
    delay_s: float | None


@dataclass(frozen=True)
class RecoveryDevice:
    name: str
    kind: str  # parachute | streamer
    diameter_m: float | None  # parachute canopy
    strip_length_m: float | None  # streamer
    strip_width_m: float | None
    cd: float | None  # None: "auto" in the file
    surface_density_kgm2: float | None
    deployment: Deployment  # the default one
    by_configuration: dict[str, Deployment] = field(default_factory=dict)

    def deployment_for(self, config_id: str | None) -> Deployment:
        if config_id is not None and config_id in self.by_configuration:
            return self.by_configuration[config_id]
        return self.deployment

    @property
    def area_m2(self) -> float:
        """OpenRocket's reference area of the device: pi d^2 / 4, or strip length x width."""
        if self.kind == "parachute":
            return math.pi * (self.diameter_m or 0.0) ** 2 / 4.0
        return (self.strip_length_m or 0.0) * (self.strip_width_m or 0.0)

    @property
    def resolved_cd(self) -> float:
        """The Cd given, or the one OpenRocket uses for "auto".

        A parachute: ``Parachute.DEFAULT_CD`` = 0.8. A streamer (``Streamer.getComponentCD``):
        Cd = 0.034 (rho_s + 0.025) / 0.105 (L + 1) / L with rho_s the material's surface
        density (kg/m^2) and L the strip length (m), capped at 0.4.
        """
        if self.cd is not None:
            return self.cd
        if self.kind == "parachute":
            return PARACHUTE_AUTO_CD
        length = self.strip_length_m or 0.0
        density = self.surface_density_kgm2 or 0.0
        if length <= 0:
            return STREAMER_MAX_AUTO_CD
        cd = 0.034 * ((density + 0.025) / 0.105) * (length + 1.0) / length
        return min(cd, STREAMER_MAX_AUTO_CD)


@dataclass(frozen=True)
class Motor:
    config_id: str
    designation: str | None
    manufacturer: str | None
    diameter_m: float | None
    length_m: float | None
    delay_s: float | None  # None: plugged ("none") or not given
    plugged: bool
    # (time_s, thrust_n, cg_m, mass_kg) points when the file embeds the curve
    thrust_curve: tuple[tuple[float, float, float, float], ...] = ()
    aft_end_from_nose_m: float | None = None
    mount_name: str = ""
    cluster_count: int = 1


@dataclass(frozen=True)
class Configuration:
    config_id: str
    name: str | None  # the user's name, when the file has one
    default: bool


@dataclass(frozen=True)
class WindLevel:
    altitude_m: float
    speed_ms: float
    direction_deg_from: float
    sigma_ms: float | None


@dataclass(frozen=True)
class Conditions:
    config_id: str | None
    rod_length_m: float | None
    rod_angle_deg: float | None
    rod_direction_deg: float | None
    launch_into_wind: bool | None
    wind_average_ms: float | None
    wind_turbulence: float | None
    wind_direction_deg_from: float | None
    wind_model: str | None  # windmodeltype: Average | Multilevel
    wind_levels: tuple[WindLevel, ...]
    wind_levels_reference: str | None  # msl | agl
    altitude_m: float | None
    latitude_deg: float | None
    longitude_deg: float | None


@dataclass(frozen=True)
class Branch:
    """One ``<databranch>``: its columns by OpenRocket's (English) type names, its events."""

    name: str
    types: tuple[str, ...]
    data: np.ndarray  # rows x columns, NaN where the file says NaN
    events: tuple[tuple[str, float], ...]

    def column(self, name: str) -> np.ndarray | None:
        if name not in self.types:
            return None
        return self.data[:, self.types.index(name)]

    def event_time(self, kind: str, last: bool = False) -> float | None:
        times = [t for k, t in self.events if k == kind]
        if not times:
            return None
        return times[-1] if last else times[0]


@dataclass(frozen=True)
class Simulation:
    name: str
    status: str | None
    conditions: Conditions
    figures: dict[str, float]  # the <flightdata> attributes (maxaltitude, ...)
    branches: tuple[Branch, ...]


@dataclass(frozen=True)
class ComponentMass:
    """Mass and CG summed over the sustainer's components (no motor)."""

    mass_kg: float
    cg_from_nose_m: float | None
    overrides: tuple[str, ...]  # components whose mass or CG the file overrides
    not_weighed: tuple[str, ...]  # components left out of the sum


@dataclass(frozen=True)
class OrkDesign:
    version: str
    creator: str | None
    rocket_name: str | None
    stage_names: tuple[str, ...]
    overall_length_m: float  # the sustainer (first stage), nose tip to tail
    max_body_diameter_m: float | None  # the sustainer's largest body tube outer diameter
    nose: NoseCone | None
    fin_sets: tuple[FinSet, ...]
    recovery: tuple[RecoveryDevice, ...]
    motors: tuple[Motor, ...]
    configurations: tuple[Configuration, ...]
    simulations: tuple[Simulation, ...]
    mass: ComponentMass
    pods: tuple[str, ...]  # pod sets and side boosters (not read)
    clusters: tuple[str, ...]  # motor mounts with more than one motor
    ignored: tuple[str, ...]  # components of kinds this reader does not place
    notes: tuple[str, ...]
