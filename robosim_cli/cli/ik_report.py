"""What `robosim ik` prints and reads: a solve as a table or JSON, a batch as CSV
rows or a .npy array, and the targets of --batch from a CSV file (located
errors) or a .npy array."""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import CompileError, InputError, Pos, error, remember_source
from ..kinematics.layer import Kinematics
from ..kinematics.transforms import quaternions, rpy_matrix
from ..motion.freedom_text import residual_text
from ..motion.ik import IkResult, IkSolver
from ..motion.targets import Targets, joint_si, quaternion_matrix
from ..numbers import LENGTH_LIMIT, fixed_decimals, num
from .csv_rows import cell_column, csv_rows, number_rows

POSITION = ("x", "y", "z")
QUATERNION = ("qx", "qy", "qz", "qw")
RPY = ("roll", "pitch", "yaw")
TARGET_HEADER = "x,y,z[,qx,qy,qz,qw | roll,pitch,yaw] (or exactly x,y,z,r,p,y)"


def read_targets(path: Path) -> Targets:
    """Targets from a .csv (a header x,y,z[,qx,qy,qz,qw | roll,pitch,yaw], angles in
    degrees, positions in length units) or a .npy (N x 3 or N x 7: x y z qx qy qz qw,
    SI), with located errors."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return _read_npy_targets(path)
    if suffix == ".csv":
        return _read_csv_targets(path)
    raise InputError(f"--batch {path}: expected a .csv or .npy file of targets")


def _read_npy_targets(path: Path) -> Targets:
    try:
        values = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a .npy array of numbers") from exc
    if values.ndim == 1 and values.shape[0] in (3, 7):
        values = values[None, :]
    if values.ndim != 2 or values.shape[1] not in (3, 7):
        raise InputError(
            f"{path}: expected an N x 3 (x y z) or N x 7 (x y z qx qy qz qw) array of "
            f"targets, got shape {values.shape}"
        )
    if not (np.issubdtype(values.dtype, np.integer) or np.issubdtype(values.dtype, np.floating)):
        raise InputError(f"{path}: expected real numbers, got dtype {values.dtype}")
    values = values.astype(float)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        r, c = bad[0]
        names = (*POSITION, *QUATERNION)
        raise InputError(
            f"{path}: row {r + 1}, column {c + 1} ({names[c]}) is {values[r, c]}, "
            "not a finite number"
        )
    far = np.argwhere(np.abs(values[:, :3]) > LENGTH_LIMIT)
    if far.size:
        r, c = far[0]
        raise InputError(
            f"{path}: row {r + 1}, column {c + 1} ({POSITION[c]}) is {values[r, c]:g}, beyond "
            f"the +-{LENGTH_LIMIT:g} (length units) a target may be"
        )
    rotations = None
    if values.shape[1] == 7:
        rotations = np.empty((len(values), 3, 3))
        for i, quat in enumerate(values[:, 3:]):
            try:
                rotations[i] = quaternion_matrix(quat)
            except ValueError as exc:
                raise InputError(f"{path}: row {i + 1}: {exc}") from exc
    return Targets(values[:, :3].copy(), rotations, None, "quat" if rotations is not None else None)


SHORT_HEADER = ["x", "y", "z", "r", "p", "y"]  # the only header with r, p, y


def _header_names(header: list[str]) -> list[str]:
    """The header's names, lower case; r,p,y read as roll,pitch,yaw only in the header
    x,y,z,r,p,y exactly (elsewhere two columns named y would be ambiguous)."""
    out = [name.lower() for name in header]
    if out == SHORT_HEADER:
        return [*POSITION, *RPY]
    return out


def _read_csv_targets(path: Path) -> Targets:
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {path}: {exc}") from exc
    remember_source(str(path), text)
    rows, lines = csv_rows(text)
    if not rows:
        raise InputError(f"{path}: empty batch file (expected a header row {TARGET_HEADER})")
    raw = [c.strip() for c in rows[0]]
    names = _header_names(raw)

    def header_error(message: str, col: int = 0) -> CompileError:
        at = cell_column(rows[0], col)
        return CompileError([error(message, Pos(str(path), lines[0], at))])

    known = (*POSITION, *QUATERNION, *RPY)
    short = "r, p, y stand for roll, pitch, yaw only in the header x,y,z,r,p,y exactly"
    for c, name in enumerate(names):
        if name in ("r", "p"):
            raise header_error(f"column '{raw[c]}': {short}; else name them roll,pitch,yaw", c)
        if name not in known:
            raise header_error(f"unknown column '{raw[c]}'; the header is {TARGET_HEADER}", c)
        if names.count(name) > 1:
            hint = f" ({short})" if name == "y" else ""
            second = c + 1 + names[c + 1 :].index(name)
            raise header_error(f"column '{raw[second]}' is named twice{hint}", second)
    missing = [n for n in POSITION if n not in names]
    if missing:
        raise header_error(f"no column {', '.join(missing)}; the header is {TARGET_HEADER}")
    has_quat = [n for n in QUATERNION if n in names]
    has_rpy = [n for n in RPY if n in names]
    if has_quat and has_rpy:
        raise header_error("give the orientation as qx,qy,qz,qw or as roll,pitch,yaw, not both")
    for group, given in ((QUATERNION, has_quat), (RPY, has_rpy)):
        if given and len(given) != len(group):
            lacking = ", ".join(n for n in group if n not in given)
            raise header_error(f"the orientation lacks column {lacking}")
    columns = [names.index(n) for n in (*POSITION, *(has_quat or has_rpy))]
    values = number_rows(path, rows, lines, columns, len(names), "columns")
    _within_limits(path, rows, lines, values, columns, bool(has_rpy))
    rotations = None
    if has_quat:
        rotations = np.empty((len(values), 3, 3))
        for i, quat in enumerate(values[:, 3:]):
            try:
                rotations[i] = quaternion_matrix(quat)
            except ValueError as exc:
                col = cell_column(rows[i + 1], names.index("qx"))
                raise CompileError([error(str(exc), Pos(str(path), lines[i + 1], col))]) from exc
    elif has_rpy:
        rotations = np.array([rpy_matrix(*np.radians(v[3:])) for v in values])
    kind = "quat" if has_quat else "rpy" if has_rpy else None
    return Targets(values[:, :3].copy(), rotations, lines[1:], kind)


def _within_limits(path: Path, rows, lines, values: np.ndarray, columns, rpy: bool) -> None:
    """A position beyond +-LENGTH_LIMIT (length units), or a roll, pitch or yaw beyond
    +-1e9 degrees, is an error at its cell, as --target and --rpy refuse them."""
    width = 6 if rpy else 3
    far = np.argwhere(np.abs(values[:, :width]) > LENGTH_LIMIT)
    if not far.size:
        return
    r, k = far[0]
    what = "length units" if k < 3 else "degrees"
    message = f"{values[r, k]:g} is beyond the +-{LENGTH_LIMIT:g} ({what}) a target may be"
    at = Pos(str(path), lines[r + 1], cell_column(rows[r + 1], columns[k]))
    raise CompileError([error(message, at)])


def ik_units(kin: Kinematics, degrees: bool, position_only: bool) -> dict:
    angle = "deg" if degrees else "rad"
    out: dict = {
        "joints": {j.name: j.unit(degrees) for j in kin.joints if j.kind != "other"},
        "position_error": "m",
        "target": {"xyz": "m"},
    }
    if not position_only:
        out["angle_error"] = angle
        out["target"]["quat"] = "x y z w, unit quaternion with w >= 0"
    return out


def solution_report(
    kin: Kinematics,
    solver: IkSolver,
    frame: str,
    target: pin.SE3,
    result: IkResult,
    degrees: bool,
) -> dict:
    """What `robosim ik` prints of one solve, in user units."""
    si = joint_si(kin, result.q)
    by_name = {j.name: j for j in kin.joints}
    joints = {n: by_name[n].user_value(v, degrees) for n, v in si.items()}
    report: dict = {
        "units": ik_units(kin, degrees, solver.position_only),
        "frame": frame,
        "target": {"xyz": [float(c) for c in target.translation]},
        "position_only": solver.position_only,
        "success": result.success,
        "position_error": result.position_error,
    }
    if not solver.position_only:
        report["target"]["quat"] = [float(c) + 0.0 for c in quaternions(target.rotation)]
        report["angle_error"] = math.degrees(result.angle_error) if degrees else result.angle_error
    report |= {
        "iterations": result.iterations,
        "restarts": result.restarts,
        "joints": joints,
        "solved": list(solver.names),
        "mimics": {n: kin.mimics[n][0] for n in kin.mimics},
    }
    return report


def joint_spec(report: dict, kin: Kinematics) -> str:
    """The settable joints' values as a -j string (numbers that read back exactly)."""
    settable = [j.name for j in kin.settable]
    return ",".join(f"{n}={num(report['joints'][n])}" for n in settable)


UNIT_WORDS = {"deg": "degrees", "rad": "radians", "m": "metres"}


def joint_spec_units(report: dict, kin: Kinematics) -> str:
    """The unit of `joint_spec`'s bare numbers, for the sentence that shows them:
    "(joint values in degrees)", or "(joint values in degrees; prismatic ones in metres)"."""
    units = [report["units"]["joints"][j.name] for j in kin.settable]
    turning = next((UNIT_WORDS[u] for u in units if u in ("deg", "rad")), None)
    sliding = "metres" if "m" in units else None
    if turning is not None and sliding is not None:
        return f"(joint values in {turning}; prismatic ones in {sliding})"
    return f"(joint values in {turning or sliding or 'their units'})"


def report_residuals(report: dict) -> str:
    """The report's residuals, in its own units."""
    angle_unit = report["units"].get("angle_error", "deg")
    return residual_text(report["position_error"], report.get("angle_error"), angle_unit)


def render_table(report: dict, kin: Kinematics) -> str:
    joints, units = report["joints"], report["units"]["joints"]
    solved = set(report["solved"])
    passive = kin.loops.passive if kin.loops is not None else ()
    w = max([5, *(len(n) for n in joints)])
    lines = [f"{'joint':<{w}}  {'value':>12}  unit"]
    for name, value in joints.items():
        if name in report["mimics"]:
            why = f"  (follows {report['mimics'][name]})"
        elif kin.loops is not None and name in passive:
            why = f"  (passive: loop '{kin.loops.loop_of(name)}' closed)"
        else:
            why = "" if name in solved else "  (seed: does not move the frame)"
        lines.append(f"{name:<{w}}  {fixed_decimals(value, 6):>12}  {units[name]:<4}{why}".rstrip())
    how = "position only" if report["position_only"] else "position and orientation"
    lines.append(
        f"{report['frame']}: {how} within tolerance; {report_residuals(report)}; "
        f"{report['iterations']} iterations, {report['restarts']} restarts"
    )
    lines.append(f"-j {joint_spec(report, kin)}")
    return "\n".join(lines)


def render_json(report: dict) -> str:
    return json.dumps(report, indent=2)


def batch_columns(kin: Kinematics, position_only: bool) -> list[str]:
    """The columns of a batch's rows: index, success, residuals, the settable joints."""
    residuals = ["position_error"] + ([] if position_only else ["angle_error"])
    return ["index", "success", *residuals, *(j.name for j in kin.settable)]


def batch_csv(
    kin: Kinematics, results: Sequence[IkResult], degrees: bool, position_only: bool
) -> str:
    """One CSV row per target: index, success (1 or 0), position error (length units),
    angle error (deg, or rad), the settable joints' values (deg or rad, length units)."""
    header = ",".join(batch_columns(kin, position_only)) + "\n"
    return header + batch_rows(kin, results, degrees, position_only)


def batch_rows(
    kin: Kinematics,
    results: Sequence[IkResult],
    degrees: bool,
    position_only: bool,
    start: int = 0,
) -> str:
    """batch_csv's rows without the header, the first row's index `start`."""
    out = io.StringIO()
    settable = kin.settable
    for i, r in enumerate(results, start):
        si = joint_si(kin, r.q)
        cells = [str(i), "1" if r.success else "0", repr(r.position_error)]
        if not position_only:
            cells.append(repr(math.degrees(r.angle_error) if degrees else r.angle_error))
        cells += [repr(j.user_value(si[j.name], degrees)) for j in settable]
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def batch_array(kin: Kinematics, results: Sequence[IkResult]) -> np.ndarray:
    """N x (3 + settable joints): success (1.0 or 0.0), position error (length
    units), angle error (rad; 0 when position only), joint values (rad, length
    units) in `robosim joints` order: the last columns are a .npy batch for fk."""
    settable = kin.settable
    out = np.empty((len(results), 3 + len(settable)))
    for i, r in enumerate(results):
        si = joint_si(kin, r.q)
        out[i, :3] = (1.0 if r.success else 0.0, r.position_error, r.angle_error)
        out[i, 3:] = [si[j.name] for j in settable]
    return out
