"""`robosim joints`: the settable joints of a robot with type, axis, limits, unit,
and warnings about limits that refuse values (reversed or zero-width)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

from ..errors import Diagnostic, Pos
from ..sources.source import RobotSource
from . import multidof
from .layer import Kinematics


def joints_rows(kin: Kinematics, degrees: bool) -> list[dict]:
    """One row per settable joint, in .npy batch column order. `limits` are in
    `unit` (None for unbounded joints), `axis` a unit vector in the joint's frame;
    `limits_problem` is "reversed", "zero width" or None; `home` (in `unit`) the
    value a command given no -j uses (`Kinematics.home`)."""
    rows = []
    homes = kin.user_values(kin.home(), degrees)  # where a command given no -j puts them
    for j in kin.settable:
        limits = None
        if j.lower is not None and j.upper is not None:
            limits = [j.user_value(j.lower, degrees), j.user_value(j.upper, degrees)]
        rows.append(
            {
                "name": j.name,
                "type": j.kind,
                "axis": list(j.axis) if j.axis else None,
                "limits": limits,
                "unit": j.unit(degrees),
                "limits_problem": j.limits_problem,
                "home": homes[j.name],
            }
        )
        if kin.loops is not None and j.name in kin.loops.loops.driven:
            rows[-1]["driven"] = True
    return rows


# Pinocchio's joint models that URDF (and programs) can give, by URDF's name.
MULTI_DOF_KINDS = {
    "JointModelFreeFlyer": "floating",
    "JointModelPlanar": "planar",
    "JointModelSpherical": "spherical",
    "JointModelSphericalZYX": "spherical",
    "JointModelTranslation": "translation",
}
# What the position coordinates (q) of these joints are, as Pinocchio orders them.
POSITION_COORDINATES = {
    "floating": "x y z in m, a unit quaternion qx qy qz qw",
    "planar": "x y in m in the joint frame's x-y plane, an angle about z as cos sin",
}


def velocity_kinds(kin: Kinematics) -> list[str]:
    """'translation' or 'rotation' for each velocity coordinate (nv), from the
    joint's motion subspace: a coordinate that turns the child is a rotation (its
    generalized force is a torque, N·m), one that only moves it a translation (a
    force, N). A floating joint has 3 of each (x y z, then about x y z), a planar
    joint 2 translations and 1 rotation."""
    model = kin.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    kinds = ["translation"] * model.nv
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        motion = np.asarray(data.joints[jid].S, float).reshape(6, -1)
        for k in range(j.nv):
            if np.any(motion[3:, k] != 0):
                kinds[j.idx_v + k] = "rotation"
    return kinds


def multi_dof_rows(kin: Kinematics) -> list[dict]:
    """The joints of several coordinates (floating, planar...), which take no
    --joint value and stay at home: their kind, nq, nv, and what the
    coordinates are."""
    kinds = velocity_kinds(kin)
    rows = []
    for j in kin.joints:
        if j.kind != "other":
            continue
        shortname = kin.model.joints[kin.model.getJointId(j.name)].shortname()
        kind = MULTI_DOF_KINDS.get(shortname, shortname.removeprefix("JointModel").lower())
        own = kinds[j.idx_v : j.idx_v + j.nv]
        moves = [
            f"{n} {what}{'s' if n != 1 else ''}"
            for what in ("translation", "rotation")
            if (n := own.count(what))
        ]
        rows.append(
            {
                "name": j.name,
                "type": kind,
                "nq": j.nq,
                "nv": j.nv,
                "position": POSITION_COORDINATES.get(kind),
                "velocity": ", ".join(moves),
                "value": _value_form(kin, j.name),
            }
        )
    for md in multidof.joints(kin):  # a ball: three continuous joints in the URDF
        if md.kind == "ball":
            x, y, z = (f"{md.name}_ball_{a}" for a in "xyz")
            rows.append(
                {
                    "name": md.name,
                    "type": "ball",
                    "nq": 6,
                    "nv": 3,
                    "position": f"the continuous joints {x} {y} {z}, each as cos sin",
                    "velocity": "3 rotations",
                    "value": md.form(),
                }
            )
    return rows


def _value_form(kin: Kinematics, name: str) -> str | None:
    """What `fk -j NAME="..."` takes for a planar or floating joint: 'x y (m) theta
    (deg)'; None for the joints no -j value sets."""
    md = multidof.find(kin, name)
    return None if md is None else md.form()


def limit_warnings(kin: Kinematics, src: RobotSource, degrees: bool) -> list[Diagnostic]:
    """A warning for each joint whose limits refuse values (reversed: every value;
    zero width: all but one), at its <limit> element's line in a URDF file.
    Reversed limits were said already, for every command: a URDF's when it loaded
    (`urdf_diagnostics.reversed_limit_warnings`), a program's when it compiled, at
    its `limits` slot (model.joints)."""
    out = []
    for j in kin.settable:
        if j.limits_problem is None or j.lower is None or j.upper is None:
            continue
        if j.limits_problem == "reversed":
            continue
        unit = j.unit(degrees)
        lo, hi = j.user_value(j.lower, degrees), j.user_value(j.upper, degrees)
        limit, pos = _limit_element(src, j.name)
        default = (
            " (URDF's default: its <limit> gives no lower and upper)"
            if limit is not None and limit.get("lower") is None and limit.get("upper") is None
            else ""
        )
        message = (
            f"joint '{j.name}' has limits {lo:g} .. {hi:g} {unit}{default}: "
            f"{j.limits_text(degrees)}; values for it are refused unless --no-limits"
        )
        out.append(Diagnostic("warning", message, pos))
    return out


def _limit_element(src: RobotSource, joint: str) -> tuple[ET.Element | None, Pos | None]:
    """The joint's <limit> element and, for a URDF file, where it is."""
    from ..sources.urdf_xml import element_positions, top_element

    try:
        root, positions = element_positions(src.urdf_text)
    except ET.ParseError:
        return None, None
    el = top_element(root, "joint", joint)
    if el is None:
        return None, None
    limit = el.find("limit")
    if src.urdf_file is None:
        return limit, None
    line, col = positions[limit if limit is not None else el]
    return limit, Pos(str(src.urdf_file), line, col)
