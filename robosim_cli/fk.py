"""`robosim fk` / `joints` / `robots`: joint values in, poses out (table, JSON, CSV, batches)."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .errors import CompileError, InputError, JointValueError, Pos, error, remember_source
from .kinematics import JointInfo, Kinematics, pose_fields
from .transforms import quaternions


def parse_joint_values(specs: Sequence[str]) -> dict[str, str]:
    """NAME=VALUE pairs from repeated --joint options, each may hold a=1,b=2.

    Raises ValueError for a pair without '=' (a usage error)."""
    out: dict[str, str] = {}
    for spec in specs:
        for part in spec.split(","):
            part = part.strip()
            if not part:
                continue
            name, eq, value = part.partition("=")
            name = name.strip()
            if not eq or not name:
                raise ValueError(f"expected NAME=VALUE, got {part!r}")
            if name in out:
                raise ValueError(f"joint '{name}' is given twice ({out[name]} and {value.strip()})")
            out[name] = value.strip()
    return out


# Plain ASCII decimals only: Python's float() would also take '1_0' and other scripts' digits.
NUMBER_RE = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def parse_number(text: str) -> float | None:
    """A finite number, or None."""
    text = text.strip()
    if not NUMBER_RE.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def numeric_values(raw: dict[str, str], kin: Kinematics) -> dict[str, float]:
    out: dict[str, float] = {}
    for name, text in raw.items():
        kin.joint(name)  # unknown or fixed joints first: the clearer message
        value = parse_number(text)
        if value is None:
            raise JointValueError(
                f"--joint {name}={text}: {text!r} is not a finite number", name, text
            )
        out[name] = value
    return out


# -- one pose ----------------------------------------------------------------------


def pose_report(
    kin: Kinematics, q: np.ndarray, frames: Sequence[str], degrees: bool, jacobian: str | None
) -> dict:
    names = list(frames) or kin.link_names()
    ids = [kin.frame_id(n) for n in names]
    poses = kin.poses(q, ids)
    report: dict = {
        "joints": kin.user_values(q, degrees),
        "links": {n: pose_fields(m) for n, m in zip(names, poses)},
    }
    if jacobian is not None:
        jac = kin.jacobian(q, kin.frame_id(jacobian))
        report["jacobian"] = {
            "frame": jacobian,
            "reference": "LOCAL_WORLD_ALIGNED",
            "columns": velocity_names(kin),
            "matrix": [[float(c) for c in row] for row in jac],
        }
    return report


def velocity_names(kin: Kinematics) -> list[str]:
    cols = [""] * kin.model.nv
    for j in kin.joints:
        for k in range(j.nv):
            cols[j.idx_v + k] = j.name if j.nv == 1 else f"{j.name}[{k}]"
    return cols


def render_table(report: dict) -> str:
    links = report["links"]
    w = max([4, *(len(n) for n in links)])
    lines = [f"{'link':<{w}}  {'x':>10} {'y':>10} {'z':>10}  {'roll':>8} {'pitch':>8} {'yaw':>8}"]
    for name, p in links.items():
        x, y, z = (_clean(c) for c in p["xyz"])
        r, pi, ya = (_clean(c) for c in p["rpy"])
        lines.append(
            f"{name:<{w}}  {x:>10.6f} {y:>10.6f} {z:>10.6f}  {r:>8.3f} {pi:>8.3f} {ya:>8.3f}"
        )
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
        w.writerow([name, *(repr(_clean(c)) for c in (*p["xyz"], *p["rpy"], *p["quat"]))])
    return buf.getvalue()


def render_json(report: dict) -> str:
    return json.dumps(report, indent=2)


def fixed_decimals(x: float, decimals: int) -> str:
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text  # no "-0.000"


def _clean(x: float) -> float:
    return 0.0 if abs(x) < 5e-13 else x  # no "-0.000000" from rounding noise


# -- joints and robots listings ------------------------------------------------------------


def joints_rows(kin: Kinematics, degrees: bool) -> list[dict]:
    rows = []
    for j in kin.settable:
        limits = None
        if j.lower is not None:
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
        axis = " ".join(f"{_clean(a):g}" for a in r["axis"]) if r["axis"] else "-"
        lim = "unbounded" if r["limits"] is None else f"{r['limits'][0]:g} .. {r['limits'][1]:g}"
        out.append(f"{r['name']:<{w}}  {r['type']:<10}  {axis:<20}  {lim:<22}  {r['unit']}")
    return "\n".join(out)


# -- batches --------------------------------------------------------------------------


def read_batch(path: Path, kin: Kinematics) -> tuple[list[JointInfo], np.ndarray, list[int] | None]:
    """Columns, an N x C array of user values and (for CSV) each row's line number."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        try:
            values = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            # numpy's own message talks of pickles for any unreadable file: say it plainly.
            raise InputError(f"{path}: not a .npy array of numbers") from exc
        columns = kin.settable
        if values.ndim == 1 and len(columns) == values.shape[0]:
            values = values[None, :]
        if values.ndim != 2 or values.shape[1] != len(columns):
            order = ", ".join(j.name for j in columns)
            raise InputError(
                f"{path}: expected an N x {len(columns)} array (one column per movable joint, "
                f"in this order: {order}), got shape {values.shape}"
            )
        if not (
            np.issubdtype(values.dtype, np.integer) or np.issubdtype(values.dtype, np.floating)
        ):
            raise InputError(f"{path}: expected real numbers, got dtype {values.dtype}")
        values = values.astype(float)
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            r, c = bad[0]
            raise InputError(
                f"{path}: row {r + 1}, column {c + 1} ({columns[c].name}) is {values[r, c]}, "
                "not a finite number"
            )
        return columns, values, None
    if suffix == ".csv":
        return _read_csv(path, kin)
    raise InputError(f"--batch {path}: expected a .csv or .npy file")


def _read_csv(path: Path, kin: Kinematics):
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {path}: {exc}") from exc
    remember_source(str(path), text)
    rows = list(csv.reader(io.StringIO(text)))
    lines = [i + 1 for i, r in enumerate(rows) if any(c.strip() for c in r)]
    rows = [r for r in rows if any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{path}: empty batch file (expected a header row of joint names)")
    header = [c.strip() for c in rows[0]]
    twice = sorted({n for n in header if header.count(n) > 1})
    if twice:
        raise CompileError(
            [error(f"joint '{twice[0]}' is named twice in the header", Pos(str(path), lines[0], 1))]
        )
    columns = [kin.joint(name) for name in header]
    values = np.empty((len(rows) - 1, len(columns)))
    for r, (row, line) in enumerate(zip(rows[1:], lines[1:])):
        if len(row) != len(columns):
            raise CompileError(
                [
                    error(
                        f"row has {len(row)} values, the header names {len(columns)} joints",
                        Pos(str(path), line, 1),
                    )
                ]
            )
        for c, cell in enumerate(row):
            value = parse_number(cell)
            if value is None:
                col = sum(len(x) + 1 for x in row[:c]) + 1
                message = f"{cell.strip()!r} is not a finite number"
                raise CompileError([error(message, Pos(str(path), line, col))])
            values[r, c] = value
    return columns, values, lines[1:]


def check_batch_limits(
    kin: Kinematics,
    columns: list[JointInfo],
    values: np.ndarray,
    degrees: bool,
    lines: list[int] | None,
    path: Path,
) -> None:
    first_bad, bad_col = None, None
    for c, info in enumerate(columns):
        if info.lower is None:
            continue
        si = np.radians(values[:, c]) if info.angular and degrees else values[:, c]
        bad = np.flatnonzero((si < info.lower - 1e-9) | (si > info.upper + 1e-9))
        if bad.size and (first_bad is None or bad[0] < first_bad):
            first_bad, bad_col = int(bad[0]), c
    if first_bad is None:
        return
    info = columns[bad_col]
    where = f"row {first_bad + 1}" + (f" (line {lines[first_bad]})" if lines else "") + ": "
    try:
        kin.check_value(info, info.from_user(values[first_bad, bad_col], degrees), degrees, where)
    except JointValueError as exc:
        raise JointValueError(
            f"{path}: {exc.message} (--no-limits to allow)", exc.joint, exc.value, exc.limits
        ) from None


def leaf_links(urdf_text: str) -> list[str]:
    """Links that are no joint's parent, in file order."""
    import xml.etree.ElementTree as ET

    from .sources import joint_edges

    parents = {p for p, _ in joint_edges(urdf_text)}
    links = ET.fromstring(urdf_text).iter("link")
    return [link.get("name") for link in links if link.get("name") not in parents]


def write_batch(out: Path, poses: np.ndarray, frames: list[str]) -> None:
    from .output import atomic_file

    suffix = out.suffix.lower()
    if suffix == ".npy":
        with atomic_file(out) as fh:
            np.save(fh, poses)
        return
    n, f = poses.shape[:2]
    quat = quaternions(poses[..., :3, :3]).reshape(n * f, 4).tolist()
    xyz = poses[..., :3, 3].reshape(n * f, 3).tolist()
    index = np.repeat(np.arange(n), f).tolist()
    names = frames * n
    with atomic_file(out) as fh:
        fh.write(b"index,frame,x,y,z,qx,qy,qz,qw\n")
        body = io.StringIO()
        for i, name, p, qq in zip(index, names, xyz, quat):
            body.write(
                f"{i},{name},{p[0]!r},{p[1]!r},{p[2]!r},{qq[0]!r},{qq[1]!r},{qq[2]!r},{qq[3]!r}\n"
            )
        fh.write(body.getvalue().encode())
