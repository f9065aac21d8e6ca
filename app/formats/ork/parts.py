"""Motors, recovery devices, fin sets and the motor configurations of the rocket."""

from __future__ import annotations

from xml.etree.ElementTree import Element

from app.formats.ork.masses import count_in_cluster
from app.formats.ork.model import (
    FIN_TAGS,
    RECOVERY_TAGS,
    Configuration,
    Deployment,
    FinSet,
    Motor,
    RecoveryDevice,
)
from app.formats.ork.shapes import equivalent_trapezoid, fin_planform, polygon_area
from app.formats.ork.tree import Placed, walk_placed
from app.formats.ork.values import child_number, child_text, material_density, name_of, number_in

# --- motors, recovery, configurations ------------------------------------------------------


def read_motors(node: Placed) -> list[Motor]:
    out: list[Motor] = []
    for item in walk_placed(node):
        mount = item.elem.find("motormount")
        if mount is None:
            continue
        overhang = child_number(mount, "overhang") or 0.0
        aft_end = item.x_top + item.length + overhang
        count = count_in_cluster(item.elem) if item.elem.tag == "innertube" else 1
        for motor in mount.findall("motor"):
            config_id = motor.get("configid") or ""
            delay_text = (child_text(motor, "delay") or "").lower()
            curve = []
            for point in motor.findall("thrustcurvepoint"):
                values = [number_in(v) for v in (point.text or "").split(",")]
                if len(values) == 4 and all(v is not None for v in values):
                    t, f, cg, m = (float(v) for v in values if v is not None)
                    curve.append((t, f, cg, m))
            out.append(
                Motor(
                    config_id=config_id,
                    designation=child_text(motor, "designation"),
                    manufacturer=child_text(motor, "manufacturer"),
                    diameter_m=child_number(motor, "diameter"),
                    length_m=child_number(motor, "length"),
                    delay_s=None if delay_text in {"", "none"} else number_in(delay_text),
                    plugged=delay_text == "none",
                    thrust_curve=tuple(curve),
                    aft_end_from_nose_m=aft_end,
                    mount_name=name_of(item.elem),
                    cluster_count=count,
                )
            )
    return out


def _deployment(elem: Element) -> Deployment:
    return Deployment(
        event=(child_text(elem, "deployevent") or "ejection").lower(),
        altitude_m=child_number(elem, "deployaltitude"),
        delay_s=child_number(elem, "deploydelay"),
    )


def read_recovery(node: Placed) -> list[RecoveryDevice]:
    out = []
    for item in walk_placed(node):
        elem = item.elem
        if elem.tag not in RECOVERY_TAGS:
            continue
        by_config = {
            conf.get("configid") or "": _deployment(conf)
            for conf in elem.findall("deploymentconfiguration")
        }
        cd_text = child_text(elem, "cd")
        out.append(
            RecoveryDevice(
                name=name_of(elem),
                kind=elem.tag,
                diameter_m=child_number(elem, "diameter") if elem.tag == "parachute" else None,
                strip_length_m=child_number(elem, "striplength"),
                strip_width_m=child_number(elem, "stripwidth"),
                cd=None if cd_text is None or cd_text.lower() == "auto" else number_in(cd_text),
                surface_density_kgm2=material_density(elem),
                deployment=_deployment(elem),
                by_configuration=by_config,
            )
        )
    return out


def read_fin_sets(stage: Placed) -> list[FinSet]:
    tail = stage.x_top + stage.length
    out = []
    for item in walk_placed(stage):
        elem = item.elem
        if elem.tag not in FIN_TAGS:
            continue
        planform = fin_planform(elem)
        if planform is None:
            continue
        points, length = planform
        area, cx = polygon_area(points)
        count = int(child_number(elem, "fincount") or child_number(elem, "instancecount") or 1)
        zeroed = False
        if elem.tag == "trapezoidfinset":
            root = child_number(elem, "rootchord") or 0.0
            tip = child_number(elem, "tipchord") or 0.0
            span = child_number(elem, "height") or 0.0
            sweep = child_number(elem, "sweeplength") or 0.0
        else:
            ys = [p[1] for p in points]
            span = max(ys) - min(ys)
            root_pts = [p[0] for p in points if abs(p[1] - min(ys)) < 1e-9]
            root = (max(root_pts) - min(root_pts)) if len(root_pts) >= 2 else length
            if elem.tag == "ellipticalfinset":
                root = child_number(elem, "rootchord") or length
            root, tip, sweep, zeroed = equivalent_trapezoid(area, span, root, cx)
        trailing = item.x_top + length
        out.append(
            FinSet(
                name=name_of(elem),
                kind=elem.tag,
                fin_count=count,
                root_chord_m=root,
                tip_chord_m=tip,
                span_m=span,
                sweep_m=sweep,
                area_one_m2=area,
                from_tail_m=max(tail - trailing, 0.0),
                top_from_nose_m=item.x_top,
                equivalent=elem.tag != "trapezoidfinset",
                tip_set_to_zero=zeroed,
            )
        )
    return out


def read_configurations(rocket: Element) -> list[Configuration]:
    out = []
    for conf in rocket.findall("motorconfiguration"):
        config_id = conf.get("configid")
        if not config_id:
            continue
        out.append(
            Configuration(
                config_id=config_id,
                name=child_text(conf, "name"),
                default=(conf.get("default") or "").lower() == "true",
            )
        )
    return out
