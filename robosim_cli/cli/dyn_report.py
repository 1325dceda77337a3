"""What `robosim dyn` prints of a dynamics report: the table and JSON."""

from __future__ import annotations

import json

from ..kinematics.dyn import MASS_MATRIX_UNITS, units
from ..kinematics.layer import Kinematics
from ..numbers import fixed_decimals


def render_table(report: dict, kin: Kinematics) -> str:
    if report["com"] is None:
        com = "none: the robot has no mass (no link has any)"
    else:
        com = " ".join(fixed_decimals(c, 6) for c in report["com"]) + " m (world)"
    lines = [f"mass            {report['mass']:.6g} kg", f"centre of mass  {com}"]
    if report["moves_no_mass"] and report["com"] is not None:
        lines.append(
            f"no mass moves with {', '.join(report['moves_no_mass'])}: no link below "
            "has any, so the gravity torque and row of M(q) are 0"
        )
    lines += [
        "",
        "gravity torque (what each joint applies to hold the pose, N·m to turn, N to "
        "slide; gravity -9.81 m/s^2 along z)",
    ]
    unit = units(kin)
    names = report["joints"]
    w = max([5, *(len(n) for n in names)])
    for n in names:
        lines.append(f"  {n:<{w}}  {fixed_decimals(report['gravity_torque'][n], 6):>14} {unit[n]}")
    lines += ["", f"mass matrix M(q) (joint space; {MASS_MATRIX_UNITS})"]
    cells = [fixed_decimals(v, 6) for row in report["mass_matrix"] for v in row]
    cw = max([w, *(len(c) + 1 for c in cells)])
    lines.append(" " * (w + 2) + " ".join(f"{n:>{cw}}" for n in names))
    for n, row in zip(names, report["mass_matrix"]):
        lines.append(f"{n:<{w + 2}}" + " ".join(f"{fixed_decimals(v, 6):>{cw}}" for v in row))
    return "\n".join(lines)


def render_json(report: dict) -> str:
    return json.dumps(report, indent=2, ensure_ascii=False)
