"""What `robosim fk --batch` reads and writes: batches of configurations, from
CSV (a header of joint names) or .npy (N x settable joints) with located errors, checking limits,
writing the poses as .npy or CSV.

Units: a .npy array is SI, radians and metres, in and out (`--deg` reads its
angles in degrees); a CSV batch follows --joint (degrees unless --rad). The
caller says which with `degrees`; prismatic columns are metres either way."""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
from numpy.lib.format import dtype_to_descr, write_array_header_1_0

from ..errors import CompileError, InputError, JointValueError, Pos, error, remember_source
from ..kinematics.layer import JointInfo, Kinematics
from ..kinematics.transforms import quaternions
from ..output import atomic_file
from .csv_rows import cell_column, csv_rows, number_rows


def read_batch(path: Path, kin: Kinematics) -> tuple[list[JointInfo], np.ndarray, list[int] | None]:
    """Columns, an N x C array of user values and (for CSV) each row's line number."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        try:
            values = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            # numpy's own message talks of pickles for any unreadable file: say it plainly.
            raise InputError("not a .npy array of numbers", Pos.of_file(str(path))) from exc
        columns = kin.settable
        if values.ndim == 1 and len(columns) == values.shape[0]:
            values = values[None, :]
        if values.ndim != 2 or values.shape[1] != len(columns):
            order = ", ".join(j.name for j in columns)
            raise InputError(
                f"expected an N x {len(columns)} array (one column per movable joint, "
                f"in this order: {order}), got shape {values.shape}",
                Pos.of_file(str(path)),
            )
        if not (
            np.issubdtype(values.dtype, np.integer) or np.issubdtype(values.dtype, np.floating)
        ):
            raise InputError(
                f"expected real numbers, got dtype {values.dtype}", Pos.of_file(str(path))
            )
        values = values.astype(float, copy=False)  # a float64 array as it is
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            r, c = bad[0]
            raise InputError(
                f"row {r + 1}, column {c + 1} ({columns[c].name}) is {values[r, c]}, "
                "not a finite number",
                Pos.of_file(str(path)),
            )
        return columns, values, None
    if suffix == ".csv":
        return _read_csv(path, kin)
    raise InputError(f"--batch {path}: expected a .csv or .npy file")


def _read_csv(path: Path, kin: Kinematics):
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's byte-order mark
    except UnicodeDecodeError as exc:  # at the first bad byte, as for programs
        from ..language.reader import _not_utf8

        raise CompileError([_not_utf8(path, exc)]) from exc
    except OSError as exc:
        raise InputError(
            f"cannot read this file: {exc.strerror or exc}", Pos.of_file(str(path))
        ) from exc
    remember_source(str(path), text)
    rows, lines = csv_rows(text)
    if not rows:
        raise InputError(
            "empty batch file (expected a header row of joint names)", Pos.of_file(str(path))
        )
    header = [c.strip() for c in rows[0]]
    twice = sorted({n for n in header if header.count(n) > 1})
    if twice:
        raise CompileError(
            [error(f"joint '{twice[0]}' is named twice in the header", Pos(str(path), lines[0], 1))]
        )
    columns = []
    for k, name in enumerate(header):
        try:
            columns.append(kin.joint(name))
        except InputError as exc:  # an unknown, fixed or mimic joint: at its header cell
            raw = rows[0][k]
            col = cell_column(rows[0], k) + len(raw) - len(raw.lstrip())
            raise CompileError([error(exc.message, Pos(str(path), lines[0], col))]) from exc
    n = len(columns)
    values = number_rows(path, rows, lines, range(n), n, "joints")
    return columns, values, lines[1:]


def check_batch_limits(
    kin: Kinematics,
    columns: list[JointInfo],
    values: np.ndarray,
    degrees: bool,
    lines: list[int] | None,
    path: Path,
) -> None:
    first_bad, bad_col = None, 0
    for c, info in enumerate(columns):
        if info.lower is None or info.upper is None:
            continue
        si = np.radians(values[:, c]) if info.angular and degrees else values[:, c]
        bad = np.flatnonzero((si < info.lower - 1e-9) | (si > info.upper + 1e-9))
        if bad.size and (first_bad is None or bad[0] < first_bad):
            first_bad, bad_col = int(bad[0]), c
    if first_bad is None:
        return
    info = columns[bad_col]
    try:
        value = float(values[first_bad, bad_col])
        kin.check_value(info, info.from_user(value, degrees), degrees, f"row {first_bad + 1}: ")
    except JointValueError as exc:
        raise _at_row(exc, "", path, lines, first_bad) from None


def _row_pos(path: Path, lines: list[int] | None, row: int) -> Pos:
    """A batch row's place: its line of a CSV file, the file for a .npy array."""
    return Pos(str(path), lines[row], 1) if lines else Pos.of_file(str(path))


def _at_row(
    exc: JointValueError, prefix: str, path: Path, lines: list[int] | None, row: int
) -> JointValueError:
    """A joint value's limit error, at its batch row, with the way out."""
    return JointValueError(
        f"{prefix}{exc.message} (--no-limits to allow)",
        exc.joint,
        exc.value,
        exc.limits,
        _row_pos(path, lines, row),
    )


def units_read(path: Path, columns: list[JointInfo], degrees: bool) -> str:
    """How a batch was read, for the summary line: 'q.npy read in radians and metres'."""
    angles = any(c.angular for c in columns)
    lengths = any(c.kind == "prismatic" for c in columns)
    parts = (["degrees" if degrees else "radians"] if angles else []) + (
        ["metres"] if lengths else []
    )
    return f"{path.name} read in {' and '.join(parts) or 'no units (no columns)'}"


def write_batch(out: Path, poses: np.ndarray, frames: list[str]) -> None:
    """N x F x 4 x 4 poses as .npy, or as CSV rows (index, frame, x y z, qx qy qz qw)."""
    suffix = out.suffix.lower()
    if suffix == ".npy":
        with atomic_file(out) as fh:
            np.save(fh, poses)
        return
    text = batch_csv_text(poses, frames)
    with atomic_file(out) as fh:
        fh.write(text.encode())


def write_npy_rows(
    out: Path, shape: tuple[int, ...], fill: Callable[[Callable[[int, np.ndarray], None]], None]
) -> None:
    """A float64 .npy file of `shape`, byte for byte what np.save writes, its rows
    written by fill(put) as they are done: put(first_row, rows) writes the rows at
    their place in the (atomically written) file, from this or a forked worker
    process (os.pwrite on the inherited descriptor), in any order."""
    row_bytes = math.prod(shape[1:]) * 8
    with atomic_file(out) as fh:
        header = {"descr": dtype_to_descr(np.dtype(float)), "fortran_order": False, "shape": shape}
        write_array_header_1_0(fh, header)
        fh.flush()
        fd, start_of_data = fh.fileno(), fh.tell()

        def put(first: int, rows: np.ndarray) -> None:
            data = np.ascontiguousarray(rows, dtype=float).data.cast("B")
            offset = start_of_data + first * row_bytes
            while data:
                written = os.pwrite(fd, data, offset)
                data, offset = data[written:], offset + written

        fill(put)


def batch_csv_text(poses: np.ndarray, frames: list[str]) -> str:
    """CSV rows index, frame, x y z (metres), qx qy qz qw (w >= 0), numbers that
    read back to the same double."""
    n, f = poses.shape[:2]
    quat = quaternions(poses[..., :3, :3]).reshape(n * f, 4).tolist()
    xyz = poses[..., :3, 3].reshape(n * f, 3).tolist()
    index = np.repeat(np.arange(n), f).tolist()
    names = frames * n
    body = io.StringIO()
    body.write("index,frame,x,y,z,qx,qy,qz,qw\n")
    for i, name, p, qq in zip(index, names, xyz, quat):
        body.write(
            f"{i},{name},{p[0]!r},{p[1]!r},{p[2]!r},{qq[0]!r},{qq[1]!r},{qq[2]!r},{qq[3]!r}\n"
        )
    return body.getvalue()


def check_batch_mimics(
    kin: Kinematics, qs: np.ndarray, degrees: bool, lines: list[int] | None, path: Path
) -> None:
    """The first row that drives a mimic joint outside its own limits, as fk -j
    refuses it (Kinematics.check_mimics), with its row and line."""
    first_bad = None
    for name in kin.mimics:
        info = kin.joint_info(name)
        if info.kind == "continuous" or info.lower is None or info.upper is None:
            continue
        v = qs[:, info.idx_q]
        bad = np.flatnonzero((v < info.lower - 1e-9) | (v > info.upper + 1e-9))
        if bad.size and (first_bad is None or bad[0] < first_bad):
            first_bad = int(bad[0])
    if first_bad is None:
        return
    try:
        kin.check_mimics(qs[first_bad], degrees)
    except JointValueError as exc:
        raise _at_row(exc, f"row {first_bad + 1}: ", path, lines, first_bad) from None
