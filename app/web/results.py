"""The results page's data: one plan -> the API's answer, its figures and its tables.

:func:`build_results` runs in the simulation runner (CPU work). The page and its JSON twin
both come from the same :class:`Results`: ``answer`` is exactly what ``POST /api/v1/assess``
answers for the plan (the same service, the same serialisation), and the page only formats
it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from app import __version__, plots
from app.schemas.assess import AssessAnswer
from app.schemas.drift import DriftAnswer
from app.schemas.plan import Plan
from app.services import assess as assess_service
from app.services import convert
from app.services.ballistic import MotorLookup
from app.units import ALTITUDE_TO_M, FT, SPEED_TO_MS, SQ_INCH
from app.web import datetimes, forms
from app.web.flight_inputs import whole_flight_rows
from app.web.unitsys import Units

STATUS_WORDS = {
    "go": ("GO", "The rules allow this flight."),
    "no_go": ("NO GO", "Do not launch: a rule forbids this flight."),
    "judgement": ("RSO JUDGEMENT", "The rules leave this flight to the RSO's judgement."),
}


@dataclass
class Results:
    plan: Plan
    answer: dict[str, Any]
    figures: dict[str, plots.Figure] = field(default_factory=dict)
    map_figure: plots.Figure | None = None
    features: list[plots.FeatureLocal] = field(default_factory=list)

    @property
    def drift(self) -> dict[str, Any]:
        drift: dict[str, Any] = self.answer.get("drift") or {}
        return drift

    @property
    def ballistic(self) -> dict[str, Any] | None:
        return self.answer.get("ballistic")

    @property
    def warnings(self) -> list[str]:
        """The answer's warnings and the drift's, each once, in order."""
        # An assess answer repeats the drift's warnings in its own list (prefixed "drift:").
        return list(dict.fromkeys(self.answer.get("warnings") or []))

    def context(self) -> dict[str, Any]:
        decision = self.answer.get("decision")
        status = (decision or {}).get("status")
        words, meaning = STATUS_WORDS.get(status or "", ("NO DECISION", ""))
        return {
            "active": "form",
            "plan": self.plan,
            "plan_json": self.plan.model_dump_json(exclude_none=True),
            "answer": self.answer,
            "drift": self.drift,
            "ballistic": self.ballistic,
            "zones": self.answer.get("zones"),
            "decision": decision,
            "status": status or "none",
            "status_words": words,
            "status_meaning": meaning,
            "figures": self.figures,
            "figure_names": list(self.figures),
            "map_figure": self.map_figure,
            "has_map": self.plan.site.has_coordinates,
            # In the page's units (``u``, which the page adds): called by the template.
            "input_rows": partial(input_rows, self.plan),
            "wind_rows_in": partial(wind_rows, self.plan),
            "model_version": self.drift.get("model_version") or __version__,
            "app_version": __version__,
            "seed": self.drift.get("seed", self.plan.simulation.seed),
            "samples": self.drift.get("samples", self.plan.simulation.samples),
            "warnings": self.warnings,
            "fmt": fmt,
            "zone_size": zone_size,
            "form_words": forms.in_form_words,
            "edge_distances": edge_distances(self.answer, self.features),
            "declination": self.declination,
            "magnetic": self.magnetic,
        }

    @property
    def declination(self) -> Any:
        """The WMM declination at the site on the launch day (today without a launch
        time); None without coordinates or outside the model's span."""
        site = self.plan.site
        if not site.has_coordinates:
            return None
        from app.services.magnetic import declination

        assert site.lat is not None and site.lon is not None
        return declination(site.lat, site.lon, self.plan.flight.launch_time)

    def magnetic(self, true_deg: float) -> str:
        """A true bearing's magnetic twin, as a page shows it ("" without a declination)."""
        from app.services.magnetic import magnetic_bearing

        d = self.declination
        return "" if d is None else f"{magnetic_bearing(true_deg, d):03.0f}° magnetic"


def fmt(value: Any, digits: int = 0, unit: str = "") -> str:
    """A number for a table: thousands separated, fixed decimals, unit after a space."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, int | float):
        return str(value)
    text = f"{value:,.{digits}f}"
    return f"{text} {unit}".strip()


def zone_size(zone: dict[str, Any] | None) -> str:
    """A zone's size in words: "r 4.21 km" for a circle, the axes for the green ellipse."""
    if not zone:
        return "–"
    if zone.get("radius_m") is not None:
        return f"r {float(zone['radius_m']) / 1000:.2f} km"
    ellipse = zone.get("ellipse") or {}
    if "semi_major_m" in ellipse:
        major_km = float(ellipse["semi_major_m"]) / 1000
        minor_km = float(ellipse["semi_minor_m"]) / 1000
        return f"{major_km:.2f} × {minor_km:.2f} km"
    return "–"


EDGE_KINDS = {"dwelling": ("dwelling", "populated_area"), "road": ("road",)}


def landing_area(answer: dict[str, Any]) -> Any:
    """The green zone (the landing area the decision used) as a shapely polygon in local
    metres, or None when the answer has none."""
    green = (answer.get("zones") or {}).get("green") or {}
    geometry = green.get("geometry_local")
    if geometry:
        return shapely.geometry.shape(geometry)
    ellipse = green.get("ellipse")
    if ellipse:
        east, north = plots.ellipse_xy(
            float(ellipse["center_east_m"]),
            float(ellipse["center_north_m"]),
            float(ellipse["semi_major_m"]),
            float(ellipse["semi_minor_m"]),
            float(ellipse["major_axis_bearing_deg"]),
        )
        return shapely.Polygon(np.column_stack([east, north]))
    return None


def _feature_shape(xy: NDArray[np.float64]) -> Any:
    """A feature's rows (parts split by NaN rows) as a shapely geometry: a point, lines,
    or polygons for closed rings (so a landing area inside a village is at 0 m from it)."""
    parts: list[Any] = []
    gaps = ~np.isfinite(xy).all(axis=1)
    for chunk in np.split(xy, np.flatnonzero(gaps)):
        chunk = chunk[np.isfinite(chunk).all(axis=1)]
        if len(chunk) == 1:
            parts.append(shapely.Point(chunk[0]))
        elif len(chunk) >= 4 and np.allclose(chunk[0], chunk[-1]):
            parts.append(shapely.Polygon(chunk))
        elif len(chunk) >= 2:
            parts.append(shapely.LineString(chunk))
    if not parts:
        return None
    return parts[0] if len(parts) == 1 else shapely.GeometryCollection(parts)


def edge_distances(
    answer: dict[str, Any], features: list[plots.FeatureLocal]
) -> dict[str, tuple[str, float]]:
    """The nearest dwelling (or populated area) and road to the landing area's edge:
    ``{"dwelling": (name, metres), "road": (name, metres)}``, 0 m when one is inside it
    (shapely's planar distance, in the site's local metres). Kinds with no feature are left
    out."""
    area = landing_area(answer)
    if area is None or not features:
        return {}
    out: dict[str, tuple[str, float]] = {}
    for key, kinds in EDGE_KINDS.items():
        best: tuple[str, float] | None = None
        for feature in features:
            if feature["kind"] not in kinds:
                continue
            shape = _feature_shape(np.asarray(feature["xy"], dtype=np.float64))
            if shape is None:
                continue
            metres = float(area.distance(shape))
            if best is None or metres < best[1]:
                best = (feature["name"] or key, metres)
        if best is not None:
            out[key] = best
    return out


# --- building -------------------------------------------------------------------------


def build_results(
    plan: Plan,
    motors: MotorLookup | None = None,
    *,
    with_map: bool = False,
    units: Units | None = None,
) -> Results:
    """Run the plan through the assess service and build everything the page draws.

    The map figure (lon/lat of every landing point) is built only for the map view that
    draws it (``with_map``), and only when the site has coordinates. The figures speak the
    page's ``units`` (metric without them); the answer stays SI.
    """
    typed = assess_service.run(plan, motors=motors)
    answer: dict[str, Any] = typed.model_dump(mode="json")
    features = features_local(plan)
    results = Results(plan=plan, answer=answer, features=features)
    results.figures = figures_for(plan, typed, features, units)
    if with_map and plan.site.has_coordinates:
        results.map_figure = map_for(plan, typed, features, units)
    return results


def _offset(plan: Plan) -> tuple[float, float]:
    return plan.flight.apogee_offset_east_m, plan.flight.apogee_offset_north_m


def figures_for(
    plan: Plan,
    answer: AssessAnswer,
    features: list[plots.FeatureLocal],
    units: Units | None = None,
) -> dict[str, plots.Figure]:
    """The page's figures; ``features`` are the plan's site features (:func:`features_local`)."""
    zones = plots.zones_figure(
        answer, apogee_offset_m=_offset(plan), features_local=features, units=units
    )
    close_up = plots.landing_close_up(zones, answer, features_local=features, units=units)
    figures: dict[str, plots.Figure] = {"zones": zones, "landing": close_up}
    wind = wind_figures(plan, answer.drift, units)
    if wind is not None:
        figures["wind_speed"], figures["wind_heading"] = wind
    descent = plots.descent_figures(answer.drift, units)
    if descent is not None:
        figures["descent_time"], figures["descent_speed"] = descent
    ballistic = answer.ballistic
    if ballistic is not None:
        dwelling = answer.nearest_dwelling_m or plan.site.distance_to_nearest_dwelling_m
        curve = plots.range_figure(
            ballistic,
            launch_angle_deg=plan.flight.launch_angle_or_vertical_deg,
            dwelling_m=dwelling,
            units=units,
        )
        if curve is not None:
            figures["range"] = curve
    return figures


def wind_figures(
    plan: Plan, drift: DriftAnswer | None, units: Units | None = None
) -> tuple[plots.Figure, plots.Figure] | None:
    if drift is None or not drift.wind_profile:
        return None
    used, levels = drift.wind_profile, drift.inputs.wind_levels

    def column(values: list[float]) -> NDArray[np.float64]:
        return np.array(values, dtype=np.float64)

    heights = column([row.altitude_m_amsl for row in used])
    speed, heading = plots.wind_figures(
        heights,
        column([row.speed_ms for row in used]),
        column([row.direction_deg for row in used]),
        column([lv.altitude_m_amsl for lv in levels]),
        column([lv.speed_ms for lv in levels]),
        column([lv.direction_deg for lv in levels]),
        site_elevation_m=drift.inputs.site_elevation_m,
        apogee_m_amsl=drift.inputs.apogee_m_amsl,
        units=units,
    )
    if plan.wind is not None and plan.wind.members:
        profiles, _weights = convert.member_profiles_from_plan(plan)
        winds = [p.at(heights) for p in profiles]
        plots.add_member_profiles(
            speed,
            heading,
            heights,
            np.vstack([w.speed_ms for w in winds]),
            np.vstack([w.direction_from_deg for w in winds]),
            units,
        )
    return speed, heading


def _projection(plan: Plan) -> Any:
    from app.physics.projection import SiteProjection

    assert plan.site.lat is not None and plan.site.lon is not None
    return SiteProjection(plan.site.lat, plan.site.lon)


def _geometry_xy(geometry: Any) -> NDArray[np.float64]:
    """East/north rows of a shapely geometry, NaN rows between its parts (outer rings)."""
    blocks: list[NDArray[np.float64]] = []
    gap = np.full((1, 2), np.nan)
    for part in shapely.get_parts(geometry):
        ring = part.exterior if part.geom_type == "Polygon" else part
        blocks += [shapely.get_coordinates(ring), gap]
    return np.concatenate(blocks[:-1]) if blocks else np.empty((0, 2))


def features_local(plan: Plan) -> list[plots.FeatureLocal]:
    """The plan's site features in local metres (lon/lat through the site's projection)."""
    if not plan.features or not plan.features.get("features"):
        return []
    from app.formats.geojson import parse_features

    projection = _projection(plan) if plan.site.has_coordinates else None
    parsed = parse_features(plan.features, projection)
    return [
        plots.FeatureLocal(kind=f.kind, name=f.name, xy=_geometry_xy(f.geometry)) for f in parsed
    ]


def map_for(
    plan: Plan,
    answer: AssessAnswer,
    features: list[plots.FeatureLocal],
    units: Units | None = None,
) -> plots.Figure:
    projection = _projection(plan)
    assert plan.site.lat is not None and plan.site.lon is not None
    return plots.map_figure(
        answer,
        plan.site.lat,
        plan.site.lon,
        projection.to_lonlat,
        apogee_offset_m=_offset(plan),
        features_local=features,
        units=units,
    )


# --- the tables of inputs (the data pack) -----------------------------------------------


def _chute_words(plan: Plan, which: str, u: Units) -> str:
    chute = getattr(plan.rocket, which)
    if chute is None:
        return "none"
    if chute.way == "size":
        assert chute.diameter_m is not None
        if chute.diameter_m <= 0:  # diameter 0 is no canopy: the body and fins tumble
            return "none (diameter 0): the body and fins fall on their own drag"
        return f"{u.small(chute.diameter_m)}, Cd {chute.cd:g}"
    if chute.way == "cd_area":
        area = chute.cd_area_m2 / FT**2 if u.us else chute.cd_area_m2
        return f"CdS {area:,.3g} {'sq ft' if u.us else 'm²'}"
    if chute.way == "rate":
        assert chute.descent_rate_ms is not None
        return u.speed(chute.descent_rate_ms)
    assert chute.sea_level_descent_rate_ms is not None
    return f"{u.speed(chute.sea_level_descent_rate_ms)} at sea level"


def _coordinates(lat: float, lon: float) -> str:
    """A site's latitude and longitude with their hemispheres ("51.45500° N, 2.58000° W")."""
    return f"{abs(lat):.5f}° {'S' if lat < 0 else 'N'}, {abs(lon):.5f}° {'W' if lon < 0 else 'E'}"


def input_rows(plan: Plan, u: Units | None = None) -> list[tuple[str, str]]:
    """The plan's inputs in the page's units (US without ``u``)."""
    u = u or Units("us")
    s, r, f, a, sim = plan.site, plan.rocket, plan.flight, plan.atmosphere, plan.simulation
    where = _coordinates(s.lat, s.lon) if s.lat is not None and s.lon is not None else None
    fin = f"{r.fin_area_m2 / SQ_INCH:,.3g} sq in" if u.us else f"{r.fin_area_m2 * 1e4:,.3g} cm²"
    rows = [
        (
            "Site",
            f"{s.name} ({where or 'no coordinates'}), elevation {u.height(s.elevation_m)} AMSL",
        ),
        (
            "Nearest dwelling",
            u.distance(s.distance_to_nearest_dwelling_m)
            if s.distance_to_nearest_dwelling_m is not None
            else "not given"
            + (": measured from the site's mapped dwellings" if plan.features else ""),
        ),
        ("Rocket", f"{r.name or 'unnamed'}: {u.mass(r.dry_mass_kg)} without propellant"),
        (
            "Body",
            f"{u.small(r.body_diameter_m)} x {u.small(r.body_length_m)}, one fin {fin}",
        ),
        ("Drogue", _chute_words(plan, "drogue", u)),
        ("Main", _chute_words(plan, "main", u)),
        (
            "Apogee",
            "flown (see the flight table)"
            if f.apogee_m_agl is None
            else f"{u.height(f.apogee_m_agl)} AGL",
        ),
        (
            "Main deployment",
            "at apogee" if f.main_deploy_m_agl is None else f"{u.height(f.main_deploy_m_agl)} AGL",
        ),
        (
            "Launch angle",
            (
                f"{f.launch_angle_deg:g} deg from vertical"
                if f.launch_angle_deg is not None
                else "not given (vertical assumed)"
            )
            + f", toward {f.launch_azimuth_deg:03.0f}° true",
        ),
        ("Launch time", f"{datetimes.shown(f.launch_time)} UTC" if f.launch_time else "not given"),
        (
            "Atmosphere",
            f"sea-level density {a.rho0_kgm3:g} kg/m³, sea-level temperature {a.t0_k:g} K "
            f"({a.t0_k - 273.15:.1f} °C), lapse rate {a.lapse_k_per_m * 1000:g} K/km, "
            f"gas constant {a.r_j_per_kgk:g} J/(kg·K), gravity {a.g_ms2:g} m/s² "
            f"(SI, as the model uses them)",
        ),
        (
            "Simulation",
            f"{sim.samples:,} samples, seed {sim.seed}, layers {u.height(sim.layer_m)}, "
            f"{sim.error_model} errors",
        ),
    ]
    return rows + whole_flight_rows(plan, u)


def wind_rows(plan: Plan, u: Units | None = None) -> dict[str, Any] | None:
    """The plan's wind levels in the page's units (as typed without ``u``)."""
    wind = plan.wind
    if wind is None:
        return None
    alt_unit: str
    if u is None:
        alt_unit, speed_unit = wind.altitude_unit, forms.SPEED_LABELS[wind.speed_unit]
        levels = [(fmt(lv.altitude), lv.speed, f"{lv.speed:g}") for lv in wind.levels]
    else:
        alt_to_m, speed_to_ms = ALTITUDE_TO_M[wind.altitude_unit], SPEED_TO_MS[wind.speed_unit]
        alt_unit, speed_unit = u.height_unit, u.wind_unit
        levels = [
            (
                u.height_number(lv.altitude * alt_to_m),
                lv.speed,
                u.wind_number(lv.speed * speed_to_ms),
            )
            for lv in wind.levels
        ]
    return {
        "altitude_unit": alt_unit,
        "speed_unit": speed_unit,
        "direction": wind.direction,
        "source": wind.source,
        "levels": [
            (alt, f"{lv.direction_deg:03.0f}", "VRB" if lv.variable else "", speed)
            for (alt, _raw, speed), lv in zip(levels, wind.levels, strict=True)
        ],
    }
