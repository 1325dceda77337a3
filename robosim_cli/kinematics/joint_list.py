"""`robosim joints`: the settable joints of a robot with type, axis, limits, unit."""

from __future__ import annotations

from ..numbers import clean
from .layer import Kinematics


def joints_rows(kin: Kinematics, degrees: bool) -> list[dict]:
    rows = []
    for j in kin.settable:
        limits = None
        if j.lower is not None and j.upper is not None:
            limits = [j.to_user(j.lower, degrees), j.to_user(j.upper, degrees)]
        rows.append(
            {
                "name": j.name,
                "type": j.kind,
                "axis": list(j.axis) if j.axis else None,
                "limits": limits,
                "unit": j.unit(degrees),
            }
        )
    return rows


def render_joints(rows: list[dict]) -> str:
    if not rows:
        return "(no movable joints)"
    w = max(4, *(len(r["name"]) for r in rows))
    out = [f"{'joint':<{w}}  {'type':<10}  {'axis':<20}  {'limits':<22}  unit"]
    for r in rows:
        axis = " ".join(f"{clean(a):g}" for a in r["axis"]) if r["axis"] else "-"
        lim = "unbounded" if r["limits"] is None else f"{r['limits'][0]:g} .. {r['limits'][1]:g}"
        out.append(f"{r['name']:<{w}}  {r['type']:<10}  {axis:<20}  {lim:<22}  {r['unit']}")
    return "\n".join(out)
