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
    if jacobian is not None:
        jac = kin.jacobian(q, kin.frame_id(jacobian))
        report["jacobian"] = {
            "frame": jacobian,
            "reference": "LOCAL_WORLD_ALIGNED",
            "columns": kin.velocity_names(),
            "matrix": [[float(c) for c in row] for row in jac],
        }
    return report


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
    if jacobian:
        out["jacobian"] = (
            "rows vx vy vz in m and wx wy wz in rad, per rad (revolute, continuous) "
            "or per m (prismatic) of each column's joint"
        )
    return out
