"""`robosim fk`: one pose as a report (every frame's world pose, an optional
Jacobian) and its three renderings: table, JSON, CSV."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from . import multidof
from .layer import Kinematics
from .transforms import pose_fields


def pose_report(
    kin: Kinematics,
    q: np.ndarray,
    frames: Sequence[str],
    degrees: bool,
    jacobian: str | None,
    given: Mapping[str, float] | None = None,
) -> dict:
    """Every frame's world pose at q, with the units used; `given` joint values
    are echoed as given (no 29.999999999999996 for 30)."""
    names = list(frames) or kin.link_names()
    ids = [kin.frame_id(n) for n in names]
    poses = kin.poses(q, ids)
    report: dict = {
        "units": units(kin, degrees, jacobian is not None),
        "joints": {
            **kin.user_values(q, degrees, given),
            **multidof.user_values(kin, q, degrees, given),
        },
        "links": {n: pose_fields(m) for n, m in zip(names, poses)},
    }
    if kin.loops is not None:
        report["loops"] = loop_report(kin, q)
    if jacobian is not None:
        jac, columns = kin.jacobian(q, kin.frame_id(jacobian)), kin.velocity_names()
        if kin.loops is not None:  # the driven joints' columns, the loops kept closed
            s, columns = kin.loops.velocity_map(q)
            jac = jac @ s
        report["jacobian"] = {
            "frame": jacobian,
            "reference": "LOCAL_WORLD_ALIGNED",
            "columns": columns,
            "matrix": [[float(c) for c in row] for row in jac],
        }
    return report


def loop_report(kin: Kinematics, q: np.ndarray) -> dict:
    """Each closure's residual at q: the distance between the points it joins (m)
    and its largest residual row (m or rad), with the passive joints solved."""
    assert kin.loops is not None
    loops = kin.loops.loops
    r, _ = loops.evaluate(q, jacobian=False)
    out = {}
    for k, c in enumerate(loops.closures):
        rows = r[6 * k : 6 * k + 6]
        out[c.name] = {
            "type": c.type,
            "gap": float(np.linalg.norm(rows[:3])),
            "residual": float(np.abs(rows).max()),
        }
    return {"closures": out, "passive": loops.passive}


def units(kin: Kinematics, degrees: bool, jacobian: bool = False) -> dict:
    """The units of a pose report, as its JSON carries them."""
    out = {
        "joints": {
            **{j.name: j.unit(degrees) for j in kin.joints if j.kind != "other"},
            **{m.name: " ".join(m.units(degrees)) for m in multidof.joints(kin)},
        },
        "xyz": "m",
        "rpy": "deg (roll, pitch, yaw about fixed x, y, z: URDF's convention)",
        "quat": "x y z w, unit quaternion with w >= 0",
        "matrix": "4x4 row-major, translation in m",
    }
    if kin.loops is not None:
        out["loops"] = "gap in m (between the points a closure joins); residual in m or rad"
    if jacobian:
        out["jacobian"] = (
            "rows vx vy vz in m and wx wy wz in rad, per rad (revolute, continuous) "
            "or per m (prismatic) of each column's joint"
        )
    return out
