"""`robosim sim --path FILE.csv`: the motion to follow, as `robosim path -o` writes it
(`t [s]`, then a column per joint, `NAME [deg]` or `NAME [m]`, or `[rad]`; other
columns, such as the frame's, are left out), and as `robosim sim -o` writes it
(its position columns). Errors are located at their line and column."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..errors import CompileError, Pos, error
from ..simulation.sim import Reference
from .csv_rows import cell_column, csv_rows, number_rows

HEADER = re.compile(r"^\s*(?P<name>.+?)\s*\[(?P<unit>[^\]]+)\]\s*$")
TO_SI = {"deg": math.radians, "rad": float, "m": float}


Limits = dict[str, tuple[float | None, float | None]]


def read_reference(
    path: Path, driven: list[str], limits: Limits | None = None, slides: frozenset = frozenset()
) -> Reference:
    """The joint positions over time of a path CSV, in SI, for the driven joints (a
    driven joint the file leaves out: an error says so). `limits`: each driven
    joint's (lower, upper), SI (None: unbounded); a value outside them is an error at
    its cell. `slides`: the prismatic joints, whose columns are in m (the others' in
    deg or rad): a column in the other kind's unit is an error at its header."""
    rows, lines = _table(path)
    header = rows[0]
    at = lambda c: Pos(str(path), lines[0], cell_column(header, c))  # noqa: E731
    first = HEADER.match(header[0]) if header else None
    if first is None or first["name"] != "t":
        raise CompileError([error("the first column must be the time, 't [s]'", at(0))])
    columns: dict[str, tuple[int, str]] = {}
    for c, cell in enumerate(header[1:], start=1):
        m = HEADER.match(cell)
        if m is not None and m["name"] in driven and m["unit"] in TO_SI:
            if m["name"] in columns:
                earlier = columns[m["name"]][0] + 1
                message = f"a second column for {m['name']} (the first is column {earlier})"
                raise CompileError([error(message, at(c))])
            columns[m["name"]] = (c, m["unit"])
    missing = [n for n in driven if n not in columns]
    if missing:
        units = "NAME [deg], NAME [rad] or NAME [m]"
        for c, cell in enumerate(header[1:], start=1):  # the joint's column, unit wrong
            m = HEADER.match(cell)
            name = m["name"] if m is not None else cell.strip()
            if name in missing:
                unit = f"its unit is {m['unit']!r}" if m is not None else "it has no unit"
                message = f"{name}'s column: {unit}; write {name} [deg], [rad] or [m]"
                raise CompileError([error(message, at(c))])
        message = f"the path has no column for {', '.join(missing)} ({units})"
        raise CompileError([error(message, at(0))])
    for name, (c, unit) in columns.items():
        if (unit == "m") != (name in slides):
            want = "m" if name in slides else "deg or rad"
            what = "slides" if name in slides else "turns"
            message = f"joint {name!r} {what}: its column is in {unit}, not {want}"
            raise CompileError([error(message, at(c))])
    picks = [0] + [columns[n][0] for n in driven]
    values = number_rows(path, rows, lines, picks, len(header), "columns")
    times = values[:, 0]
    if len(times) > 1 and not np.all(np.diff(times) > 0):
        k = int(np.argmax(np.diff(times) <= 0)) + 2
        raise CompileError([error("the times must increase", Pos(str(path), lines[k], 1))])
    q = np.column_stack(
        [[TO_SI[columns[n][1]](v) for v in values[:, k + 1]] for k, n in enumerate(driven)]
    )
    for k, name in enumerate(driven):
        lower, upper = (limits or {}).get(name, (None, None))
        c, unit = columns[name]
        outside = (q[:, k] < lower - SLACK if lower is not None else False) | (
            q[:, k] > upper + SLACK if upper is not None else False
        )
        if np.any(outside):
            r = int(np.argmax(outside))
            lo, hi = (_from_si(x, unit) for x in (lower, upper))
            bounds = (
                f"{'-inf' if lo is None else f'{lo:.6g}'} .. {'inf' if hi is None else f'{hi:.6g}'}"
            )
            message = (
                f"{name} is {values[r, k + 1]:.6g} {unit} here, outside its limits {bounds} {unit}"
            )
            where = Pos(str(path), lines[r + 1], cell_column(rows[r + 1], c))
            raise CompileError([error(message, where)])
    return Reference(tuple(driven), times - times[0], q)


def _table(path: Path) -> tuple[list[list[str]], list[int]]:
    """The path's non-blank rows and their line numbers: a header and samples."""
    try:
        text = path.read_text(encoding="utf-8-sig")  # a spreadsheet's BOM left out
    except OSError as exc:  # its reason, not Python's "[Errno 2] ...: 'FILE'"
        why = (exc.strerror or str(exc)).lower()
        raise CompileError([error(f"cannot read the path: {why}", Pos.of_file(str(path)))]) from exc
    except UnicodeDecodeError as exc:
        message = f"cannot read the path: not UTF-8 text (byte {exc.start})"
        raise CompileError([error(message, Pos.of_file(str(path)))]) from exc
    rows, lines = csv_rows(text)
    if len(rows) < 2:
        raise CompileError(
            [error("the path has no samples (a header and rows)", Pos.of_file(str(path)))]
        )
    return rows, lines


FRAME_COLUMNS = ("frame x [m]", "frame y [m]", "frame z [m]")


def frame_positions(path: Path) -> np.ndarray | None:
    """The frame's positions (N, 3), m, of a path `robosim path -o` wrote (its
    `frame x [m]`, `frame y [m]`, `frame z [m]` columns); None for a file without
    them (`robosim sim -o`'s). A cell that is not a number is an error at it."""
    rows, lines = _table(path)
    header = [cell.strip() for cell in rows[0]]
    if not all(name in header for name in FRAME_COLUMNS):
        return None
    picks = [header.index(name) for name in FRAME_COLUMNS]
    return number_rows(path, rows, lines, picks, len(header), "columns")


SLACK = 1e-9  # rad or m: a value written at its limit, rounded, is within it


def _from_si(x: float | None, unit: str) -> float | None:
    return None if x is None else math.degrees(x) if unit == "deg" else x
