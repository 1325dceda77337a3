"""`robosim fk`: one pose as a report (every frame's world pose, an optional
Jacobian) and its three renderings: table, JSON, CSV."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence

import numpy as np

from ..numbers import clean, fixed_decimals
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
        "joints": kin.user_values(q, degrees, given),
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
        "joints": {j.name: j.unit(degrees) for j in kin.joints if j.kind != "other"},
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


TABLE_UNITS = "(x y z in m; roll pitch yaw in degrees, about fixed x, y, z as URDF's rpy)"


def render_table(report: dict) -> str:
    links = report["links"]
    w = max([4, *(len(n) for n in links)])
    lines = [f"{'link':<{w}}  {'x':>10} {'y':>10} {'z':>10}  {'roll':>8} {'pitch':>8} {'yaw':>8}"]
    for name, p in links.items():
        x, y, z = (clean(c) for c in p["xyz"])
        r, pi, ya = (clean(c) for c in p["rpy"])
        lines.append(
            f"{name:<{w}}  {x:>10.6f} {y:>10.6f} {z:>10.6f}  {r:>8.3f} {pi:>8.3f} {ya:>8.3f}"
        )
    lines.append(TABLE_UNITS)
    jac = report.get("jacobian")
    if jac:
        cols = jac["columns"]
        cw = max([9, *(len(c) for c in cols)])
        lines += [
            "",
            f"jacobian of {jac['frame']} ({jac['reference']}; per rad or m of each joint)",
        ]
        lines.append("    " + " ".join(f"{c:>{cw}}" for c in cols))
        for label, row in zip(("vx", "vy", "vz", "wx", "wy", "wz"), jac["matrix"]):
            lines.append(f"{label:<4}" + " ".join(f"{fixed_decimals(v, 6):>{cw}}" for v in row))
    return "\n".join(lines)


def render_csv(report: dict) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["link", "x", "y", "z", "roll", "pitch", "yaw", "qx", "qy", "qz", "qw"])
    for name, p in report["links"].items():
        w.writerow([name, *(repr(clean(c)) for c in (*p["xyz"], *p["rpy"], *p["quat"]))])
    return buf.getvalue()


def render_json(report: dict) -> str:
    return json.dumps(report, indent=2)
