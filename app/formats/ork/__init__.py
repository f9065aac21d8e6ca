"""OpenRocket design files (.ork): the rocket, its recovery, motors and stored simulations.

An .ork file is an XML document ``<openrocket version="1.x" creator="OpenRocket ...">``
holding ``<rocket>`` (a tree of components under ``<subcomponents>``), ``<simulations>``
and document preferences. OpenRocket writes it as a ZIP archive with the XML in an entry
``rocket.ork`` (plus decal images); older releases wrote it GZIP-compressed, and a plain
XML file is read too. Every value in the file is SI (metres, kilograms, seconds), except
the launch rod angle and direction (degrees) and wind directions (radians).

What is read here (element names are OpenRocket's, from its file writer
``OpenRocketSaver`` / ``RocketComponentSaver`` and loader ``DocumentConfig``, file versions
1.0 to 1.11):

* the component tree: ``stage``, ``nosecone`` / ``transition`` / ``bodytube`` (external
  body components, laid one after the other), fin sets (``trapezoidfinset``,
  ``ellipticalfinset``, ``freeformfinset`` with ``<finpoints>``), internal components
  (``innertube``, ``centeringring``, ``bulkhead``, ``engineblock``, ``tubecoupler``,
  ``launchlug``, ``masscomponent``, ``shockcord``), recovery devices (``parachute``,
  ``streamer``), each placed by ``<axialoffset method=...>`` (file versions >= 1.8) or
  ``<position type=...>`` (all versions) relative to its parent;
* mass overrides ``<overridemass>`` / ``<overridecg>`` with ``<overridesubcomponents>``
  (before 1.8) or ``<overridesubcomponentsmass>`` / ``<overridesubcomponentscg>``;
* motor configurations (``<motorconfiguration configid= default=>`` on the rocket) and
  the motors of each mount (``<motormount><motor configid=...>`` with designation,
  manufacturer, delay and, when the file embeds it, ``<thrustcurvepoint>t,F,cg,m``);
* per-configuration deployment (``<deploymentconfiguration configid=...>``);
* stored simulations: ``<conditions>`` (launch rod, site, wind) and ``<flightdata>``
  (summary figures and the ``<databranch types="Time,Altitude,...">`` columns).

Nothing here knows of plans or pydantic: :func:`read_ork` returns frozen dataclasses in SI
and the service (app/services/ork/) makes the plan fragment. A file that cannot be read
raises :class:`OrkError` (or :class:`OrkTooLarge`, for a file that unpacks past the cap)
saying what is wrong.

Safety: the XML is parsed with defusedxml, which refuses DTDs and entity declarations (no
billion-laughs expansion, no external entities); the unpacked size is capped
(:data:`MAX_UNPACKED_BYTES`) by reading at most cap + 1 bytes from the decompressor, so a
ZIP whose header declares 2 GB, or a gzip bomb, stops at the cap instead of filling memory.

One module per job: :mod:`~.model` (the result), :mod:`~.archive` (unpacking, the safe
parse), :mod:`~.values` (small readers), :mod:`~.shapes`, :mod:`~.tree` (the layout),
:mod:`~.masses`, :mod:`~.parts` (motors, recovery, fins, configurations) and
:mod:`~.simulations`; :func:`read_ork` puts them together.
"""

from __future__ import annotations

import numpy as np

from app.formats.ork.archive import parse_xml, unpack
from app.formats.ork.masses import weigh
from app.formats.ork.model import (
    MAX_UNPACKED_BYTES,
    PARACHUTE_AUTO_CD,
    POD_TAGS,
    STREAMER_MAX_AUTO_CD,
    SUPPORTED_MINOR_VERSIONS,
    Branch,
    ComponentMass,
    Conditions,
    Configuration,
    Deployment,
    FinSet,
    Motor,
    NoseCone,
    OrkDesign,
    OrkError,
    OrkTooLarge,
    RecoveryDevice,
    Simulation,
    WindLevel,
)
from app.formats.ork.parts import read_configurations, read_fin_sets, read_motors, read_recovery
from app.formats.ork.shapes import equivalent_trapezoid, nose_profile
from app.formats.ork.simulations import read_simulations, read_version
from app.formats.ork.tree import layout_stage, walk_placed
from app.formats.ork.values import MAX_MAGNITUDE, child_number, child_text, children_of, name_of

__all__ = [
    "Branch",
    "ComponentMass",
    "Conditions",
    "Configuration",
    "Deployment",
    "FinSet",
    "MAX_MAGNITUDE",
    "MAX_UNPACKED_BYTES",
    "Motor",
    "NoseCone",
    "OrkDesign",
    "OrkError",
    "OrkTooLarge",
    "PARACHUTE_AUTO_CD",
    "RecoveryDevice",
    "STREAMER_MAX_AUTO_CD",
    "SUPPORTED_MINOR_VERSIONS",
    "Simulation",
    "WindLevel",
    "equivalent_trapezoid",
    "nose_profile",
    "parse_xml",
    "read_ork",
    "unpack",
]


def read_ork(data: bytes, max_bytes: int = MAX_UNPACKED_BYTES) -> OrkDesign:
    """Read an OpenRocket file (ZIP, GZIP or plain XML bytes) into an :class:`OrkDesign`.

    Only the first stage (OpenRocket's stage 0, the sustainer at the top) is measured and
    weighed; the other stages are counted and named. Pods and side boosters are listed and
    not read.
    """
    root = parse_xml(unpack(data, max_bytes))
    version, minor, notes = read_version(root)
    rocket = root.find("rocket")
    if rocket is None:
        raise OrkError("no <rocket> element: not an OpenRocket design")
    stages = [c for c in children_of(rocket) if c.tag == "stage"]
    if not stages:
        raise OrkError("the rocket has no stage (no <stage> under <rocket><subcomponents>)")
    ignored: list[str] = []
    sustainer = layout_stage(stages[0], 0.0, ignored)
    if sustainer.length <= 0:
        raise OrkError(
            f"stage '{name_of(stages[0])}' has no nose cone, transition or body tube with a length"
        )
    body_tubes = [n for n in walk_placed(sustainer) if n.elem.tag == "bodytube" and n.outer_radius]
    radii = [n.outer_radius for n in body_tubes if n.outer_radius is not None]
    nose_node = next((n for n in sustainer.children if n.elem.tag == "nosecone"), None)
    nose = None
    if nose_node is not None:
        nose = NoseCone(
            shape=(child_text(nose_node.elem, "shape") or "conical").lower(),
            shape_parameter=child_number(nose_node.elem, "shapeparameter"),
            length_m=nose_node.length,
            aft_radius_m=nose_node.outer_radius,
        )
    overrides: list[str] = []
    skipped: list[str] = []
    with np.errstate(all="ignore"):
        mass, cg = weigh(sustainer, None, [], overrides, skipped, minor)
    override_mass = child_number(rocket, "overridemass")
    if override_mass is not None:
        overrides.append(name_of(rocket))
        mass = override_mass
    pods = [
        f"{n.elem.tag} '{name_of(n.elem)}'"
        for n in walk_placed(sustainer)
        if n.elem.tag in POD_TAGS
    ]
    motors = read_motors(sustainer)
    clusters = sorted(
        {f"{m.mount_name} ({m.cluster_count} motors)" for m in motors if m.cluster_count > 1}
    )
    return OrkDesign(
        version=version,
        creator=root.get("creator"),
        rocket_name=child_text(rocket, "name"),
        stage_names=tuple(name_of(s) for s in stages),
        overall_length_m=sustainer.length,
        max_body_diameter_m=2 * max(radii) if radii else None,
        nose=nose,
        fin_sets=tuple(read_fin_sets(sustainer)),
        recovery=tuple(read_recovery(sustainer)),
        motors=tuple(motors),
        configurations=tuple(read_configurations(rocket)),
        simulations=tuple(read_simulations(root)),
        mass=ComponentMass(
            mass_kg=mass,
            cg_from_nose_m=cg,
            overrides=tuple(overrides),
            not_weighed=tuple(skipped),
        ),
        pods=tuple(pods),
        clusters=tuple(clusters),
        ignored=tuple(ignored),
        notes=tuple(notes),
    )
