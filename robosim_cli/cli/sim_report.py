"""`robosim sim`'s report (a table or JSON), its trajectory file (CSV or NPZ) and the
judgement of the motors: a joint whose torque demand reaches its effort limit."""

from __future__ import annotations

import json
import math

import numpy as np

from ..numbers import num
from ..simulation.sim import Run

SATURATED = 1e-9  # a torque within this fraction of the effort is at the limit


def units(kind: str) -> tuple[str, str, str, float]:
    """(position, velocity, torque) units of a hinge or slide, and the factor from SI
    to the unit errors are reported in (deg, mm)."""
    if kind == "slide":
        return "m", "m/s", "N", 1000.0
    return "rad", "rad/s", "N m", math.degrees(1.0)


def joint_rows(run: Run) -> list[dict]:
    """Per joint: its tracking error (largest, RMS; None without a reference), its
    peak applied torque, the peak demand of computed-torque control (None for the
    others), its effort and the first time the demand reached the effort (None:
    never)."""
    rows = []
    for k, (name, kind) in enumerate(zip(run.joints, run.kinds)):
        _, _, torque_unit, to_err = units(kind)
        row: dict = {
            "joint": name,
            "error_unit": "mm" if kind == "slide" else "deg",
            "torque_unit": torque_unit,
            "max_error": None,
            "rms_error": None,
        }
        if run.q_ref is not None and not np.all(np.isnan(run.q_ref[:, k])):
            e = run.q[:, k] - run.q_ref[:, k]
            row["max_error"] = float(np.max(np.abs(e)) * to_err)
            row["rms_error"] = float(np.sqrt(np.mean(e * e)) * to_err)
        row["peak_torque"] = _peak(run.tau[:, k])
        demand = run.demanded[:, k] if run.demanded is not None else run.tau[:, k]
        row["peak_demand"] = _peak(demand) if run.demanded is not None else None
        effort = run.efforts.get(name)
        row["effort"] = effort
        row["exceeded_at"] = None
        if effort is not None and math.isfinite(effort):
            over = np.nonzero(np.abs(demand) >= effort * (1 - SATURATED))[0]
            if len(over):
                row["exceeded_at"] = float(run.t[over[0]])
        rows.append(row)
    return rows


def _peak(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if len(x) else 0.0


def energy_drift(run: Run) -> tuple[float, float] | None:
    """(the largest change of the total energy from the start, J; that change over the
    motion's size, its largest kinetic energy), for a run without control whose model
    keeps its energy (see `energy_loss`)."""
    if run.energy is None or len(run.energy) < 2 or energy_loss(run) is not None:
        return None
    total = run.energy.sum(axis=1)
    drift = float(np.max(np.abs(total - total[0])))
    size = float(np.max(run.energy[:, 1]))
    return drift, drift / size if size > 0 else 0.0


def energy_loss(run: Run) -> tuple[str, float] | None:
    """(why the energy is not conserved, the energy lost from the start to the end, J)
    for a run without control whose model loses energy by design: joint damping or
    friction, or contacts; None otherwise."""
    if run.energy is None or len(run.energy) < 2:
        return None
    reasons = [("the model has damping/friction", run.damped), ("contacts happened", run.contacts)]
    why = " and ".join(r for r, present in reasons if present)
    if not why:
        return None
    total = run.energy.sum(axis=1)
    return why, float(total[0] - total[-1])


def _cell(x: float | None, digits: int = 4) -> str:
    if x is None:
        return "-"
    return "0" if abs(x) < 1e-12 else f"{x:.{digits}g}"  # below it: rounding, not motion


def table(run: Run, rows: list[dict], passive: bool) -> str:
    """The report as aligned columns, each as wide as its widest cell."""
    cells = [["joint", "max error", "RMS error", "peak torque", "effort", "limit"]]
    for r in rows:
        err_u, tau_u = r["error_unit"], r["torque_unit"]
        limit = (
            f"reached at t = {r['exceeded_at']:.4g} s" if r["exceeded_at"] is not None else "within"
        )
        if r["effort"] is None:
            limit = "no actuator"
        errors = [_cell(r.get(k)) + " " + err_u for k in ("max_error", "rms_error")]
        effort = _cell(r["effort"]) + " " + tau_u if r["effort"] is not None else "-"
        cells.append([r["joint"], *errors, _cell(r["peak_torque"]) + " " + tau_u, effort, limit])
    widths = [max(len(row[c]) for row in cells) for c in range(6)]
    lines = [
        "  ".join(
            [row[0].ljust(widths[0]), *(row[c].rjust(widths[c]) for c in range(1, 5)), row[5]]
        )
        for row in cells
    ]
    lines.append(f"({len(run.t) - 1} steps, {run.t[-1]:.6g} s simulated)")
    if run.contacts:
        lines.append("contacts (first time):")
        for (a, b), t in sorted(run.contacts.items(), key=lambda x: x[1]):
            lines.append(f"  {a} - {b}: t = {t:.6g} s")
    else:
        lines.append("contacts: none")
    drift = energy_drift(run) if passive else None
    if drift is not None:
        lines.append(
            f"energy drift: {drift[0]:.3g} J ({drift[1]:.3g} of the largest kinetic energy)"
        )
    loss = energy_loss(run) if passive else None
    if loss is not None:
        lines.append(f"energy: not conserved ({loss[0]}): lost {loss[1]:.4g} J")
    return "\n".join(lines)


def report_json(run: Run, rows: list[dict], passive: bool) -> str:
    drift = energy_drift(run) if passive else None
    loss = energy_loss(run) if passive else None
    doc = {
        "units": {
            "time": "s",
            "error": "deg (revolute), mm (prismatic)",
            "torque": "N m (revolute), N (prismatic)",
            "energy": "J",
        },
        "steps": len(run.t) - 1,
        "duration": float(run.t[-1]),
        "joints": rows,
        "contacts": [
            {"geoms": list(p), "first": t}
            for p, t in sorted(run.contacts.items(), key=lambda x: x[1])
        ],
        "energy_drift": None if drift is None else {"joules": drift[0], "relative": drift[1]},
        "energy_lost": None if loss is None else {"joules": loss[1], "because": loss[0]},
        "stopped": run.stopped,
    }
    return json.dumps(doc, indent=2)


def trajectory_columns(run: Run) -> tuple[list[str], np.ndarray]:
    """The header (each column named after its joint and unit) and the values: time,
    then per joint its position, velocity and torque, SI."""
    header, columns = ["t [s]"], [run.t]
    for k, (name, kind) in enumerate(zip(run.joints, run.kinds)):
        pos, vel, tau, _ = units(kind)
        header += [f"{name} [{pos}]", f"{name} velocity [{vel}]", f"{name} torque [{tau}]"]
        columns += [run.q[:, k], run.qd[:, k], run.tau[:, k]]
    return header, np.column_stack(columns)


def trajectory_bytes(run: Run, suffix: str) -> bytes:
    header, values = trajectory_columns(run)
    if suffix == ".npz":
        import io

        buf = io.BytesIO()
        np.savez(buf, header=np.array(header), values=values)
        return buf.getvalue()
    import csv
    import io

    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")  # quotes a name with a comma
    writer.writerow(header)
    writer.writerows([num(x) for x in row] for row in values)
    return text.getvalue().encode("utf-8")
