"""The MJCF text of a spec, every number as the spec holds it.

`MjSpec.to_xml()` writes numbers to 6 significant digits (a mass of 4.970684 kg is
written 4.97068) and writes a full inertia as its principal axes, so the file would
not read back to the model robosim built. Here the spec's own XML is kept, element
for element, and each number that robosim set is written again from the spec, in
the shortest text that reads back to the same double; a full inertia is written as
`fullinertia`, as it was given. Elements are matched by name (robosim names every
body, joint, geom, mesh, material, actuator, equality, site and keyframe)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable
from typing import Any

from ..numbers import vec

IDENTITY = (1.0, 0.0, 0.0, 0.0)


def _set(el: ET.Element, attr: str, values: Iterable[float], default: tuple | None = None) -> None:
    values = tuple(float(x) for x in values)
    if default is not None and values == default and attr not in el.attrib:
        return  # MuJoCo's default, which the writer leaves out
    el.set(attr, vec(values))


def _body(el: ET.Element, b: Any) -> None:
    _set(el, "pos", b.pos, (0.0, 0.0, 0.0))
    _set(el, "quat", b.quat, IDENTITY)
    inertial = el.find("inertial")
    if inertial is None:
        return
    _set(inertial, "pos", b.ipos)
    _set(inertial, "mass", [b.mass])
    full = list(b.fullinertia)
    if not any(math.isnan(x) for x in full):
        for attr in ("quat", "diaginertia"):
            inertial.attrib.pop(attr, None)
        _set(inertial, "fullinertia", full)
    else:
        inertial.attrib.pop("quat", None)
        _set(inertial, "diaginertia", b.inertia)


def _joint(el: ET.Element, j: Any) -> None:
    _set(el, "axis", j.axis, (0.0, 0.0, 1.0))
    if "range" in el.attrib:
        _set(el, "range", j.range)
    if "damping" in el.attrib:
        _set(el, "damping", [j.damping[0]])
    if "frictionloss" in el.attrib:
        _set(el, "frictionloss", [j.frictionloss])


SIZES = {"box": 3, "cylinder": 2, "sphere": 1, "plane": 3, "capsule": 2, "ellipsoid": 3}


def _geom(el: ET.Element, g: Any) -> None:
    _set(el, "pos", g.pos, (0.0, 0.0, 0.0))
    _set(el, "quat", g.quat, IDENTITY)
    n = SIZES.get(el.get("type", "sphere"))
    if n is not None and "size" in el.attrib:
        _set(el, "size", list(g.size)[:n])


def _actuator(el: ET.Element, a: Any) -> None:
    for attr in ("ctrlrange", "forcerange"):
        if attr in el.attrib:
            _set(el, attr, getattr(a, attr))
    if "gainprm" in el.attrib:
        _set(el, "gainprm", [a.gainprm[0]])
    if "biasprm" in el.attrib:
        _set(el, "biasprm", list(a.biasprm)[:3])


def _site(el: ET.Element, s: Any) -> None:
    _set(el, "pos", s.pos, (0.0, 0.0, 0.0))
    _set(el, "quat", s.quat, IDENTITY)


def _key(el: ET.Element, k: Any) -> None:
    if "qpos" in el.attrib:
        _set(el, "qpos", k.qpos)


def _equality(el: ET.Element, e: Any) -> None:
    if "polycoef" in el.attrib:
        _set(el, "polycoef", list(e.data)[:5])


def exact_xml(spec: Any) -> str:
    """spec.to_xml(), each number robosim set written back to the double."""
    root = ET.fromstring(spec.to_xml(), ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    fixes: dict[str, tuple[dict[str, Any], Callable[[ET.Element, Any], None]]] = {
        "body": ({b.name: b for b in spec.bodies}, _body),
        "joint": ({j.name: j for j in spec.joints}, _joint),
        "geom": ({g.name: g for g in spec.geoms}, _geom),
        "general": ({a.name: a for a in spec.actuators}, _actuator),
        "joint_equality": ({e.name: e for e in spec.equalities}, _equality),
        "site": ({s.name: s for s in spec.sites}, _site),  # closures' (mjcf_closures)
        "key": ({k.name: k for k in spec.keys}, _key),
    }
    for el in root.iter():
        known = fixes.get(
            el.tag if el.tag != "joint" or el.get("joint1") is None else "joint_equality"
        )
        name = el.get("name")
        if known is not None and name is not None and name in known[0]:
            known[1](el, known[0][name])
    for mesh in root.iter("mesh"):
        m = next((x for x in spec.meshes if x.name == mesh.get("name")), None)
        if m is not None and "scale" in mesh.attrib:
            _set(mesh, "scale", m.scale)
    for material in root.iter("material"):
        m = next((x for x in spec.materials if x.name == material.get("name")), None)
        if m is not None and "rgba" in material.attrib:
            _set(material, "rgba", m.rgba)
    for camera in root.iter("camera"):
        c = next((x for x in spec.cameras if x.name == camera.get("name")), None)
        if c is not None:
            _set(camera, "pos", c.pos, (0.0, 0.0, 0.0))
            _set(camera, "quat", c.quat, IDENTITY)
    compiler = root.find("compiler")
    if compiler is not None and spec.compiler.balanceinertia:  # to_xml leaves it out
        compiler.set("balanceinertia", "true")
    option = root.find("option")
    if option is not None and "timestep" in option.attrib:
        _set(option, "timestep", [spec.option.timestep])
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"
